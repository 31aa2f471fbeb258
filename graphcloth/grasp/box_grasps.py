"""The filter chain over detection boxes (bin picking): the boxes topmost first, the chain of
:mod:`graphcloth.grasp.filter_chain` in each, until one keeps a point."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graphcloth.grasp.base import GraspError, GraspPoints, valid_depth
from graphcloth.grasp.filter_chain import Box, grasp_filter_chain

__all__ = ["BoxGrasp", "box_heights", "grasp_boxes", "order_boxes"]


def box_heights(boxes: Sequence[Box], heights: np.ndarray) -> np.ndarray:
    """Mean height of each box's 3-D points (its pixels with a finite height), (B,).

    Parameters
    ----------
    boxes : sequence of Box
    heights : np.ndarray of float, shape (H, W)
        Height of each pixel's 3-D point (world z, m; NaN where the depth is invalid).

    Returns
    -------
    np.ndarray, shape (B,)
        -inf for a box without a finite height.
    """
    heights = np.asarray(heights, dtype=np.float64)
    if heights.ndim != 2:
        raise GraspError(f"heights must be 2-D (H, W), got shape {heights.shape}")
    means = []
    for box in boxes:
        values = heights[box.pixels(heights.shape)]
        values = values[np.isfinite(values)]
        means.append(float(values.mean()) if values.size else -np.inf)
    return np.asarray(means, dtype=np.float64)


def order_boxes(boxes: Sequence[Box], heights: np.ndarray) -> list[int]:
    """Indices of ``boxes``, the highest mean height (:func:`box_heights`) first; ties by
    index."""
    means = box_heights(boxes, heights)
    return sorted(range(len(boxes)), key=lambda i: (-means[i], i))


@dataclass(frozen=True)
class BoxGrasp:
    """The grasp :func:`grasp_boxes` chose.

    Attributes
    ----------
    box : int
        Index of the box grasped (in the boxes given).
    points : GraspPoints
        Its ranked candidates (strategy ``"filter_chain"``).
    order : tuple of int
        The boxes in the order they were tried (topmost first).
    skipped : tuple of (int, str)
        The boxes tried before it and why each gave no point (the filter that emptied it).
    """

    box: int
    points: GraspPoints
    order: tuple[int, ...]
    skipped: tuple[tuple[int, str], ...]


def grasp_boxes(
    boxes: Sequence[Box],
    depth: np.ndarray,
    *,
    heights: np.ndarray | None = None,
    count: int = 5,
    separation: float = 5.0,
    order: Sequence[int] | None = None,
    groups: Sequence[int] | None = None,
    **filters: object,
) -> BoxGrasp:
    """The bin-picking grasp: boxes topmost first, the filter chain in each, the first that
    keeps a point gives the point nearest the centroid of what it kept.

    Parameters
    ----------
    boxes : sequence of Box
        One per detected item.
    depth : np.ndarray of float, shape (H, W)
        Metres.
    heights : np.ndarray of float, shape (H, W), or None
        Height of each pixel's 3-D point (world z, m); default ``-depth``. Orders the boxes
        and drives the ``height`` filter.
    count, separation
        As :func:`grasp_filter_chain`.
    order : sequence of int, optional
        The boxes' indices in the order to try them (each once); default topmost first
        (:func:`order_boxes`).
    groups : sequence of int, optional
        A group label per box: boxes of one group are one item's pieces, not each other's
        ``others``, and a ``pinch`` test gets the whole group's pixels as the item's
        (default: each box its own item).
    **filters
        Keyword options of :func:`filter_points` but ``others`` and ``box`` (each box's
        ``others`` are the pixels of the boxes outside its group).

    Returns
    -------
    BoxGrasp

    Raises
    ------
    GraspError
        No box, bad inputs, or every box emptied by a filter (each named).
    """
    if not boxes:
        raise GraspError("no detection box to grasp")
    for name in ("others", "box"):
        if name in filters:
            raise GraspError(f"grasp_boxes sets {name!r} itself; do not pass it")
    depth = np.asarray(depth)
    if depth.ndim != 2:
        raise GraspError(f"depth must be 2-D (H, W), got shape {depth.shape}")
    shape = depth.shape
    if heights is None:
        heights = np.where(valid_depth(depth), -np.asarray(depth, dtype=np.float64), np.nan)
    heights = np.asarray(heights, dtype=np.float64)
    pixels = [box.pixels(shape) for box in boxes]
    if order is None:
        order = tuple(order_boxes(boxes, heights))
    elif sorted(order) != list(range(len(boxes))):
        raise GraspError(f"order must hold each of the {len(boxes)} boxes once, got {order}")
    order = tuple(int(i) for i in order)
    if groups is None:
        groups = range(len(boxes))
    groups = [int(g) for g in groups]
    if len(groups) != len(boxes):
        raise GraspError(f"groups must hold one label per box ({len(boxes)}), got {len(groups)}")
    skipped: list[tuple[int, str]] = []
    pinch = filters.get("pinch")
    for index in order:
        own = np.zeros(shape, dtype=bool)
        others = np.zeros(shape, dtype=bool)
        for j, other in enumerate(pixels):
            if groups[j] == groups[index]:
                own |= other
            else:
                others |= other
        options = dict(filters)
        if pinch is not None:  # the item the pinch must hold alone is the whole group

            def group_pinch(xy, area, own=own):
                return pinch(xy, own)

            options["pinch"] = group_pinch
        try:
            points = grasp_filter_chain(
                pixels[index], depth, count=count, separation=separation,
                others=others, box=boxes[index], heights=heights, **options,
            )  # fmt: skip
        except GraspError as error:
            skipped.append((index, str(error)))
            continue
        return BoxGrasp(index, points, order, tuple(skipped))
    reasons = "; ".join(f"box {i}: {why}" for i, why in skipped)
    raise GraspError(f"no box keeps a grasp point ({reasons})")
