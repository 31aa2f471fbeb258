"""Wall time of a simulated fold, per step, split into perception, task planning, motion
planning and simulation; ratios against the perception stage measured in the same run.

    python benchmarks/bench_pipeline.py [--quick]

``--quick`` folds a vest (2 steps); the full run folds a short sleeve top (4 steps).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

STAGES = ("perception_s", "task_planning_s", "motion_planning_s", "simulation_s")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 2-step fold")
    args = parser.parse_args(argv)
    from graphcloth.pipeline.episodes import fold
    from graphcloth.pipeline.experiments import FOLD_SELF_COLLISION
    from graphcloth.pipeline.scene import make_scene

    category = "vest" if args.quick else "short-sleeve-top"
    began = time.perf_counter()
    with make_scene(category, seed=0, self_collision=FOLD_SELF_COLLISION) as scene:
        built = time.perf_counter() - began
        simulated = scene.simulation.time
        result = fold(scene, category)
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


if __name__ == "__main__":
    main()
