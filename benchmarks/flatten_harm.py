"""What each flatten step did to the cloth: the data behind ``FlattenConfig.gain_slide``.

Runs the experiment's flatten episodes (``graphcloth experiment flatten``: garment ``seed``,
displaced, episode ``rng = seed + 1``) and prints one JSON line per episode and per executed
step: the error ``e`` before and after, the gain the contour model predicted without and with
the config's slide, and what the cloth did, read from the simulation (not seen by the
episode): how far the held vertex and the part of the garment more than 12 cm from the pick
moved, their ratio (1: the garment slid as a whole; 0: only the held part moved), the
vertices lying over another layer before and after (a part folded over or under), and those
at the pick; each episode's wall and CPU seconds. Then, per garment, the steps that raised
``e`` and the median ratio. Tuning seeds only::

    PYTHONPATH=. python benchmarks/flatten_harm.py --garment trousers --seeds 0 1 2 --steps 4
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import torch

from graphcloth.graphs import contour_graph
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.pipeline.flattening import predicted_step_error, run_flatten_episode
from graphcloth.pipeline.scene import make_scene
from planners.task import Step, Target

#: Vertices farther than this from the pick (horizontally, m) are "the rest of the garment".
FAR_M = 0.12
#: A vertex lies over another layer when one lies within this horizontal distance (m) and
#: more than this height below it (m; two stacked layers of the 3 mm-radius cloth: 6 mm).
STACK_XY_M, STACK_DZ_M = 0.02, 0.004


def stacked(vertices: np.ndarray) -> np.ndarray:
    """Which vertices (V, 3) lie over another layer, bool (V,)."""
    gap = np.linalg.norm(vertices[:, None, :2] - vertices[None, :, :2], axis=2)
    below = vertices[None, :, 2] < vertices[:, None, 2] - STACK_DZ_M
    return (below & (gap < STACK_XY_M)).any(axis=1)


def episode_steps(category: str, seed: int, config: FlattenConfig) -> list[dict]:
    """One episode's rows: the episode, then each executed step."""
    views: dict[int, tuple] = {}
    with make_scene(category, seed=seed, state="displaced") as scene:
        goal = contour_graph(scene.flat_mask, n_nodes=config.n_nodes, category=category)

        def keep(record, scene=scene) -> None:
            views[record.step] = (record.observation, record.graph, scene.cloth.vertices().copy())

        wall, cpu = time.perf_counter(), time.process_time()
        result = run_flatten_episode(scene, config, rng=seed + 1, on_perception=keep)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        last = scene.cloth.vertices().copy()
    rows = [dict(garment=category, seed=seed, errors=result.errors, score=result.score,
                 stopped=result.stopped, wall_s=wall, cpu_s=cpu,
                 steps=len(result.steps))]  # fmt: skip
    slide = config.slide_for(category)
    for record in result.steps:
        if record.error_px is None or record.grasped_vertex is None:
            continue
        k = record.index
        observation, current, before = views[k]
        after = views[k + 1][2] if k + 1 in views else last
        step = Step(
            Target(record.pick_node, tuple(record.pick_xy)),
            Target(record.place_node, tuple(record.place_xy)),
        )
        predicted = {
            share: predicted_step_error(
                observation, current, goal, step, config.max_carry, slide=share
            )
            for share in sorted({0.0, slide})
        }
        moved = np.linalg.norm((after - before)[:, :2], axis=1)
        pick = np.asarray(record.pick_target_m)
        far = np.linalg.norm(before[:, :2] - pick[:2], axis=1) > FAR_M
        held = float(moved[record.grasped_vertex])
        near = np.linalg.norm(before - pick, axis=1) <= config.grasp_radius
        rows.append(
            dict(
                garment=category, seed=seed, step=k, before=result.errors[k],
                after=record.error_px,
                predicted_gain={str(s): result.errors[k] - e for s, e in predicted.items()},
                held_move_m=held, far_move_m=float(moved[far].mean()),
                slid=float(moved[far].mean()) / held if held > 0 else None,
                stacked_before=int(stacked(before).sum()),
                stacked_after=int(stacked(after).sum()),
                stacked_at_pick=int(stacked(before)[near].sum()),
                grasp_offset_m=record.grasp_offset_m,
            )
        )  # fmt: skip
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--garment", required=True)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=4)
    parser.add_argument("--config", default="{}", help="FlattenConfig fields, JSON")
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = FlattenConfig.from_mapping({**json.loads(args.config), "max_steps": args.steps})
    steps = []
    for seed in args.seeds:
        for row in episode_steps(args.garment, seed, config):
            print(json.dumps(row), flush=True)
            if "step" in row:
                steps.append(row)
    worse = [r for r in steps if r["after"] > r["before"]]
    slid = [r["slid"] for r in steps if r["slid"] is not None]
    print(
        f"# {args.garment}: {len(steps)} steps, {len(worse)} raised e by "
        f"{sum(r['after'] - r['before'] for r in worse):.1f} px in all; far part / held vertex "
        f"moved a median {np.median(slid):.2f}; of the steps that raised e, "
        f"{sum(r['slid'] is not None and r['slid'] >= 0.7 for r in worse)} slid the garment "
        f"(ratio >= 0.7)"
    )


if __name__ == "__main__":
    main()
