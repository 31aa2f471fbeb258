"""The bin-picking study's filter chain: drop unsafe points, grasp the one nearest the centroid.

The filters run in this order, each on what the one before left:

1. ``depth`` — invalid depth (NaN, inf, <= 0) and, if given, depth outside ``depth_range``;
2. ``box_edge`` — points within ``edge_margin`` of the edge of the area's bounding box;
3. ``height`` — points below the ``height_percentiles[0]`` or above the ``[1]`` percentile of
   height (``-depth``) of the remaining points (stray high points are often another item on top,
   low ones the table seen through a gap);
4. ``others`` — points within ``other_margin`` px of another area;
5. ``failed`` — points within ``failed_radius`` px of a recently failed grasp;
6. ``obstacle`` — points whose vertical approach would hit the bin or basket;
7. ``pinch`` — points where the gripper closing on the item would take another item too
   (a test of the point and the item's pixels, e.g.
   :meth:`graphcloth.pipeline.bin_pinch.PinchDescent.tips`).

Then the remaining point nearest the centroid of what remains is the grasp point.

For bin picking the chain runs over detection boxes (:class:`Box`, one per item):
:func:`graphcloth.grasp.box_grasps.order_boxes` sorts them by the mean height of their 3-D
points, the topmost first, and :func:`graphcloth.grasp.box_grasps.grasp_boxes` runs the chain on
each in that order (``box_edge`` on the box itself,
``others`` on the other boxes' pixels) until one keeps a point; the boxes it passed over are
returned with the filter that emptied them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from graphcloth.grasp.base import (
    GraspError,
    GraspPoints,
    check_area_depth,
    rank_points,
    valid_depth,
)

__all__ = [
    "FILTERS",
    "Box",
    "FilterResult",
    "filter_points",
    "grasp_filter_chain",
]

#: Filter names, in the order they run.
FILTERS = ("depth", "box_edge", "height", "others", "failed", "obstacle", "pinch")

#: ``obstacle`` as a callable: pixels (N, 2) as (x, y) and their depths (N,) in metres ->
#: bool (N,), True where a vertical approach to the point would collide.
ObstacleTest = Callable[[np.ndarray, np.ndarray], np.ndarray]
#: ``pinch``: pixels (N, 2) as (x, y) and the item's pixels (H, W) bool -> bool (N,), True
#: where closing the gripper there would hold another item too.
PinchTest = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class Box:
    """A detection box: one item seen in the image.

    Attributes
    ----------
    x0, y0, x1, y1 : int
        Pixel columns ``x0..x1`` and rows ``y0..y1``, inclusive (``x0 <= x1``, ``y0 <= y1``).
    label : int
        The item's label in the segmentation it came from (0: none).
    mask : np.ndarray of bool, shape (H, W), or None
        The item's pixels within the box (a segmentation's area); None: the whole box.
    """

    x0: int
    y0: int
    x1: int
    y1: int
    label: int = 0
    mask: np.ndarray | None = None

    def __post_init__(self) -> None:
        corners = (self.x0, self.y0, self.x1, self.y1)
        if not all(isinstance(c, int | np.integer) and c >= 0 for c in corners):
            raise GraspError(f"box corners must be integers >= 0, got {corners}")
        if self.x0 > self.x1 or self.y0 > self.y1:
            raise GraspError(f"box corners must satisfy x0 <= x1 and y0 <= y1, got {corners}")
        if self.mask is not None:
            mask = np.asarray(self.mask)
            if mask.ndim != 2 or mask.dtype != bool:
                raise GraspError(
                    f"box mask must be a 2-D bool array, got {mask.dtype} {mask.shape}"
                )
            object.__setattr__(self, "mask", mask)

    @classmethod
    def around(cls, mask: np.ndarray, *, label: int = 0) -> Box:
        """The bounding box of a non-empty bool mask (H, W), holding that mask."""
        rows, cols = np.nonzero(np.asarray(mask, dtype=bool))
        if rows.size == 0:
            raise GraspError("a box needs a non-empty mask")
        x0, x1, y0, y1 = (int(v) for v in (cols.min(), cols.max(), rows.min(), rows.max()))
        return cls(x0, y0, x1, y1, label=label, mask=np.asarray(mask, dtype=bool))

    @property
    def xyxy(self) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1), pixels."""
        return (self.x0, self.y0, self.x1, self.y1)

    def rectangle(self, shape: tuple[int, int]) -> np.ndarray:
        """The box's pixels in an image of ``shape`` (H, W), bool."""
        inside = np.zeros(shape, dtype=bool)
        inside[self.y0 : self.y1 + 1, self.x0 : self.x1 + 1] = True
        return inside

    def pixels(self, shape: tuple[int, int]) -> np.ndarray:
        """The item's pixels: the mask within the box, else the whole box; (H, W) bool."""
        inside = self.rectangle(shape)
        if self.mask is None:
            return inside
        if self.mask.shape != tuple(shape):
            raise GraspError(f"box mask has shape {self.mask.shape}, the image {tuple(shape)}")
        return inside & self.mask


