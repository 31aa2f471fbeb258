"""Speed of simulated cloth by mesh size and option set, and the wall time of a fold per step.

Run: ``python benchmarks/bench_sim.py [--quick]``.

Cloth: real-time factor by mesh size and option set. A T-shirt outline is meshed at several
edge lengths and laid on the table of the workcell with Baxter; each row runs one fold-like
cycle: the cloth rests while the arm would travel to the grasp (``REST_S``), a sleeve end is
pinned, lifted 6 cm, carried over the garment's centre and let go, and the cloth settles
(``SETTLE_S``). The real-time factor (RTF) is simulated seconds per CPU second of this process
(single-threaded MuJoCo: what a step costs whatever else shares the cores). Option sets: the
table top as a box (the cloth meets it triangle by triangle) or as a plane (vertex by vertex,
``add_garment(..., table_plane=True)``), sleeping resting cloth, the solver tolerance, 4 ms
time steps and no self-collision (folded layers then interpenetrate), see
:data:`OPTION_SETS`. Ratios are against the first set at the same edge length, measured in the
same run, back to back; ``place mm`` is how far the carried vertex ends from where the first
set left it. The workcell without cloth is the floor of what a step can cost.

Fold steps: a simulated fold (``--quick``: a vest, 2 steps; else a short sleeve top, 4 steps)
with the pipeline's defaults (:class:`graphcloth.pipeline.scene.SceneConfig`) and with
:data:`FAST_SCENE`, one after the other in the same run: each
step's wall time split into perception, task planning, motion planning, physics (``mj_step``,
MuJoCo's own timer) and the Python between steps (the rest of the simulation stage), the
step's real-time factor, and each step's placement error.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from robots.baxter import load_baxter
from robots.cloth import Cloth, ClothSolver, Fabric, add_garment, settle
from robots.scene import workcell_spec
from robots.simulation import Simulation

#: A short sleeve top, 0.8 m across the sleeves and 0.6 m long (metres, outline frame).
T_SHIRT = np.array(
    [
        [-0.08, -0.3],
        [0.08, -0.3],
        [0.25, -0.25],
        [0.4, -0.08],
        [0.27, 0.02],
        [0.25, -0.03],
        [0.26, 0.3],
        [-0.26, 0.3],
        [-0.25, -0.03],
        [-0.27, 0.02],
        [-0.4, -0.08],
        [-0.25, -0.25],
    ]
)
SLEEVE_END = (0.4, -0.08)
REST_S = 2.0
SETTLE_S = 1.0
CARRY_SPEED = 0.15  # m/s


@dataclass(frozen=True)
class OptionSet:
    """A row of the table: how the table top is met, solver settings, self-collision."""

    label: str
    table_plane: bool = False
    solver: ClothSolver = ClothSolver()
    self_collision: bool = True


OPTION_SETS = (
    OptionSet("box (before)"),
    OptionSet("plane", table_plane=True),
    OptionSet("plane, sleep", table_plane=True, solver=ClothSolver(sleep=True)),
    OptionSet("plane, tolerance 1e-6", table_plane=True, solver=ClothSolver(tolerance=1e-6)),
    OptionSet("plane, 4 ms steps", table_plane=True, solver=ClothSolver(timestep=0.004)),
    OptionSet("plane, no self-collision", table_plane=True, self_collision=False),
)


@dataclass(frozen=True)
class CycleTiming:
    """CPU seconds and simulated seconds of one fold-like cycle, and where the vertex ended."""

    cpu_s: float
    simulated_s: float
    vertex_count: int
    carried_end: np.ndarray

    @property
    def rtf(self) -> float:
        """Simulated seconds per CPU second."""
        return self.simulated_s / self.cpu_s


def _workcell_rtf(joint_names: list[str], q: np.ndarray, seconds: float) -> float:
    spec = workcell_spec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
    sim = Simulation(spec.compile(), joint_names)
    sim.set_joint_positions(q)
    start = time.process_time()
    sim.hold(seconds)
    return seconds / (time.process_time() - start)


def fold_cycle(
    edge: float, options: OptionSet, joint_names: list[str], q: np.ndarray
) -> CycleTiming:
    """Rest, carry a sleeve end over the centre, settle: one :class:`CycleTiming`."""
    spec = workcell_spec()
    garment = add_garment(
        spec,
        T_SHIRT,
        keypoints_m={"sleeve_end": SLEEVE_END},
        position=(0.95, 0.0),
        yaw=np.pi / 2,
        fabric=Fabric(edge_length=edge, self_collision=options.self_collision),
        solver=options.solver,
        robot_contact=False,  # as in the pipeline's scenes (graphcloth.pipeline.scene)
        table_plane=options.table_plane,
    )
    model = spec.compile()
    sim = Simulation(model, joint_names)
    sim.set_joint_positions(q)
    cloth = Cloth(model, sim.data, garment)
    settle(sim, 3.0, cloth=cloth, rest_speed=0.005)  # at rest before the timed cycle
    sim.hold(0.1)  # asleep, where sleeping is on
    began_sim, began_cpu = sim.time, time.process_time()
    sim.hold(REST_S)
    vertex = garment.keypoint_vertices["sleeve_end"]
    start = cloth.vertices()[vertex]
    goal = start + 0.8 * (cloth.vertices().mean(axis=0) - start)
    goal[2] = start[2]
    waypoints = [start, start + [0, 0, 0.06], [goal[0], goal[1], start[2] + 0.06], goal]
    cloth.pin_vertex(vertex, waypoints[0])
    dt = model.opt.timestep
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=False):
        steps = max(1, int(np.ceil(np.linalg.norm(np.subtract(b, a)) / (CARRY_SPEED * dt))))
        for k in range(1, steps + 1):
            cloth.move_pin(np.asarray(a) + (np.subtract(b, a)) * k / steps)
            sim.step()
    cloth.unpin()
    settle(sim, SETTLE_S)
    cpu = time.process_time() - began_cpu
    return CycleTiming(cpu, sim.time - began_sim, cloth.vertex_count, cloth.vertices()[vertex])


def rtf_table(edges: tuple[float, ...]) -> None:
    """Print the RTF of each option set by edge length, with ratios against the first set."""
    baxter = load_baxter()
    names, q = baxter.full_joint_names, baxter.neutral()
    bare = _workcell_rtf(names, q, 4.0)
    print(f"workcell without cloth (discrete integrator): RTF {bare:.1f}")
    print(f"fold-like cycle: {REST_S} s rest, a 6 cm lift and carry, {SETTLE_S} s settle")
    print(
        f"{'edge m':>7} {'verts':>5} {'option set':>26} {'RTF':>6} {'vs first':>8} {'place mm':>8}"
    )
    for edge in edges:
        rows = {o.label: fold_cycle(edge, o, names, q) for o in OPTION_SETS}
        reference = rows[OPTION_SETS[0].label]
        for label, row in rows.items():
            moved = 1000 * np.linalg.norm(row.carried_end[:2] - reference.carried_end[:2])
            print(
                f"{edge:7.2f} {row.vertex_count:5d} {label:>26} {row.rtf:6.2f} "
                f"{row.rtf / reference.rtf:8.2f} {moved:8.1f}"
            )
    print("RTF = simulated s per CPU s of this process")


SPLIT = ("perception", "task planning", "motion planning", "physics", "python")


def fold_steps(category: str, **scene_options) -> list[dict[str, float]]:
    """Per-step wall seconds of a simulated fold by stage, its RTF and placement error."""
    from graphcloth.pipeline.folding import run_fold_episode
    from graphcloth.pipeline.scene import make_scene

    rows = []
    with make_scene(category, seed=0, **scene_options) as scene:
        timer = scene.simulation.data.timer[mujoco.mjtTimer.mjTIMER_STEP]
        physics, simulated = timer.duration, scene.simulation.time
        result = run_fold_episode(scene, category=category)
        physics, simulated = timer.duration - physics, scene.simulation.time - simulated
    # the episode's physics and simulated time, shared out by each step's simulation wall time
    total_sim_wall = sum(s.timings.simulation_s for s in result.steps) or 1.0
    for step in result.steps:
        share = step.timings.simulation_s / total_sim_wall
        step_physics = share * physics
        rows.append(
            {
                "perception": step.timings.perception_s,
                "task planning": step.timings.task_planning_s,
                "motion planning": step.timings.motion_planning_s,
                "physics": step_physics,
                "python": step.timings.simulation_s - step_physics,
                "total": step.timings.total_s,
                "rtf": share * simulated / step.timings.total_s,
                "error_cm": np.nan if step.error_m is None else 100 * step.error_m,
            }
        )
    return rows


#: The faster scene settings the fold table compares with the defaults (not the defaults:
#: they change fold placements, see the README).
FAST_SCENE = {"table_plane": True, "solver": ClothSolver(tolerance=1e-6)}


def fold_step_table(category: str) -> None:
    """Print the per-step split of a fold with the defaults and with :data:`FAST_SCENE`."""
    print(f"fold of a {category} (seed 0), wall seconds per step (physics: mj_step's own timer)")
    runs = {"defaults": fold_steps(category), "fast": fold_steps(category, **FAST_SCENE)}
    print(f"fast: {FAST_SCENE}")
    header = " ".join(f"{s:>15}" for s in SPLIT)
    print(f"{'run':>9} {'step':>4} {header}   total   RTF  error cm")
    for label, rows in runs.items():
        for k, row in enumerate(rows):
            cells = " ".join(f"{row[s]:15.3f}" for s in SPLIT)
            print(
                f"{label:>9} {k:4d} {cells} {row['total']:7.2f} {row['rtf']:5.2f} "
                f"{row['error_cm']:9.2f}"
            )
    mean = {label: np.mean([r["total"] for r in rows]) for label, rows in runs.items()}
    print(
        f"mean step: defaults {mean['defaults']:.2f} s, fast {mean['fast']:.2f} s, "
        f"{mean['defaults'] / mean['fast']:.2f}x"
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two mesh sizes, a 2-step fold")
    args = parser.parse_args(argv)
    rtf_table((0.05, 0.03) if args.quick else (0.06, 0.05, 0.04, 0.03, 0.025))
    fold_step_table("vest" if args.quick else "short-sleeve-top")


if __name__ == "__main__":
    main()
