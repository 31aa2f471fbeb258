"""Which detection boxes are pieces of one garment, seen from above.

Felzenszwalb's segments split a crumpled garment along its shading into several boxes. The
filter chain's ``others`` filter drops the points of a box near another box, so the pieces of
one garment empty each other: on held-out cart 110 the last garment in the cart was five boxes
and none kept a point. Two pieces of one garment meet without a step in height: across their
border the cloth goes on at the same height, where an item lying on another shows a layer's
step (:mod:`graphcloth.pipeline.bin_cover`). :func:`piece_groups` joins boxes that border
each other over at least ``min_pixels`` pixels with at most ``step_share`` of that border
stepping by more than ``step``; the groups are what the chain's ``others`` filter keeps apart
(:func:`graphcloth.grasp.box_grasps.grasp_boxes` ``groups``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from graphcloth.grasp.filter_chain import Box
from robots.checks import ArgumentValueError, check_integer, check_number

__all__ = ["border_steps", "piece_groups"]


def border_steps(
    boxes: Sequence[Box], heights: np.ndarray, *, step: float, reach: int = 2
) -> tuple[np.ndarray, np.ndarray]:
    """The border between each pair of boxes and how much of it steps in height.

    Parameters
    ----------
    boxes : sequence of Box
        Each with its ``mask`` (:func:`graphcloth.pipeline.bin_detect.detect_boxes`).
    heights : np.ndarray of float, shape (H, W)
        World z of each pixel, m (NaN: no depth).
    step : float
        A border pixel steps when its height and the other box's cloth within ``reach`` of it
        differ by more than this everywhere, m (> 0; half the layer spacing).
    reach : int
        A pixel of one box within this many pixels of the other's is on their border,
        pixels (>= 1).

    Returns
    -------
    contact, stepped : np.ndarray of int, shape (B, B)
        ``contact[i, j]``: pixels of box j within ``reach`` of box i; ``stepped[i, j]``: those
        of them that step (both symmetric in their sum, not each: read ``[i, j] + [j, i]``).
    """
    heights = np.asarray(heights, dtype=float)
    if heights.ndim != 2:
        raise ArgumentValueError(f"heights must be (H, W), got shape {heights.shape}")
    check_number(step, "step", minimum=0.0, low_open=True)
    reach = check_integer(reach, "reach", minimum=1)
    size = 2 * reach + 1
    finite = np.isfinite(heights)
    parts = []
    for index, box in enumerate(boxes):
        if box.mask is None:
            raise ArgumentValueError(f"box {index} has no mask (its part) to test")
        if box.mask.shape != heights.shape:
            raise ArgumentValueError(
                f"box {index}'s mask has shape {box.mask.shape}, the heights {heights.shape}"
            )
        parts.append(box.mask & finite)
    count = len(parts)
    contact = np.zeros((count, count), dtype=int)
    stepped = np.zeros((count, count), dtype=int)
    window = np.ones((size, size), bool)
    for i, part in enumerate(parts):
        if not part.any():
            continue
        near = ndimage.binary_dilation(part, window)
        # the range of box i's cloth within reach of each pixel
        high = ndimage.maximum_filter(np.where(part, heights, -np.inf), size=size)
        low = ndimage.minimum_filter(np.where(part, heights, np.inf), size=size)
        for j, other in enumerate(parts):
            if j == i:
                continue
            border = near & other
            if not border.any():
                continue
            values = heights[border]
            steps = (values - high[border] > step) | (low[border] - values > step)
            contact[i, j] = int(border.sum())
            stepped[i, j] = int(steps.sum())
    return contact, stepped


def piece_groups(
    boxes: Sequence[Box],
    heights: np.ndarray,
    *,
    step: float,
    reach: int = 2,
    min_pixels: int = 5,
    step_share: float = 0.2,
) -> np.ndarray:
    """Group label of each box: boxes that meet without a step are one garment's pieces.

    Parameters
    ----------
    boxes, heights, step, reach
        As :func:`border_steps`.
    min_pixels : int
        Border pixels (both sides together) two boxes must share to be joined (>= 1).
    step_share : float
        Largest share of that border that may step for them to be joined (0..1).

    Returns
    -------
    np.ndarray of int, shape (len(boxes),)
        Boxes with the same value are one garment's pieces (joined through any chain of
        borders); values 0..G-1.
    """
    min_pixels = check_integer(min_pixels, "min_pixels", minimum=1)
    check_number(step_share, "step_share", minimum=0.0, maximum=1.0)
    if not boxes:
        return np.zeros(0, dtype=int)
    contact, stepped = border_steps(boxes, heights, step=step, reach=reach)
    contact, stepped = contact + contact.T, stepped + stepped.T
    joined = (contact >= min_pixels) & (stepped <= step_share * contact)
    np.fill_diagonal(joined, False)
    _, groups = connected_components(csr_matrix(joined), directed=False)
    return groups.astype(int)
