"""Speed of simulated cloth by mesh size and option set, and the wall time of a fold per step.

Run: ``python benchmarks/bench_sim.py [--quick]``.

Cloth: real-time factor by mesh size and option set. A T-shirt outline is meshed at several
edge lengths and laid on the table of the workcell with Baxter; each row runs one fold-like
cycle: the cloth rests while the arm would travel to the grasp (``REST_S``), a sleeve end is
pinned, lifted 6 cm, carried over the garment's centre and let go, and the cloth settles
(``SETTLE_S``). The real-time factor (RTF) is simulated seconds per CPU second of this process
(single-threaded MuJoCo: what a step costs whatever else shares the cores). Option sets: the
table top as a box (the cloth meets it triangle by triangle) or as a plane (vertex by vertex,
``add_garment(..., table_plane=True)``), the Newton solver instead of CG, sleeping resting
cloth, the solver tolerance, 4 ms time steps and no self-collision (folded layers then
interpenetrate), see :data:`OPTION_SETS`. Ratios are against the first set at the same edge
length, measured in the same run, back to back; ``place mm`` is how far the carried vertex
ends from where the first set left it. Each row also splits the cycle's CPU seconds by
MuJoCo's own stage timers (``data.timer``, counting CPU seconds here): the constraint solver,
collision detection, the rest of ``mj_step`` and the Python around it. The workcell without
cloth is the floor of what a step can cost.

Fold steps: simulated folds (``--quick``: a short sleeve top, seed 0; else the three study
garments, seeds 0 and 2; ``--garments`` / ``--seeds`` / ``--configs`` choose) under the
configurations of :data:`FOLD_CONFIGS` (default: ``today``, the settings before the 4 cm mesh
and 4 ms Newton steps, and ``now``, the defaults), one after the other in the same process on
the same seeds: each step's CPU seconds (this process, ``time.process_time``: grounding,
planning and simulation, whatever else shares the cores) split into the garment scene's
``mj_step`` by stage, the robot-only scene's and the rest (grounding, planning, rendering,
Python), the simulated seconds beside the cloth and in the robot-only scene, the placement
error and the diagnostics of a miss (grasp offset, the held vertex's error at the release,
how far the garment under the place moved; cm) with its cause.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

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
STUDY_GARMENTS = ("short-sleeve-top", "long-sleeve-top", "trousers")


@dataclass(frozen=True)
class OptionSet:
    """A row of the table: how the table top is met, solver settings, self-collision."""

    label: str
    table_plane: bool = False
    solver: ClothSolver = ClothSolver()
    self_collision: bool = True


OPTION_SETS = (
    OptionSet("box (before)"),
    OptionSet("Newton", solver=ClothSolver(method="newton")),
    OptionSet("4 ms steps", solver=ClothSolver(timestep=0.004)),
    OptionSet("Newton, 4 ms steps", solver=ClothSolver(timestep=0.004, method="newton")),
    OptionSet("plane", table_plane=True),
    OptionSet("plane, sleep", table_plane=True, solver=ClothSolver(sleep=True)),
    OptionSet("plane, tolerance 1e-6", table_plane=True, solver=ClothSolver(tolerance=1e-6)),
    OptionSet("plane, 4 ms steps", table_plane=True, solver=ClothSolver(timestep=0.004)),
    OptionSet("plane, no self-collision", table_plane=True, self_collision=False),
)


#: MuJoCo's own stage timers (``data.timer``) the split reads: the constraint solver, collision
#: detection (self-collision and cloth against the table) and the whole ``mj_step``; the rest of
#: a step is kinematics, the flex's elasticity and the integration.
STAGE_TIMERS = {
    "constraint": mujoco.mjtTimer.mjTIMER_CONSTRAINT,
    "collision": mujoco.mjtTimer.mjTIMER_POS_COLLISION,
    "step": mujoco.mjtTimer.mjTIMER_STEP,
}


@contextmanager
def stage_timing() -> Iterator[None]:
    """Let MuJoCo's stage timers count CPU seconds of this process while inside."""
    previous = mujoco.get_mjcb_time()
    mujoco.set_mjcb_time(time.process_time)
    try:
        yield
    finally:
        mujoco.set_mjcb_time(previous)


