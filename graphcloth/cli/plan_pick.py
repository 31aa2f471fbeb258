"""``graphcloth plan pick RGB --depth DEPTH --labels LABELS ...``: a pick plan over cloth areas.

Registered under ``graphcloth plan`` by :func:`add_pick_parser` (called from
:mod:`graphcloth.cli.plan`); this module has no ``register`` of its own, so that it adds no
top-level command.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from graphcloth.io import read_image, read_pixels, write_image

__all__ = ["add_pick_parser", "read_depth", "read_labels", "run_pick"]

#: Metres per unit of a 16-bit depth PNG (millimetres, the Kinect / ROS convention).
DEPTH_PNG_SCALE = 0.001
#: Release height above the basket's rim, metres.
RELEASE_ABOVE_RIM = 0.1


def add_pick_parser(kinds: argparse._SubParsersAction) -> None:
    """Add ``pick`` to the ``graphcloth plan`` kinds."""
    from graphcloth.grasp.areas import STRATEGIES
    from graphcloth.grasp.picking import GRAPH_KINDS
    from planners.task.pick import ORDERS

    pick = kinds.add_parser("pick", help="pick plan: one grasp per cloth area, top of pile first")
    pick.add_argument("rgb", help="RGB image of the pile")
    pick.add_argument("--depth", required=True, help="depth: .npy (metres) or 16-bit PNG (mm)")
    pick.add_argument(
        "--labels", required=True, help="cloth areas: .npy or PNG integer image (0 = none)"
    )
    pick.add_argument(
        "--strategy", choices=sorted(STRATEGIES), default="wrinkles", help="default wrinkles"
    )
    pick.add_argument("--order", choices=ORDERS, default="top", help="default top (of the pile)")
    pick.add_argument(
        "--graph",
        choices=GRAPH_KINDS,
        default="skeleton",
        help="area graph the grasp nodes belong to (default skeleton)",
    )
    pick.add_argument(
        "--min-area", type=int, default=200, help="skip areas under this many pixels (200)"
    )
    pick.add_argument(
        "--camera",
        help="JSON with 'intrinsics' (3x3) and 'camera_to_world' (4x4, OpenGL axes), at its top "
        "or under 'camera' (a pile scene.json); default: the default workcell's overhead camera",
    )
    pick.add_argument("--out", required=True, help="plan JSON to write")
    pick.add_argument("--viz", help="PNG overlay to write")
    pick.set_defaults(func=run_pick)


def read_depth(path: str | Path) -> np.ndarray:
    """A depth image in metres, float32 ``(H, W)``: ``.npy`` as stored, PNG as millimetres."""
    if Path(path).suffix.lower() == ".npy":
        depth = np.load(path)
        if depth.ndim != 2 or not np.issubdtype(depth.dtype, np.floating):
            raise ValueError(f"{path}: depth .npy must be a 2-D float array (metres)")
        return depth.astype(np.float32)
    pixels = read_pixels(path)
    if pixels.ndim != 2 or pixels.dtype != np.uint16:
        raise ValueError(f"{path}: a depth PNG must be 16-bit single-channel (millimetres)")
    depth = pixels.astype(np.float32) * DEPTH_PNG_SCALE
    depth[pixels == 0] = np.nan  # 0 is the sensors' "no reading"
    return depth


def read_labels(path: str | Path) -> np.ndarray:
    """An integer label image ``(H, W)`` from ``.npy`` or a single-channel PNG."""
    labels = np.load(path) if Path(path).suffix.lower() == ".npy" else read_pixels(path)
    if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
        raise ValueError(f"{path}: labels must be a 2-D integer image")
    return labels.astype(np.int32)


def _camera(path: str | None, size: tuple[int, int]):
    from planners.task.pick import camera_from_arrays

    if path is not None:
        document = json.loads(Path(path).read_text())
        document = document.get("camera", document)
        if "intrinsics" not in document or "camera_to_world" not in document:
            raise ValueError(f"{path}: needs 'intrinsics' and 'camera_to_world'")
        return camera_from_arrays(
            np.asarray(document["intrinsics"]), np.asarray(document["camera_to_world"])
        )
    from robots.scene import Workcell

    camera = Workcell().overhead()
    if (camera.width, camera.height) != size:
        raise ValueError(
            f"image is {size[0]}x{size[1]} but the default camera is "
            f"{camera.width}x{camera.height}: pass --camera"
        )
    return camera


def _basket_place():
    from planners.task.pick import Place
    from robots.scene import Workcell

    workcell = Workcell()
    if workcell.basket is None:
        raise ValueError("the default workcell has no basket to place into")
    x, y = workcell.basket.center_xy
    z = workcell.table.top_z + workcell.basket.size[2] + RELEASE_ABOVE_RIM
    return Place(world=(float(x), float(y), float(z)), name="basket")


def run_pick(args: argparse.Namespace) -> int:
    from graphcloth.grasp.draw import draw_pick_plan
    from graphcloth.grasp.picking import plan_picks

    rgb, depth, labels = read_image(args.rgb), read_depth(args.depth), read_labels(args.labels)
    if not rgb.shape[:2] == depth.shape == labels.shape:
        raise ValueError(
            f"RGB {rgb.shape[:2]}, depth {depth.shape} and labels {labels.shape} differ in size"
        )
    result = plan_picks(
        labels,
        depth,
        camera=_camera(args.camera, (rgb.shape[1], rgb.shape[0])),
        place=_basket_place(),
        strategy=args.strategy,
        graph=args.graph,
        order=args.order,
        min_pixels=args.min_area,
    )
    result.plan.save(args.out)
    if args.viz:
        overlay = draw_pick_plan(rgb, result.plan, labels=labels, graphs=result.graphs)
        write_image(overlay, args.viz)
    print(f"pick plan: {len(result.plan)} picks ({args.strategy}, order {args.order})")
    return 0
