"""What the first pick's pinch holds per layer spacing, with and without the pinch filter.

Run: ``PYTHONPATH=. python benchmarks/bench_bin_pinch.py [--quick] [--carts 0 20]
[--detection oracle]``.

For each cart (3 garments, the bin-picking defaults) the first pick is chosen as the episode
chooses it (:func:`graphcloth.pipeline.bin_picking.chain_filters`) with
``BinPickConfig.layer_spacing`` set to each of 2, 4, 6, 8 and 10 mm (the fingertips half of it
into a flat item), with the chain's ``pinch`` filter and without it (then the fingertips go to
the window's middle where one exists, else half the spacing below the seen surface). The
grasp model (:func:`robots.pile_grasp.fingers_volume`, the cloth's radius as margin) is closed
there at four gripper yaws (0, 45, 90, 135 degrees): items held, one, two or more, or none.
Static: no arm moves. Tuning carts only (0-19).

``--drift S``: instead, how far the cart's cloth still moves after the scene's settling (which
stops once every vertex is slower than 5 cm/s): the largest and median vertex height change and
the largest horizontal move after ``S`` more simulated seconds with the robot still, no air
drag (what the first view sees against where the cloth is when the fingers close).
"""

from __future__ import annotations

import argparse
import os
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

SPACINGS_MM = (2, 4, 6, 8, 10)


def _pose(xyz: np.ndarray, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2] = [c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]
    pose[:3, 3] = xyz
    return pose


def main(argv: list[str] | None = None) -> None:
    import torch

    from graphcloth.grasp.base import GraspError
    from graphcloth.grasp.filter_chain import grasp_boxes
    from graphcloth.pipeline.bin_config import BinPickConfig
    from graphcloth.pipeline.bin_detect import detect_boxes
    from graphcloth.pipeline.bin_picking import chain_filters, pinch_descent
    from graphcloth.pipeline.bin_scene import BinScene
    from graphcloth.pipeline.storing import named_segmenter
    from robots.pile_grasp import BAXTER_GRIPPER, _surface_points, fingers_volume

    torch.set_num_threads(1)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--carts", type=int, nargs=2, default=(0, 20), help="seeds [a, b)")
    parser.add_argument("--detection", default="oracle", choices=("oracle", "felzenszwalb"))
    parser.add_argument("--drift", type=float, default=None, help="simulated seconds")
    parser.add_argument("--quick", action="store_true", help="carts 0-2 only")
    args = parser.parse_args(argv)
    if args.quick:
        args.carts = (0, 3)
    if args.drift is not None:
        _drift(range(*args.carts), args.drift)
        return
    segmenter = named_segmenter(args.detection)
    holds: dict[tuple[int, bool], list[int]] = {}
    for seed in range(*args.carts):
        with BinScene(BinPickConfig(items=3, seed=seed)) as scene:
            view = scene.view()
            heights = scene.heights(view)
            labels = (
                view.labels.astype(np.int32)
                if segmenter is None
                else np.asarray(segmenter.segment(view.rgb, view.depth).labels)
            )
            boxes = detect_boxes(labels, scene.cart_contents(view), min_pixels=60)
            points = [
                _surface_points(v, c.garment.triangles)[0]
                for v, c in zip(scene.pile.vertices(), scene.pile.clothes, strict=True)
            ]
            base = scene.config
            for spacing in SPACINGS_MM:
                for pinch in (True, False):
                    scene.config = replace(base, layer_spacing=spacing / 1000.0)
                    descent = pinch_descent(scene, view, heights)
                    filters = chain_filters(scene, view, descent)
                    if not pinch:
                        filters.pop("pinch")
                    try:
                        chosen = grasp_boxes(boxes, view.depth, heights=heights, **filters)
                    except GraspError:
                        continue
                    best = chosen.points.best
                    own = boxes[chosen.box].pixels(heights.shape)
                    surface = view.camera.pixel_to_world(best.xy[0], best.xy[1], best.depth)
                    tip = float(descent.tips(np.array([best.xy]), own)[0])
                    if np.isnan(tip):  # only without the filter: half the spacing in
                        tip = float(surface[2]) - spacing / 2000.0
                    centre = np.array([surface[0], surface[1], tip + BAXTER_GRIPPER.pad_length / 2])
                    holds.setdefault((spacing, pinch), []).extend(
                        sum(bool(fingers_volume(p, _pose(centre, yaw), margin=0.003).any())
                            for p in points)
                        for yaw in np.radians([0.0, 45.0, 90.0, 135.0])
                    )  # fmt: skip
            scene.config = base
        print(f"cart {seed} done", flush=True)
    print(f"\ncarts {args.carts[0]}..{args.carts[1] - 1}, {args.detection} boxes, 4 yaws each\n")
    print("| layer spacing | pinch filter | one item | two or more | none |")
    print("|---|---|---|---|---|")
    for (spacing, pinch), held in holds.items():
        held = np.array(held)
        print(f"| {spacing} mm | {'yes' if pinch else 'no'} | {(held == 1).sum()}/{len(held)} | "
              f"{(held > 1).sum()} | {(held == 0).sum()} |")  # fmt: skip


def _drift(seeds, seconds: float) -> None:
    from graphcloth.pipeline.bin_config import BinPickConfig
    from graphcloth.pipeline.bin_scene import BinScene

    print("| cart | settling, simulated s | fastest vertex then, mm/s | largest height change, mm "
          "| median, mm | largest horizontal move, mm |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for seed in seeds:
        with BinScene(BinPickConfig(items=3, seed=seed)) as scene:
            before = np.concatenate(scene.pile.vertices())
            speed = scene.pile.max_speed()
            scene.pile.settle(
                scene.simulation, seconds, min_seconds=seconds, rest_speed=1e-9, air_drag=0.0
            )
            moved = np.concatenate(scene.pile.vertices()) - before
        print(f"| {seed} | {scene.settled_s:.2f} | {1000 * speed:.1f} | "
              f"{1000 * np.abs(moved[:, 2]).max():.1f} | {1000 * np.median(moved[:, 2]):.2f} | "
              f"{1000 * np.linalg.norm(moved[:, :2], axis=1).max():.1f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