def stage_seconds(data: mujoco.MjData) -> dict[str, float]:
    """CPU seconds each of :data:`STAGE_TIMERS` has counted so far in ``data``."""
    return {name: float(data.timer[timer].duration) for name, timer in STAGE_TIMERS.items()}


def stage_split(before: dict[str, float], after: dict[str, float]) -> dict[str, float]:
    """CPU seconds of ``mj_step`` between two :func:`stage_seconds` readings: ``constraint``,
    ``collision``, ``other`` (the rest of the step) and ``step`` (all of it)."""
    spent = {name: after[name] - before[name] for name in STAGE_TIMERS}
    spent["other"] = spent["step"] - spent["constraint"] - spent["collision"]
    return spent


@dataclass(frozen=True)
class CycleTiming:
    """CPU seconds and simulated seconds of one fold-like cycle, where the vertex ended, and
    the CPU seconds of ``mj_step`` by stage (:func:`stage_split`)."""

    cpu_s: float
    simulated_s: float
    vertex_count: int
    carried_end: np.ndarray
    stages: dict[str, float] = field(default_factory=dict)

    def share(self, stage: str) -> float:
        """Fraction of the cycle's CPU seconds spent in one stage of ``mj_step``."""
        return self.stages[stage] / self.cpu_s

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
    began_sim, began_cpu, began_stages = sim.time, time.process_time(), stage_seconds(sim.data)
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
    stages = stage_split(began_stages, stage_seconds(sim.data))
    return CycleTiming(
        cpu, sim.time - began_sim, cloth.vertex_count, cloth.vertices()[vertex], stages
    )


def rtf_table(edges: tuple[float, ...]) -> None:
    """Print the RTF of each option set by edge length, with ratios against the first set."""
    baxter = load_baxter()
    names, q = baxter.full_joint_names, baxter.neutral()
    bare = _workcell_rtf(names, q, 4.0)
    print(f"workcell without cloth (discrete integrator): RTF {bare:.1f}")
    print(f"fold-like cycle: {REST_S} s rest, a 6 cm lift and carry, {SETTLE_S} s settle")
    print(
        f"{'edge m':>7} {'verts':>5} {'option set':>26} {'RTF':>6} {'vs first':>8} {'place mm':>8}"
        f" {'solver':>6} {'collide':>7} {'other':>6} {'Python':>6}"
    )
    for edge in edges:
        with stage_timing():
            rows = {o.label: fold_cycle(edge, o, names, q) for o in OPTION_SETS}
        reference = rows[OPTION_SETS[0].label]
        for label, row in rows.items():
            moved = 1000 * np.linalg.norm(row.carried_end[:2] - reference.carried_end[:2])
            print(
                f"{edge:7.2f} {row.vertex_count:5d} {label:>26} {row.rtf:6.2f} "
                f"{row.rtf / reference.rtf:8.2f} {moved:8.1f} {row.share('constraint'):6.0%} "
                f"{row.share('collision'):7.0%} {row.share('other'):6.0%} "
                f"{1 - row.share('step'):6.0%}"
            )
    print(
        "RTF = simulated s per CPU s of this process; shares of the cycle's CPU s: the "
        "constraint solver, collision detection, the rest of mj_step (kinematics, flex "
        "elasticity, integration) and the Python around the steps"
    )


