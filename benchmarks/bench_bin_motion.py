"""How long the picking motion takes, planned only (no cloth simulated): both motions, the
straight moves stopping at every 1 cm step.

    PYTHONPATH=. python benchmarks/bench_bin_motion.py [--quick] [--depths 0.024 0.04]

Grasp frames at the cart's centre and 10 cm in from two walls, at each height above the floor
given; per motion: the planned cycle (home -> grasp -> release -> home, seconds; the
simulated pick adds the two 0.5 s gripper dwells), its ratio to the study's 13 s a pick, and
when the fingers close. ``--quick``: the cart's centre at the first height only.
"""

from __future__ import annotations

import argparse
import json

import numpy as np


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depths", type=float, nargs="+", default=[0.024, 0.04])
    parser.add_argument("--quick", action="store_true", help="the cart's centre, first height")
    args = parser.parse_args(argv)

    from graphcloth.pipeline.bin_config import BinPickConfig
    from graphcloth.pipeline.bin_motion import plan_pick_motion
    from graphcloth.pipeline.bin_results import STUDY
    from planners.motion import MotionPlanner
    from robots.baxter import PARKED_POSE, load_baxter
    from robots.cart import DropOff, cart_workcell
    from robots.scene import workcell_obstacles

    config = BinPickConfig()
    drop_off = DropOff()
    workcell = cart_workcell(drop_off=drop_off)
    cart = workcell.cart
    planner = MotionPlanner(load_baxter("right").add_obstacles(workcell_obstacles(workcell)))
    home = np.array(PARKED_POSE["right"], dtype=float)
    release = np.array([*drop_off.center_xy, workcell.table.top_z + config.release_height])
    centre = np.asarray(cart.center_xy, dtype=float)
    spots = [centre] if args.quick else [centre, centre + (-0.1, 0.1), centre + (0.1, -0.1)]
    depths = args.depths[:1] if args.quick else args.depths
    for mode in ("planner", "waypoints"):
        cycles, closes = [], []
        for n, xy in enumerate(spots):
            for depth in depths:
                grasp = np.array([*xy, cart.floor_z + depth])
                motion = plan_pick_motion(
                    planner, grasp, release, start=home, home=home, mode=mode,
                    waypoint_z=cart.rim_z + config.above_cart,
                    approach_height=config.approach_height, rng=n + 1,
                )  # fmt: skip
                cycles.append(motion.duration_s)
                closes.append(motion.trajectory.gripper_events[0].time)
        print(json.dumps({
            "motion": mode, "grasps": len(cycles),
            "cycle_s": [round(min(cycles), 2), round(max(cycles), 2)],
            "cycle_over_study": [round(min(cycles) / STUDY["seconds_per_pick"], 2),
                                 round(max(cycles) / STUDY["seconds_per_pick"], 2)],
            "close_s": [round(min(closes), 2), round(max(closes), 2)],
        }), flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
