"""Predicted against measured gain of flatten steps: the data behind ``FlattenConfig.step_risk_px``.

Runs flatten episodes with every planned step taken (``step_risk_px=None``) and prints, per
executed step, the error before, the plan's predicted error after
(:func:`graphcloth.pipeline.flattening.predicted_step_error`) and the measured error after,
pixels, then the summary the risk constant is read from. Tuning seeds only (0-4)::

    PYTHONPATH=. python benchmarks/flatten_risk.py --seeds 0 1 2 3 4 --steps 2
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch

from graphcloth.graphs import contour_graph
from graphcloth.pipeline.config import FLATTEN_STEP_RISK_PX, FlattenConfig
from graphcloth.pipeline.flattening import predicted_step_error, run_flatten_episode
from graphcloth.pipeline.scene import make_scene
from planners.task import Step, Target

CATEGORIES = ("long-sleeve-top", "short-sleeve-top", "trousers")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=2)
    parser.add_argument("--garments", nargs="+", default=list(CATEGORIES))
    parser.add_argument("--state", default="displaced")
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = FlattenConfig(max_steps=args.steps, step_risk_px=None)
    rows = []
    for category in args.garments:
        for seed in args.seeds:
            views: dict = {}

            def keep(record, seen=views) -> None:
                seen[record.step] = (record.observation, record.graph)

            with make_scene(category, seed=seed, state=args.state) as scene:
                goal = contour_graph(scene.flat_mask, n_nodes=config.n_nodes, category=category)
                result = run_flatten_episode(
                    scene, config, rng=seed + 1,
                    on_perception=keep,
                )  # fmt: skip
            errors = iter(result.errors[1:])
            for record in result.steps:
                if record.error_px is None:
                    continue
                after = next(errors)
                if record.reason is not None:
                    continue
                observation, current = views[record.index]
                step = Step(
                    Target(record.pick_node, tuple(record.pick_xy)),
                    Target(record.place_node, tuple(record.place_xy)),
                )
                before = result.errors[record.index]
                predicted = predicted_step_error(observation, current, goal, step, config.max_carry)
                row = dict(
                    garment=category, seed=seed, step=record.index, before=before,
                    predicted=predicted, after=after,
                )  # fmt: skip
                rows.append(row)
                print(json.dumps(row), flush=True)
    gain = np.array([r["before"] - r["predicted"] for r in rows])
    real = np.array([r["before"] - r["after"] for r in rows])
    shortfall = gain - real
    print(
        f"steps {len(rows)}; predicted gain mean {gain.mean():.2f} px, measured {real.mean():.2f}"
    )
    print(
        f"shortfall (predicted - measured gain): median {np.median(shortfall):.2f}, "
        f"mean {shortfall.mean():.2f}, 75th percentile {np.percentile(shortfall, 75):.2f} px"
    )
    for name, chosen in (
        (f"predicted gain < {FLATTEN_STEP_RISK_PX} px", gain < FLATTEN_STEP_RISK_PX),
        (f"predicted gain >= {FLATTEN_STEP_RISK_PX} px", gain >= FLATTEN_STEP_RISK_PX),
    ):
        if chosen.any():
            print(
                f"{name}: {chosen.sum()} steps, measured gain mean {real[chosen].mean():.2f} px, "
                f"{(real[chosen] < 0).sum()} raised e"
            )
    if len(rows) > 2:
        print(f"correlation predicted/measured gain {np.corrcoef(gain, real)[0, 1]:.2f}")


if __name__ == "__main__":
    main()