#: The fold configurations the step table compares, in one run on the same seeds: each is
#: (``FoldConfig`` fields, ``make_scene`` options over the fold task's layout,
#: :func:`graphcloth.pipeline.scene.fold_scene_fields`). ``before``: the arm stopping at every 1 cm
#: waypoint of its Cartesian moves, every motion simulated beside the cloth, on the 3 cm mesh
#: with 2 ms CG steps; ``today``: the timing of the second pass on that scene (the defaults
#: until the solver and mesh change); ``now``: the defaults; the rest: one change each.
TODAY_SCENE = {"edge_length": 0.03, "solver": ClothSolver()}
FOLD_CONFIGS = {
    "before": ({"timing": "stop", "robot_only_transits": False}, TODAY_SCENE),
    "today": ({}, TODAY_SCENE),
    "now": ({}, {}),
    "e04": ({}, {"edge_length": 0.04, "solver": ClothSolver()}),
    "newton": ({}, {"edge_length": 0.03, "solver": ClothSolver(method="newton")}),
    "n-4ms": ({}, {"edge_length": 0.03, "solver": ClothSolver(timestep=0.004, method="newton")}),
    "4ms-tol": (
        {},
        {"edge_length": 0.03, "solver": ClothSolver(timestep=0.004, tolerance=1e-6)},
    ),
    "plane-4ms": (
        {},
        {"edge_length": 0.03, "table_plane": True, "solver": ClothSolver(timestep=0.004)},
    ),
    # the release laid onto the layer under the place (README, "Laying a fold down")
    "low-rel": ({"release_height": 0.004}, {}),
    "eased": ({"release_open_s": 0.3}, {}),
    "no-over": ({"overfold": 0.0}, {}),
    # ten times the cloth's damping (README, "A fold that springs back")
    "damp02": ({}, {"cloth_damping": 0.02}),
    # every fold holding all the vertices in reach, a rigid patch (README, "The grasp")
    "patch": ({"pinch_roles": ()}, {}),
    # the sleeve folds pinching one vertex
    "pinch": ({"pinch_roles": ("sleeve_left", "sleeve_right")}, {}),
    # the held patch turned over with the arc (graphcloth.pipeline.patch_turn)
    "turn": ({"turn_patch": True}, {}),
    # the sleeve folds' patches turned over
    "turnsl": ({"turn_roles": ("sleeve_left", "sleeve_right")}, {}),
    # every patch turned, the arc 3 cm past its release and slid back onto it
    "turnslide": ({"turn_patch": True, "slide_back": 0.03}, {}),
}


def fold_steps(
    category: str, seed: int, config: dict, scene_options: dict
) -> list[dict[str, float]]:
    """CPU seconds, simulated seconds (garment scene, robot-only scene) and placement error
    of each step of a simulated fold (the step's grounding, planning and execution)."""
    from graphcloth.pipeline import folding
    from graphcloth.pipeline.config import FoldConfig
    from graphcloth.pipeline.scene import fold_scene_fields, make_scene

    rows: list[dict[str, float]] = []
    original = folding.run_step

    def measured(scene, *args, **kwargs):
        cpu, cloth, robot = time.process_time(), scene.simulation.time, scene.robot_simulation.time
        stages = stage_seconds(scene.simulation.data)
        robot_stages = stage_seconds(scene.robot_simulation.data)
        try:
            return original(scene, *args, **kwargs)
        finally:
            split = stage_split(stages, stage_seconds(scene.simulation.data))
            robot_step = stage_split(robot_stages, stage_seconds(scene.robot_simulation.data))
            row = {
                "cpu": time.process_time() - cpu,
                "cloth_s": scene.simulation.time - cloth,
                "robot_s": scene.robot_simulation.time - robot,
                **{f"{name}_cpu": split[name] for name in ("constraint", "collision", "other")},
                "robot_cpu": robot_step["step"],
            }
            # grounding, planning, rendering and the Python around the steps
            row["rest_cpu"] = row["cpu"] - split["step"] - robot_step["step"]
            rows.append(row)

    folding.run_step = measured  # the benchmark's own timer around each step
    try:
        with (
            stage_timing(),
            make_scene(category, seed=seed, **fold_scene_fields(category, scene_options)) as scene,
        ):
            result = folding.run_fold_episode(
                scene, FoldConfig(**config), category=category, rng=seed + 1
            )
    finally:
        folding.run_step = original
    for row, step in zip(rows, result.steps, strict=False):
        row["error_cm"] = np.nan if step.error_m is None else 100 * step.error_m
        row["placed"] = bool(step.placed_correctly)
        for key in ("grasp_offset_m", "release_error_m", "place_drift_m"):
            value = getattr(step, key)
            row[key] = np.nan if value is None else 100 * value
        row["cause"] = step.cause or "-"
        row["rest"] = step.rest or "-"
    return rows