@dataclass(frozen=True)
class FilterResult:
    """What the filter chain kept.

    Attributes
    ----------
    kept : np.ndarray of bool, shape (H, W)
        The points that passed every filter.
    remaining : tuple of (str, int)
        Per filter, in order, the number of points left after it.
    """

    kept: np.ndarray
    remaining: tuple[tuple[str, int], ...]


def _near(mask: np.ndarray, margin: float) -> np.ndarray:
    """Pixels within ``margin`` px of ``mask`` (the mask included)."""
    if not mask.any():
        return np.zeros_like(mask)
    return distance_transform_edt(~mask) <= margin


def filter_points(
    area: np.ndarray,
    depth: np.ndarray,
    *,
    depth_range: tuple[float, float] | None = None,
    edge_margin: float = 0.1,
    height_percentiles: tuple[float, float] = (10.0, 90.0),
    others: np.ndarray | None = None,
    other_margin: float = 5.0,
    failed: Sequence[tuple[float, float]] = (),
    failed_radius: float = 10.0,
    obstacle: np.ndarray | ObstacleTest | None = None,
    obstacle_margin: float = 0.0,
    box: Box | None = None,
    heights: np.ndarray | None = None,
    pinch: PinchTest | None = None,
) -> FilterResult:
    """Run the filter chain over an area's points.

    Parameters
    ----------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float, shape (H, W)
        Metres.
    depth_range : (float, float) or None
        Valid depth interval, metres (e.g. the sensor's range); ``None`` (default): any > 0.
    edge_margin : float
        Width of the band dropped along the area's bounding box, as a fraction of the box's
        width (left and right bands) and height (top and bottom), in [0, 0.5) (default 0.1).
    height_percentiles : (float, float)
        Keep heights within these percentiles of the points left, percent, 0 <= low < high
        <= 100 (default (10, 90)).
    others : np.ndarray of bool, shape (H, W), or None
        Pixels of the other areas (other items) (default none).
    other_margin : float
        Drop points within this distance of ``others``, pixels (default 5).
    failed : sequence of (x, y)
        Pixels of recently failed grasps (default none).
    failed_radius : float
        Drop points within this distance of a failed grasp, pixels (default 10).
    obstacle : np.ndarray of bool, shape (H, W), callable, or None
        The bin or basket walls as seen in the image, or a test ``(xy (N, 2) px, depth (N,) m)
        -> bool (N,)``, True where the approach collides (default none).
    obstacle_margin : float
        With a mask ``obstacle``: also drop points within this distance of it, pixels — the
        gripper's half-width in the image (default 0).
    box : Box or None
        The detection box whose edge band ``box_edge`` drops (default: the area's bounding
        box).
    heights : np.ndarray of float, shape (H, W), or None
        Height of each pixel's 3-D point (e.g. world z, metres) for the ``height`` filter;
        default ``-depth`` (a camera looking straight down).
    pinch : callable or None
        ``(xy (N, 2) px, area (H, W) bool) -> bool (N,)``, True where a grasp there would
        hold another item too (default none).

    Returns
    -------
    FilterResult

    Raises
    ------
    GraspError
        Bad inputs or parameters, or a filter that removed every remaining point (named).
    """
    area, depth = check_area_depth(area, depth)
    if not 0.0 <= edge_margin < 0.5:
        raise GraspError(f"edge_margin must be a fraction in [0, 0.5), got {edge_margin}")
    low, high = height_percentiles
    if not 0.0 <= low < high <= 100.0:
        raise GraspError(f"height_percentiles must satisfy 0 <= low < high <= 100, got {low, high}")
    for name, value in (
        ("other_margin", other_margin),
        ("failed_radius", failed_radius),
        ("obstacle_margin", obstacle_margin),
    ):
        if value < 0:
            raise GraspError(f"{name} must be >= 0 px, got {value}")
    for name, mask in (("others", others), ("obstacle", obstacle)):
        if isinstance(mask, np.ndarray) and (mask.shape != area.shape or mask.dtype != bool):
            raise GraspError(f"{name} must be a bool mask of shape {area.shape}")

    rows_all, cols_all = np.mgrid[0 : area.shape[0], 0 : area.shape[1]]
    kept = area.copy()
    remaining: list[tuple[str, int]] = []

    def apply(name: str, drop: np.ndarray) -> None:
        before = int(kept.sum())
        kept[drop] = False
        if not kept.any():
            raise GraspError(f"filter {name!r} removed every remaining point ({before} before it)")
        remaining.append((name, int(kept.sum())))

    invalid = ~valid_depth(depth)
    if depth_range is not None:
        with np.errstate(invalid="ignore"):
            invalid |= (depth < depth_range[0]) | (depth > depth_range[1])
    apply("depth", invalid)

    if box is None:
        rows, cols = np.nonzero(area)
        x0, x1, y0, y1 = cols.min(), cols.max(), rows.min(), rows.max()
    else:
        x0, y0, x1, y1 = box.x0, box.y0, box.x1, box.y1
    mx, my = edge_margin * (x1 - x0 + 1), edge_margin * (y1 - y0 + 1)
    inner = (
        (cols_all >= x0 + mx)
        & (cols_all <= x1 - mx)
        & (rows_all >= y0 + my)
        & (rows_all <= y1 - my)
    )
    apply("box_edge", ~inner)

    if heights is None:
        height_map = -depth.astype(np.float64)
    else:
        height_map = np.asarray(heights, dtype=np.float64)
        if height_map.shape != area.shape:
            raise GraspError(f"heights must have shape {area.shape}, got {height_map.shape}")
    h_low, h_high = np.percentile(height_map[kept], [low, high])
    with np.errstate(invalid="ignore"):
        apply("height", ~((height_map >= h_low) & (height_map <= h_high)))

    apply("others", _near(others, other_margin) if others is not None else np.zeros_like(kept))

    near_failed = np.zeros_like(kept)
    for x, y in failed:
        near_failed |= (cols_all - x) ** 2 + (rows_all - y) ** 2 <= failed_radius**2
    apply("failed", near_failed)

    if obstacle is None:
        collides = np.zeros_like(kept)
    elif isinstance(obstacle, np.ndarray):
        collides = _near(obstacle, obstacle_margin)
    else:
        r, c = np.nonzero(kept)
        hits = np.asarray(obstacle(np.stack([c, r], axis=1).astype(np.float64), depth[r, c]))
        if hits.shape != r.shape or hits.dtype != bool:
            raise GraspError(f"obstacle test must return bool of shape {r.shape}, got {hits.shape}")
        collides = np.zeros_like(kept)
        collides[r[hits], c[hits]] = True
    apply("obstacle", collides)

    if pinch is not None:
        r, c = np.nonzero(kept)
        hits = np.asarray(pinch(np.stack([c, r], axis=1).astype(np.float64), area))
        if hits.shape != r.shape or hits.dtype != bool:
            raise GraspError(f"pinch test must return bool of shape {r.shape}, got {hits.shape}")
        takes_more = np.zeros_like(kept)
        takes_more[r[hits], c[hits]] = True
        apply("pinch", takes_more)
    return FilterResult(kept=kept, remaining=tuple(remaining))


def grasp_filter_chain(
    area: np.ndarray,
    depth: np.ndarray,
    *,
    count: int = 5,
    separation: float = 5.0,
    **filters: object,
) -> GraspPoints:
    """Grasp at the point nearest the centroid of what the filter chain keeps.

    Parameters
    ----------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float, shape (H, W)
        Metres.
    count : int
        At most this many candidates (default 5).
    separation : float
        Minimum distance between ranked candidates, pixels (default 5).
    **filters
        The keyword options of :func:`filter_points` (defaults, units and ranges there).

    Returns
    -------
    GraspPoints
        Score = minus the distance to the centroid of the kept points, pixels.

    Raises
    ------
    GraspError
        As :func:`filter_points`.
    """
    result = filter_points(area, depth, **filters)  # type: ignore[arg-type]
    rows, cols = np.nonzero(result.kept)
    xy = np.stack([cols, rows], axis=1).astype(np.float64)
    scores = -np.linalg.norm(xy - xy.mean(axis=0), axis=1)
    _, depth = check_area_depth(area, depth)
    return rank_points(xy, scores, depth, "filter_chain", count=count, separation=separation)
