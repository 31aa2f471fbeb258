"""Speed of simulated cloth by mesh size, and the wall time of a simulated fold per step.

Run: ``python benchmarks/bench_sim.py [--quick]``.

Cloth: steps per second and real-time factor by mesh size.

A T-shirt outline is meshed at several edge lengths and laid on the table of the workcell with
Baxter; each row times MuJoCo steps of the whole scene (cloth at rest on the table, Baxter
holding its ready pose) and of a garment being dragged (lifted cloth, changing contacts).
Peers measured in the same run: the same workcell without cloth (the ratio says what the cloth
costs), the same garment with MuJoCo's Newton solver instead of CG (the solver
:func:`robots.cloth.add_garment` picks) and without self-collision.

Fold steps: a simulated fold (``--quick``: a vest, 2 steps; else a short sleeve top, 4 steps)
with each step's wall time split into perception, task planning, motion planning and
simulation, as ratios against the perception stage of the same run.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from robots.baxter import load_baxter
from robots.cloth import Cloth, Fabric, add_garment, drag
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


def _steps_per_second(sim: Simulation, steps: int) -> float:
    # CPU time of this (single-threaded) process: what a step costs, whatever else shares
    # the cores; on an idle machine it equals wall time
    start = time.process_time()
    sim.step(steps)
    return steps / (time.process_time() - start)


def _workcell_rate(joint_names: list[str], q: np.ndarray, steps: int) -> float:
    spec = workcell_spec()
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
    sim = Simulation(spec.compile(), joint_names)
    sim.set_joint_positions(q)
    return _steps_per_second(sim, steps)


def _cloth_scene(fabric: Fabric, joint_names: list[str], q: np.ndarray, *, newton: bool = False):
    spec = workcell_spec()
    garment = add_garment(spec, T_SHIRT, position=(0.95, 0.0), yaw=np.pi / 2, fabric=fabric)
    if newton:
        spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    model = spec.compile()
    sim = Simulation(model, joint_names)
    sim.set_joint_positions(q)
    sim.hold(0.1)  # let the cloth touch down: contacts in place
    return sim, Cloth(model, sim.data, garment)


STAGES = ("perception_s", "task_planning_s", "motion_planning_s", "simulation_s")


def bench_cloth(quick: bool) -> None:
    """Cloth steps per second by mesh size, against the workcell without cloth."""
    steps = 150 if quick else 500
    edges = (0.08, 0.05) if quick else (0.08, 0.06, 0.05, 0.04, 0.03)
    baxter = load_baxter()
    names, q = baxter.full_joint_names, baxter.neutral()
    bare = _workcell_rate(names, q, 20 * steps)
    print(f"workcell without cloth (discrete integrator): {bare:9.0f} steps/s")
    print(
        f"{'edge m':>7} {'vertices':>8} {'steps/s':>8} {'RTF':>6} {'vs bare':>8} "
        f"{'CG/Newton':>9} {'self/no-self':>12} {'drag steps/s':>12}"
    )
    for edge in edges:
        sim, cloth = _cloth_scene(Fabric(edge_length=edge), names, q)
        rate = _steps_per_second(sim, steps)
        dt = sim.model.opt.timestep
        drag_start = time.process_time()
        before = sim.time
        drag(sim, cloth, rng=0, distance=(0.1, 0.1), settle_s=0.2)
        drag_rate = (sim.time - before) / dt / (time.process_time() - drag_start)
        newton, _ = _cloth_scene(Fabric(edge_length=edge), names, q, newton=True)
        newton_rate = _steps_per_second(newton, steps)
        plain, _ = _cloth_scene(Fabric(edge_length=edge, self_collision=False), names, q)
        plain_rate = _steps_per_second(plain, steps)
        print(
            f"{edge:7.2f} {cloth.vertex_count:8d} {rate:8.0f} {rate * dt:6.2f} "
            f"{rate / bare:8.3f} {rate / newton_rate:9.2f} {rate / plain_rate:12.2f} "
            f"{drag_rate:12.0f}"
        )
    print("steps/s per CPU second of this process; RTF = simulated s per CPU s (2 ms steps)")


def bench_fold_steps(quick: bool) -> None:
    """Wall time of each step of a simulated fold, split by stage."""
    from graphcloth.pipeline.folding import run_fold_episode
    from graphcloth.pipeline.scene import make_scene
    from planners.timing import timed

    category = "vest" if quick else "short-sleeve-top"
    with timed() as building, make_scene(category, seed=0) as scene:
        built = building.seconds
        simulated = scene.simulation.time
        result = run_fold_episode(scene, category=category)
        simulated = scene.simulation.time - simulated
    print(f"fold of a {category}: scene built in {built:.2f} s, episode {result.wall_time_s:.2f} s")
    print(f"simulated {simulated:.1f} s: real-time factor {simulated / result.wall_time_s:.2f}")
    print("step  " + "  ".join(f"{s[:-2]:>15}" for s in STAGES) + "            total")
    for step in result.steps:
        timings = step.timings.to_json()
        cells = "  ".join(f"{timings[s]:15.3f}" for s in STAGES)
        print(f"{step.index:4d}  {cells}  {step.timings.total_s:15.3f}")
    totals = {s: sum(step.timings.to_json()[s] for step in result.steps) for s in STAGES}
    peer = max(totals["perception_s"], 1e-9)
    print("ratio to perception: " + ", ".join(f"{s[:-2]} {totals[s] / peer:.1f}x" for s in STAGES))
    print(f"correct fraction {result.correct_fraction}")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer mesh sizes, a 2-step fold")
    args = parser.parse_args(argv)
    bench_cloth(args.quick)
    bench_fold_steps(args.quick)


if __name__ == "__main__":
    main()
