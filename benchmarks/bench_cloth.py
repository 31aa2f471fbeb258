"""Speed of simulated cloth by mesh size and solver option set, and where a fold step's time goes.

Run: ``python benchmarks/bench_cloth.py [--quick]``.

Real-time factor by mesh size and option set. A T-shirt outline is meshed at several edge
lengths and laid on the workcell's table with Baxter; each row runs one fold-like cycle: the
cloth rests while the arm would travel to the grasp (``REST_S``), a sleeve end is pinned, lifted
6 cm, carried over the garment's centre and let go, and the cloth settles (``SETTLE_S``). The
real-time factor (RTF) is simulated seconds per CPU second of this process (single-threaded
MuJoCo: what a step costs whatever else shares the cores). Option sets: the defaults
(:class:`robots.cloth.ClothSolver`), each faster option alone (solver tolerance 1e-6, sleeping
resting cloth, 4 ms time steps: none a default, see ``ClothSolver``; no self-collision: folded
layers then interpenetrate), and the three solver options together.
Ratios are against the defaults at the same edge length, measured in the same run, the option
sets of an edge length back to back (on a shared machine, read ratios, not absolute figures).
``place mm`` is how far the carried vertex ends from where the defaults left it.

Fold step split: a simulated fold of a short sleeve top (``--quick``: a vest), once with the
defaults and once with the three fast solver options, each step's wall time split into perception
(overhead render + segmentation), task planning, motion planning, physics (``mj_step``, from
MuJoCo's own timer), video rendering (a frame every 0.2 simulated s, as the CLI records) and the
Python between steps (the rest of the simulation stage).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, replace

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
DEFAULT = ClothSolver()
FAST = ClothSolver(tolerance=1e-6, sleep=True, timestep=0.004)


@dataclass(frozen=True)
class OptionSet:
    """A row of the table: solver settings and whether the cloth collides with itself."""

    label: str
    solver: ClothSolver
    self_collision: bool = True


OPTION_SETS = (
    OptionSet("default", DEFAULT),
    OptionSet("tolerance 1e-6", replace(DEFAULT, tolerance=1e-6)),
    OptionSet("sleep", replace(DEFAULT, sleep=True)),
    OptionSet("4 ms steps", replace(DEFAULT, timestep=0.004)),
    OptionSet("no self-collision", DEFAULT, self_collision=False),
    OptionSet("all three fast options", FAST),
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


def fold_cycle(edge: float, options: OptionSet, joint_names: list[str], q: np.ndarray):
    """Rest, carry a sleeve end over the centre, settle: one :class:`CycleTiming`."""
    spec = workcell_spec()
    fabric = Fabric(edge_length=edge, self_collision=options.self_collision)
    garment = add_garment(
        spec,
        T_SHIRT,
        keypoints_m={"sleeve_end": SLEEVE_END},
        position=(0.95, 0.0),
        yaw=np.pi / 2,
        fabric=fabric,
        solver=options.solver,
        robot_contact=False,  # as in the pipeline's scenes (graphcloth.pipeline.scene)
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
    """Print the RTF of each option set by edge length, with ratios against the defaults."""
    baxter = load_baxter()
    names, q = baxter.full_joint_names, baxter.neutral()
    print(f"fold-like cycle: {REST_S} s rest, a 6 cm lift and carry, {SETTLE_S} s settle")
    print(
        f"{'edge m':>7} {'verts':>5} {'option set':>24} {'RTF':>6} {'vs default':>10} "
        f"{'place mm':>8}"
    )
    for edge in edges:
        rows = {o.label: fold_cycle(edge, o, names, q) for o in OPTION_SETS}
        reference = rows["default"]
        for label, row in rows.items():
            moved = 1000 * np.linalg.norm(row.carried_end[:2] - reference.carried_end[:2])
            print(
                f"{edge:7.2f} {row.vertex_count:5d} {label:>24} {row.rtf:6.2f} "
                f"{row.rtf / reference.rtf:10.2f} {moved:8.1f}"
            )
    print("RTF = simulated s per CPU s of this process")


SPLIT = ("perception", "task planning", "motion planning", "physics", "video", "python")


def fold_split(category: str, solver: ClothSolver) -> tuple[dict[str, float], int, float]:
    """Per-stage wall seconds of a simulated fold (summed over its steps), its step count and
    its correct fraction."""
    from graphcloth.pipeline.episodes import fold

    from graphcloth.pipeline.scene import make_scene

    with make_scene(category, seed=0, solver=solver) as scene:
        data = scene.simulation.data
        video = [0.0]

        def frame() -> None:
            began = time.perf_counter()
            scene.video_frame()
            video[0] += time.perf_counter() - began

        physics_before = data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration
        result = fold(scene, category, on_frame=frame)
        physics = data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration - physics_before
    steps = result.steps
    simulation = sum(s.timings.simulation_s for s in steps)
    split = {
        "perception": sum(s.timings.perception_s for s in steps),
        "task planning": sum(s.timings.task_planning_s for s in steps),
        "motion planning": sum(s.timings.motion_planning_s for s in steps),
        "physics": physics,
        "video": video[0],
        "python": simulation - physics - video[0],
    }
    return split, len(steps), float(result.correct_fraction)


def fold_step_table(category: str) -> None:
    """Print the per-step split of a fold with the default and the fast solver settings."""
    reference, n_reference, correct_reference = fold_split(category, DEFAULT)
    new, n_new, correct_new = fold_split(category, FAST)
    print(f"fold of a {category} (seed 0), wall seconds per step (physics: mj_step's own timer)")
    print(f"{'stage':>16} {'default':>8} {'fast':>8} {'ratio':>10}")
    for stage in (*SPLIT, "total"):
        old = sum(reference.values()) if stage == "total" else reference[stage]
        now = sum(new.values()) if stage == "total" else new[stage]
        old, now = old / max(n_reference, 1), now / max(n_new, 1)
        print(f"{stage:>16} {old:8.2f} {now:8.2f} {old / max(now, 1e-9):10.2f}")
    print(f"correct fraction: default {correct_reference:.2f}, fast {correct_new:.2f}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two mesh sizes, a vest fold")
    args = parser.parse_args(argv)
    rtf_table((0.05, 0.03) if args.quick else (0.06, 0.05, 0.04, 0.03, 0.025))
    fold_step_table("vest" if args.quick else "short-sleeve-top")


if __name__ == "__main__":
    main()
