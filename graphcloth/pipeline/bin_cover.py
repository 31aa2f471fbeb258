"""Which boxes' items another item lies on, seen from above, and the pick order that takes the
free ones first.

A held garment lifts what lies on it: in the held-out carts one pick in five held one item and
took a second out of the cart with it. From the overhead depth image, an item that another
lies on shows where their visible parts meet: across the border the other side is higher by
about a layer (two layers in contact lie ``layer_spacing`` apart). :func:`covered_boxes` marks
a box whose part borders, over at least ``min_pixels`` pixels, cloth of another segment more
than half a layer spacing higher than the box's own cloth beside it.
:func:`free_first_order` orders the boxes for :func:`graphcloth.grasp.box_grasps.grasp_boxes`:
those marked free topmost first, then the covered ones topmost first (nothing is dropped: when
only covered items are left they are picked too).

With Felzenszwalb's segments one garment may be several segments, and one of its own folds
then marks the lower part covered; that part is only tried later.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from graphcloth.grasp.box_grasps import order_boxes
from graphcloth.grasp.filter_chain import Box
from robots.checks import ArgumentValueError, check_integer, check_number

__all__ = ["covered_boxes", "free_first_order"]


def covered_boxes(
    boxes: Sequence[Box],
    cloth: np.ndarray,
    heights: np.ndarray,
    *,
    step: float,
    reach: int = 2,
    min_pixels: int = 5,
) -> np.ndarray:
    """Which boxes' parts another segment lies on.

    Parameters
    ----------
    boxes : sequence of Box
        Each with its ``mask`` (:func:`graphcloth.pipeline.bin_detect.detect_boxes`).
    cloth : np.ndarray of bool, shape (H, W)
        Pixels that may be cloth (segmented and inside the cart).
    heights : np.ndarray of float, shape (H, W)
        World z of each pixel, m (NaN: no depth).
    step : float
        Height above the box's own cloth beside it from which a bordering pixel lies on it,
        m (> 0; half the layer spacing).
    reach : int
        The border: pixels of other cloth within this many pixels of the part, and the part's
        own pixels within that distance of each, pixels (>= 1).
    min_pixels : int
        Border pixels that must be higher for the box to count as covered (>= 1).

    Returns
    -------
    np.ndarray of bool, shape (len(boxes),)
    """
    cloth, heights = np.asarray(cloth), np.asarray(heights, dtype=float)
    if cloth.dtype != bool or cloth.shape != heights.shape or cloth.ndim != 2:
        raise ArgumentValueError(
            f"cloth (H, W) bool and heights of the same shape are needed, got {cloth.dtype} "
            f"{cloth.shape} and {heights.shape}"
        )
    check_number(step, "step", minimum=0.0, low_open=True)
    reach = check_integer(reach, "reach", minimum=1)
    min_pixels = check_integer(min_pixels, "min_pixels", minimum=1)
    size = 2 * reach + 1
    covered = np.zeros(len(boxes), dtype=bool)
    for index, box in enumerate(boxes):
        if box.mask is None:
            raise ArgumentValueError(f"box {index} has no mask (its part) to test")
        part = np.asarray(box.mask) & np.isfinite(heights)
        ring = ndimage.binary_dilation(part, np.ones((size, size), bool)) & ~part
        ring &= cloth & ~np.asarray(box.mask) & np.isfinite(heights)
        if not ring.any():
            continue
        # the part's highest cloth within reach of each border pixel
        own = ndimage.maximum_filter(np.where(part, heights, -np.inf), size=size)
        higher = ring & (heights - own > step)
        covered[index] = int(higher.sum()) >= min_pixels
    return covered


def free_first_order(boxes: Sequence[Box], heights: np.ndarray, covered: np.ndarray) -> list[int]:
    """Box indices: the free ones topmost first (:func:`order_boxes`), then the covered ones
    topmost first."""
    covered = np.asarray(covered, dtype=bool)
    if covered.shape != (len(boxes),):
        raise ArgumentValueError(f"covered must hold one flag per box, got {covered.shape}")
    order = order_boxes(boxes, heights)
    return [i for i in order if not covered[i]] + [i for i in order if covered[i]]