def fold_step_table(
    garments: tuple[str, ...],
    seeds: tuple[int, ...],
    configs: tuple[str, ...] = tuple(FOLD_CONFIGS),
) -> None:
    """Print each fold step's CPU time and error under ``configs`` (names in
    :data:`FOLD_CONFIGS`), each on the same seeds."""
    print("fold steps: CPU s of this process per step (grounding, planning, simulation); of it,")
    print("the garment scene's mj_step by stage (solver, collide, other), the robot-only scene's")
    print("and the rest (grounding, planning, rendering, Python)")
    print(f"{'config':>7} {'garment':>17} {'seed':>4} {'step':>4} {'CPU s':>6} "
          f"{'solver':>6} {'collide':>7} {'other':>6} {'robot':>5} {'rest':>5} "
          f"{'cloth sim s':>11} {'robot sim s':>11} {'error cm':>8} {'grasp off':>9} "
          f"{'at release':>10} {'drift':>6}  cause; rest after the release")  # fmt: skip
    totals = {label: [] for label in configs}
    placed = {label: 0 for label in configs}
    for garment in garments:
        for seed in seeds:
            for label in configs:
                for k, row in enumerate(fold_steps(garment, seed, *FOLD_CONFIGS[label])):
                    totals[label].append(row)
                    placed[label] += row["placed"]
                    print(
                        f"{label:>7} {garment:>17} {seed:4d} {k:4d} {row['cpu']:6.2f} "
                        f"{row['constraint_cpu']:6.2f} {row['collision_cpu']:7.2f} "
                        f"{row['other_cpu']:6.2f} {row['robot_cpu']:5.2f} {row['rest_cpu']:5.2f} "
                        f"{row['cloth_s']:11.2f} {row['robot_s']:11.2f} {row['error_cm']:8.2f} "
                        f"{row['grasp_offset_m']:9.2f} {row['release_error_m']:10.2f} "
                        f"{row['place_drift_m']:6.2f}  {row['cause']}; {row['rest']}"
                    )
    parts = ("constraint_cpu", "collision_cpu", "other_cpu", "robot_cpu", "rest_cpu")
    for label, steps in totals.items():
        mean = {key: np.mean([row[key] for row in steps]) for key in ("cpu", *parts)}
        split = ", ".join(f"{key[:-4]} {mean[key]:.2f}" for key in parts)
        print(
            f"{label}: mean step {mean['cpu']:.2f} CPU s over {len(steps)} steps ({split}), "
            f"{placed[label]} placed within 3 cm"
        )
    for base in ("before", "today"):
        if base in totals and "now" in totals:
            ratio = np.mean([r["cpu"] for r in totals[base]]) / np.mean(
                [r["cpu"] for r in totals["now"]]
            )
            print(f"speed-up {base} -> now: {ratio:.2f}x")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two mesh sizes, one fold")
    parser.add_argument("--no-rtf", action="store_true", help="only the fold steps")
    parser.add_argument("--garments", nargs="+", default=None, help="fold these garments")
    parser.add_argument("--seeds", nargs="+", type=int, default=None, help="garment seeds")
    parser.add_argument(
        "--configs", nargs="+", choices=tuple(FOLD_CONFIGS), default=["today", "now"]
    )
    args = parser.parse_args(argv)
    if not args.no_rtf:
        rtf_table((0.05, 0.03) if args.quick else (0.06, 0.05, 0.04, 0.03, 0.025))
    default = ("short-sleeve-top",) if args.quick else STUDY_GARMENTS
    garments = tuple(args.garments) if args.garments else default
    seeds = tuple(args.seeds) if args.seeds else ((0,) if args.quick else (0, 2))
    fold_step_table(garments, seeds, tuple(args.configs))


if __name__ == "__main__":
    main()
