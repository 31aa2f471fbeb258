"""The sorting episode's look at the table: stereo depth, Felzenszwalb areas, the top item of a
zone and its chamfer grasp point (the study's isolation step)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graphcloth.sorting.stereo import (
    DisparityMap,
    block_matching_disparity,
    depth_from_disparity,
    top_item,
)
from robots.checks import ArgumentValueError

#: Kept round the basket's footprint when cloth seen there is left out, m.
_BASKET_MARGIN = 0.03
#: Stereo depth is read within this many pixels of the grasp point.
_DEPTH_WINDOW = 5


@dataclass(frozen=True, eq=False)
class SortLook:
    """One overhead look and the grasp chosen from it.

    Attributes
    ----------
    name : str
        ``"<item>_<attempt>"``.
    zone : str
        ``"pile"`` or ``"drop"``.
    rgb, right_rgb : np.ndarray, shape (H, W, 3) uint8
        The stereo pair.
    disparity : DisparityMap
    depth : np.ndarray, shape (H, W) float32
        Stereo depth, m (NaN where the left-right check failed).
    areas : np.ndarray, shape (H, W) int
        Felzenszwalb (k = 500) areas inside the zone.
    region : np.ndarray of bool, shape (H, W) or None
        The top item's area.
    pick_xy : tuple of float or None
        Chamfer point (column, row).
    surface : np.ndarray, shape (3,) or None
        World point of the pick at the stereo depth, m.
    stereo_height : bool
        The height came from valid stereo depth near the pick (False: the area's median, or
        the table where stereo saw nothing in the area).
    reason : str or None
        Why no grasp was chosen.
    """

    name: str
    zone: str
    rgb: np.ndarray
    right_rgb: np.ndarray
    disparity: DisparityMap
    depth: np.ndarray
    areas: np.ndarray
    region: np.ndarray | None = None
    pick_xy: tuple[float, float] | None = None
    surface: np.ndarray | None = None
    stereo_height: bool = False
    reason: str | None = None

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "zone": self.zone,
            "pick_xy": None if self.pick_xy is None else [float(c) for c in self.pick_xy],
            "surface_m": None if self.surface is None else [float(c) for c in self.surface],
            "stereo_height": self.stereo_height,
            "valid_disparity_share": float(self.disparity.valid.mean()),
            "reason": self.reason,
        }


def zone_mask(scene, camera, shape: tuple[int, int], zone: str) -> np.ndarray:
    """Pixels (H, W) bool whose table point lies in ``zone``, on the table and away from the
    basket: ``"pile"``, beyond ``zone_split_y`` and within ``reach_x``; ``"drop"``, within
    ``drop_radius`` of ``drop_xy`` (rays meet the table plane: the basket's rim, seen beside
    the basket, stays out)."""
    if zone not in ("pile", "drop"):
        raise ArgumentValueError(f"zone must be 'pile' or 'drop', got {zone!r}")
    xy = scene.table_xy(camera, shape)
    table = scene.workcell.table
    on_table = (
        (xy[..., 0] >= table.x_range[0]) & (xy[..., 0] <= table.x_range[1])
        & (xy[..., 1] >= table.y_range[0]) & (xy[..., 1] <= table.y_range[1])
    )  # fmt: skip
    basket = scene.workcell.basket
    half = np.array(basket.size[:2]) / 2.0 + _BASKET_MARGIN
    centre = np.asarray(basket.center_xy, dtype=float)
    in_basket = np.all(np.abs(xy - centre) <= half, axis=-1)
    config = scene.config
    if zone == "pile":
        # the part of the pile the arm reaches top-down
        side = (xy[..., 1] > config.zone_split_y) & (xy[..., 0] <= config.reach_x)
    else:
        near = np.linalg.norm(xy - np.asarray(config.drop_xy), axis=-1) <= config.drop_radius
        side = near & (xy[..., 1] <= config.zone_split_y)
    return on_table & ~in_basket & side


def look(scene, name: str, zone: str, *, segmenter=None) -> SortLook:
    """Stereo pair -> disparity (11 x 11 SAD, left-right check) -> depth; Felzenszwalb areas in
    the zone -> the top item (smallest mean stereo depth) -> its chamfer point -> the pick's
    height from the stereo depth near it.

    Parameters
    ----------
    scene : graphcloth.sorting.episode_scene.SortScene
    name : str
    zone : str
        ``"pile"`` (an item's first grasp) or ``"drop"`` (the re-grasps).
    segmenter : object with ``segment(rgb) -> Segmentation``, optional
        Default ``FelzenszwalbSegmenter(k=500)``.
    """
    from graphcloth.grasp import grasp_chamfer
    from graphcloth.segment.methods import FelzenszwalbSegmenter

    config = scene.config
    pair = scene.stereo()
    left = pair.left
    disparity = block_matching_disparity(
        left.rgb, pair.right_rgb, max_disparity=config.max_disparity, block=11
    )
    depth = depth_from_disparity(
        disparity.disparity, focal_px=left.camera.focal, baseline_m=pair.baseline
    )
    segmenter = FelzenszwalbSegmenter(k=500.0) if segmenter is None else segmenter
    labels = np.asarray(segmenter.segment(left.rgb).labels)
    areas = np.where(zone_mask(scene, left.camera, labels.shape, zone), labels, 0)
    common = dict(
        name=name, zone=zone, rgb=left.rgb, right_rgb=pair.right_rgb, disparity=disparity,
        depth=depth, areas=areas,
    )  # fmt: skip
    if not areas.any():
        return SortLook(**common, reason=f"no cloth area in the {zone} zone")
    try:
        region = top_item(areas, depth, min_valid=20).mask
    except ArgumentValueError:
        # stereo saw too little texture: the largest area stands in for the top one
        counts = np.bincount(areas.ravel())
        counts[0] = 0
        region = areas == int(np.argmax(counts))
    pick = grasp_chamfer(region, np.ones(region.shape, dtype=np.float32), count=1).best.xy
    x, y = (int(round(c)) for c in pick)
    w = _DEPTH_WINDOW
    window = depth[max(y - w, 0) : y + w + 1, max(x - w, 0) : x + w + 1]
    window = window[region[max(y - w, 0) : y + w + 1, max(x - w, 0) : x + w + 1]]
    stereo_height = bool(np.isfinite(window).any())
    if stereo_height:
        estimate = float(np.nanmedian(window))
    elif np.isfinite(depth[region]).any():
        estimate = float(np.nanmedian(depth[region]))
    else:
        estimate = float(left.camera.pose[2, 3] - scene.table_top_z)
    surface = np.asarray(left.camera.pixel_to_world(x, y, estimate), dtype=float)
    return SortLook(
        **common, region=region, pick_xy=(float(pick[0]), float(pick[1])), surface=surface,
        stereo_height=stereo_height,
    )  # fmt: skip
