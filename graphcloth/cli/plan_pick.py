"""``graphcloth plan pick RGB --depth DEPTH --labels LABELS ...``: a pick plan over cloth areas.

Registered under ``graphcloth plan`` by :func:`add_pick_parser` (called from
:mod:`graphcloth.cli.plan`); this module has no ``register`` of its own, so that it adds no
top-level command.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from graphcloth.cli import UsageError
from graphcloth.io import ImageReadError, check_output_path, read_image, read_pixels, write_image
from robots.checks import check_integer

__all__ = ["add_pick_parser", "load_npy", "read_depth", "read_labels", "run_pick"]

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


def load_npy(path: str | Path) -> np.ndarray:
    """A ``.npy`` array, refusing pickled objects and broken files (:class:`ImageReadError`)."""
    try:
        return np.load(path, allow_pickle=False)
    except (ValueError, EOFError) as error:
        raise ImageReadError(f"cannot read an array from {path}: {error}") from error


#: Farthest depth reading accepted, metres (a table-top camera sees about 1.3 m).
MAX_DEPTH_M = 20.0


def read_depth(path: str | Path) -> np.ndarray:
    """A depth image in metres, float32 ``(H, W)``: ``.npy`` as stored, PNG as millimetres.

    Raises :class:`~graphcloth.io.ImageReadError` for anything else.
    """
    if Path(path).suffix.lower() == ".npy":
        depth = load_npy(path)
        if depth.ndim != 2 or not np.issubdtype(depth.dtype, np.floating):
            raise ImageReadError(
                f"{path}: depth .npy must be a 2-D float array (metres), got "
                f"{depth.dtype} of shape {depth.shape}"
            )
        readings = depth[~np.isnan(depth)]
        if readings.size and not ((readings > 0.0) & (readings <= MAX_DEPTH_M)).all():
            raise ImageReadError(
                f"{path}: depth readings must be in (0, {MAX_DEPTH_M:g}] m (NaN: no reading), "
                f"got values in [{readings.min():g}, {readings.max():g}]"
            )
        return depth.astype(np.float32)
    pixels = read_pixels(path)
    if pixels.ndim != 2 or pixels.dtype != np.uint16:
        raise ImageReadError(
            f"{path}: a depth PNG must be 16-bit single-channel (millimetres), got "
            f"{pixels.dtype} of shape {pixels.shape}"
        )
    depth = pixels.astype(np.float32) * DEPTH_PNG_SCALE
    depth[pixels == 0] = np.nan  # 0 is the sensors' "no reading"
    return depth


def read_labels(path: str | Path) -> np.ndarray:
    """An integer label image ``(H, W)`` from ``.npy`` or a single-channel PNG.

    Raises :class:`~graphcloth.io.ImageReadError` for anything else.
    """
    labels = load_npy(path) if Path(path).suffix.lower() == ".npy" else read_pixels(path)
    if labels.ndim != 2 or not np.issubdtype(labels.dtype, np.integer):
        raise ImageReadError(
            f"{path}: labels must be a 2-D integer image, got {labels.dtype} of shape "
            f"{labels.shape}"
        )
    if labels.min() < 0 or labels.max() > np.iinfo(np.int32).max:
        raise ImageReadError(f"{path}: labels must be in 0..2**31-1")
    return labels.astype(np.int32)


def _camera(path: str | None, size: tuple[int, int]):
    from planners.task import PlanError
    from planners.task.documents import read_json
    from planners.task.pick import camera_from_arrays

    if path is not None:
        document = read_json(path, what="a camera", error=PlanError)
        if isinstance(document, dict):
            document = document.get("camera", document)
        if not isinstance(document, dict) or not {"intrinsics", "camera_to_world"} <= set(document):
            raise PlanError(f"{path}: needs an object with 'intrinsics' and 'camera_to_world'")
        try:
            intrinsics = np.asarray(document["intrinsics"], dtype=np.float64)
            camera_to_world = np.asarray(document["camera_to_world"], dtype=np.float64)
        except (TypeError, ValueError) as error:
            message = f"{path}: 'intrinsics' and 'camera_to_world' must be numbers"
            raise PlanError(message) from error
        return camera_from_arrays(intrinsics, camera_to_world)
    from robots.scene import Workcell

    camera = Workcell().overhead()
    if (camera.width, camera.height) != size:
        raise UsageError(
            f"image is {size[0]}x{size[1]} but the default camera is "
            f"{camera.width}x{camera.height}: pass --camera"
        )
    return camera


def _basket_place():
    from planners.task.pick import Place
    from robots.scene import Workcell

    workcell = Workcell()
    if workcell.basket is None:
        raise UsageError("the default workcell has no basket to place into")
    x, y = workcell.basket.center_xy
    z = workcell.table.top_z + workcell.basket.size[2] + RELEASE_ABOVE_RIM
    return Place(world=(float(x), float(y), float(z)), name="basket")


def run_pick(args: argparse.Namespace) -> int:
    from graphcloth.grasp.draw import draw_pick_plan
    from graphcloth.grasp.picking import plan_picks

    check_integer(args.min_area, "--min-area", minimum=1)
    out = check_output_path(args.out, name="--out")
    viz = None if args.viz is None else check_output_path(args.viz, name="--viz", image=True)
    rgb, depth, labels = read_image(args.rgb), read_depth(args.depth), read_labels(args.labels)
    if not rgb.shape[:2] == depth.shape == labels.shape:
        raise UsageError(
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
    result.plan.save(out)
    if viz is not None:
        overlay = draw_pick_plan(rgb, result.plan, labels=labels, graphs=result.graphs)
        write_image(overlay, viz)
    print(f"pick plan: {len(result.plan)} picks ({args.strategy}, order {args.order})")
    return 0
