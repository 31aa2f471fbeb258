"""Shape cues that a 32-pixel canonical view blurs away, read from the full mask.

The category classifier (:mod:`graphcloth.category`) sees a garment at 32 x 32 pixels: a
neckline a few pixels deep and a belt's free end a few pixels wide are lost there, and a
cap-sleeved top or a belted skirt can look like a towel.
:func:`graphcloth.orientation.estimate_frame` reads these cues to look at such a garment once
more:

- :func:`neck_depth`: how deep the top edge dips at the centre line (a neckline; a waist or a
  towel's side is straight);
- :func:`strap_share`: the largest strap sticking out of the garment (a belt's free end; a
  towel has none).
"""

from __future__ import annotations

import cv2
import numpy as np

from graphcloth.masks import validate_mask

__all__ = ["neck_depth", "strap_share"]

# The neckline is looked for within this share of the garment's width about its centre.
_NECK_BAND = 0.12
# A strap is what an opening by a disk of this radius (share of the square root of the area)
# cuts off, at least this many times as long as it is wide: a belt's free end is 2.5-4 cm
# wide, 0.05-0.08 of a skirt's square root of area, and 2-8 times as long as wide; what the
# opening cuts off a towel's corners and jagged or draped edges is at most 1.5 times as long
# (tuning seeds 200000-200039, every towel state).
_STRAP_RADIUS = 0.05
_STRAP_ELONGATION = 2.5


def neck_depth(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> float:
    """How deep the top edge dips at the garment's centre line, in the frame of ``up``.

    The outline's top profile (its highest point at each position across) is read in the
    middle ``_NECK_BAND`` of the width either side of the centroid and beside it: the depth
    is the middle's median height below the lower of the two shoulders' highest points. A
    neckline makes it positive; a straight waist or towel side about 0, a collar or hood
    rising above the shoulders negative.

    Parameters
    ----------
    mask : (H, W) bool
    up : (float, float)
        Image coordinates, from the garment's bottom to its top.

    Returns
    -------
    float
        Depth as a share of the square root of the garment's area.
    """
    mask = validate_mask(mask)
    contours, _ = cv2.findContours(mask.view(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    points = np.concatenate([c[:, 0] for c in contours]).astype(np.float64)
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    # The fold planner's garment frame: up to -y.
    frame = points @ np.array([[-uy, ux], [-ux, -uy]]).T
    ys, xs = np.nonzero(mask)
    across_centre = float(np.mean(np.column_stack([xs, ys]) @ np.array([-uy, ux])))
    across = frame[:, 0] - across_centre
    columns = np.rint(across).astype(np.int64)
    order = np.argsort(columns, kind="stable")
    positions, first = np.unique(columns[order], return_index=True)
    top = np.minimum.reduceat(frame[order, 1], first)
    band = _NECK_BAND * float(np.ptp(across))
    middle = top[np.abs(positions) < band]
    left, right = top[positions <= -band], top[positions >= band]
    if not len(middle) or not len(left) or not len(right):
        return 0.0
    shoulder = max(float(left.min()), float(right.min()))
    return (float(np.median(middle)) - shoulder) / float(np.sqrt(mask.sum()))


def strap_share(mask: np.ndarray) -> float:
    """The share of the garment's area in its largest strap: a part too narrow for a disk of
    radius ``_STRAP_RADIUS * sqrt(area)`` (a morphological opening cuts it off) and at least
    ``_STRAP_ELONGATION`` times as long as it is wide (its minimum-area rectangle's sides).

    Parameters
    ----------
    mask : (H, W) bool

    Returns
    -------
    float in [0, 1)
        0 where nothing strap-like sticks out.
    """
    mask = validate_mask(mask)
    pixels = mask.view(np.uint8)
    area = int(np.count_nonzero(pixels))
    radius = max(1, int(round(_STRAP_RADIUS * np.sqrt(area))))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    cut = pixels & (1 - cv2.morphologyEx(pixels, cv2.MORPH_OPEN, disk))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(cut, connectivity=8)
    best = 0
    for label in np.argsort(stats[1:, cv2.CC_STAT_AREA])[::-1] + 1:
        ys, xs = np.nonzero(labels == label)
        _, sides, _ = cv2.minAreaRect(np.column_stack([xs, ys]).astype(np.float32))
        if max(sides) >= _STRAP_ELONGATION * max(min(sides), 1.0):
            best = int(stats[label, cv2.CC_STAT_AREA])
            break  # the largest elongated piece
    return best / area
