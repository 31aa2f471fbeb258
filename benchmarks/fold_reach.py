"""Where Baxter reaches the fold workcell's table top-down: the reach band over x.

Run: ``PYTHONPATH=. python benchmarks/fold_reach.py [HEIGHT_M]``. For each y in
:data:`YS` (the arm on that side of the middle) and x from 0.30 to 0.92 m in 2 cm steps, a
collision-free top-down IK solve (``MotionPlanner.solve_ik`` with the fold workcell's
obstacles, 61 starts) for the grasp point HEIGHT_M (default 0.01) above the table top. One
JSON line per y: the x reached, the nearest and farthest of them, and the CPU seconds.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import torch

from graphcloth.pipeline.workcell import pipeline_workcell
from planners.motion import GoalUnreachable, MotionPlanner
from robots.baxter import load_baxter
from robots.scene import workcell_obstacles

#: The y of the rows, m: a garment's middle and its sides (trousers' legs, tops' sleeves).
YS = (-0.15, -0.05, 0.05, 0.15)
XS = np.round(np.arange(0.30, 0.921, 0.02), 3)


def main(height: float) -> None:
    torch.set_num_threads(1)
    workcell = pipeline_workcell((0.68, 0.0))
    obstacles = workcell_obstacles(workcell)
    z = workcell.table.top_z + height
    for y in YS:
        arm = "right" if y < 0 else "left"
        planner = MotionPlanner(load_baxter(arm).add_obstacles(obstacles))
        start = time.process_time()
        reached = []
        for x in XS:
            try:
                planner.solve_ik(np.array([x, y, z]), rng=0)
            except GoalUnreachable:
                continue
            reached.append(float(x))
        print(json.dumps({
            "y": y, "arm": arm, "height_m": height, "reached": reached,
            "nearest": min(reached, default=None), "farthest": max(reached, default=None),
            "cpu_s": round(time.process_time() - start, 1),
        }), flush=True)  # fmt: skip


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.01)
