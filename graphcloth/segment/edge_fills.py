"""Colour-edge pixels that lie between two parts of one area given to that area.

A checked or striped fabric falls into many fragments
(:func:`~graphcloth.segment.regions.cloth_fragments`): colour edges lie on both sides of every
boundary between its colours, and where a boundary is rendered soft they are several pixels
wide. Once the joins have made those fragments one area,
:func:`~graphcloth.segment.joining.fill_near` gives an edge pixel to the area it touches, and
the middle of a wider edge stays unclaimed: on the tuning scenes of the fifteenth pass checked
items lost 44.5 % of their pixels to pixels no area claims. :func:`fill_between` gives such a
pixel to an area only where the area lies on *both* sides of it, so no area takes a pixel it
does not already border twice over: an edge between two areas stays unclaimed.
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.checks import ArgumentValueError, check_integer

#: the lines through a pixel that are looked along, (row step, column step): its row and its
#: column. Diagonals too let the pixels just outside a concave corner of an area's outline
#: (another item's) see the area on both sides: on the 50 tuning scenes of the eighteenth
#: pass (joining 0.99, every area kept), plain items' summed FDR rose 0.09 (reach 2) and 0.19
#: (reach 3) with diagonals, 0.04 and 0.08 without, for 0.1-0.2 points more coverage.
_AXES = ((0, 1), (1, 0))


def _half_line(reach_px: int, step: tuple[int, int]) -> np.ndarray:
    """A (2r + 1)^2 kernel with ones on the pixels 1..r from the centre along ``step``."""
    kernel = np.zeros((2 * reach_px + 1,) * 2, np.uint8)
    for k in range(1, reach_px + 1):
        kernel[reach_px + k * step[0], reach_px + k * step[1]] = 1
    return kernel


def fill_between(labels: np.ndarray, fillable: np.ndarray, *, reach_px: int) -> np.ndarray:
    """Unlabelled ``fillable`` pixels with one label on both sides take it.

    A pixel takes label ``L`` where, along its row or its column, the pixels within
    ``reach_px`` on *each* side hold at least one label and no label but ``L`` (unlabelled
    pixels between are passed over); where the row and the column name two labels it stays
    0. So the pixels of an edge between two fragments of one area join it, and those between
    two areas do not. One pass on ``labels`` as given (the centre of a crossing of two edges,
    unlabelled along both its row and its column, stays 0).

    Parameters
    ----------
    labels : (H, W) int >= 0, 0 = unlabelled
    fillable : (H, W) bool (e.g. cloth off the depth steps)
    reach_px : int >= 0, pixels looked at on each side along each line (0: no fill): a gap
        of up to ``reach_px`` pixels across closes whole

    Returns
    -------
    (H, W) int, ``labels`` with the filled pixels
    """
    labels, fillable = np.asarray(labels), np.asarray(fillable, dtype=bool)
    if labels.shape != fillable.shape or labels.ndim != 2:
        raise ArgumentValueError(
            f"labels {labels.shape} and fillable {fillable.shape} must be equal 2-D shapes"
        )
    if not np.issubdtype(labels.dtype, np.integer) or labels.min(initial=0) < 0:
        raise ArgumentValueError(f"labels must be non-negative integers, got {labels.dtype}")
    check_integer(reach_px, "reach_px", minimum=0)
    if reach_px == 0 or not (labels > 0).any():
        return labels
    if labels.max() >= 2**24:
        raise ArgumentValueError("fill_between takes labels under 2**24 (exact in float32)")
    high_in = labels.astype(np.float32)
    # unlabelled pixels count as +inf in the minimum, so that only labels decide it
    low_in = np.where(labels > 0, high_in, np.float32(np.inf))
    chosen_high = np.zeros(labels.shape, np.float32)
    chosen_low = np.full(labels.shape, np.inf, np.float32)
    for step in _AXES:
        sides = []
        for sign in (1, -1):
            kernel = _half_line(reach_px, (sign * step[0], sign * step[1]))
            high = cv2.dilate(high_in, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0)
            low = cv2.erode(low_in, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=np.inf)
            sides.append((high, low))
        (high_a, low_a), (high_b, low_b) = sides
        # each side labelled, with one label, and the same one on both
        one = (high_a > 0) & (high_a == low_a) & (high_a == high_b) & (high_b == low_b)
        chosen_high = np.where(one, np.maximum(chosen_high, high_a), chosen_high)
        chosen_low = np.where(one, np.minimum(chosen_low, high_a), chosen_low)
    fill = (labels == 0) & fillable & (chosen_high > 0) & (chosen_high == chosen_low)
    return np.where(fill, chosen_high.astype(labels.dtype), labels)
