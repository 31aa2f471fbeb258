"""A second look at a garment taken for a skirt: is it a towel bent into a trapezoid?

At 32 pixels a draped towel (a rectangle sheared and bent by up to 25 % strain) or a towel
with a corner folded under can look like a skirt: a four-sided shape, one end a little
narrower. The full mask tells them apart where the 32-pixel view does not: a towel stays a
quadrilateral with four sharp corners and straight or gently bent sides, while a skirt's
outline leaves the quadrilateral through its own parts — the sides bending out over the
hips below the waist, the hem's arc, a waistband standing out at the waist, a belt's end —
and its hem is wider than its waist. :func:`quadrilateral_cues` reads how much of its
smallest enclosing rectangle a mask fills, how well one quadrilateral covers it and how much
longer that quadrilateral's bottom edge is than its top; :func:`looks_like_towel` joins them
with the classifier's own towel probability.
"""

from __future__ import annotations

import cv2
import numpy as np

from graphcloth.masks import validate_mask
from robots.checks import ArgumentValueError

__all__ = ["looks_like_towel", "quadrilateral_cues"]

# A garment taken for a skirt is a towel where the classifier still gives the towel at least
# this probability, it fills at least _RECT_FILL of its smallest enclosing rectangle, one
# quadrilateral covers it with an IoU of at least _QUAD_IOU, and that quadrilateral's bottom
# edge (the hem, if it were a skirt) is at most _HEM_OVER_WAIST times its top edge (the
# waist): a skirt's hem is wider than its waist. Tuning seeds 220000-220199 (masks and
# rendered images' masks of every towel and skirt state, 1493 taken for skirts): the towels
# taken for skirts (7 garments, 14 masks) had towel probabilities 0.086-0.50, fills
# 0.915-0.959, quadrilateral IoUs 0.898-0.967 and end ratios 0.98-1.12; the skirts with a
# towel probability of 0.08 or more and a fill of 0.915 or more (220030, 220043, 220063:
# short skirts about as wide at the waist, hips and hem) IoUs of 0.858-0.878 (the hem's arc,
# the hips). On tuning seeds 200000-200199 (the same states, 2162 taken for skirts) the towels
# taken for skirts (8, 15 masks with a towel probability of 0.08 or more) had end ratios
# 0.95-1.09, and the skirts that passed the first three tests (200060, 200146, 200180, 200195:
# 10 masks) 1.09-1.25: the end ratio keeps 8 of them skirts, 200146 (flat and ragged, 1.09)
# is as rectangular as a towel.
_TOWEL_PROBABILITY = 0.08
_RECT_FILL = 0.915
_QUAD_IOU = 0.89
_HEM_OVER_WAIST = 1.125
# The quadrilateral is the convex hull simplified (Douglas-Peucker) until four corners are
# left, from this share of its perimeter on, each try this factor coarser.
_FIRST_TOLERANCE = 0.005
_TOLERANCE_STEP = 1.15
_MAX_TRIES = 60


def quadrilateral_cues(
    mask: np.ndarray, up: np.ndarray | tuple[float, float]
) -> tuple[float, float, float]:
    """How rectangular a garment's mask is, and how much wider its bottom is than its top.

    Parameters
    ----------
    mask : (H, W) bool
        One garment (the largest outer outline is read).
    up : (2,) float
        The garment's up direction in image coordinates (x right, y down), any length.

    Returns
    -------
    fill : float
        The mask's area (pixels) over that of the smallest rotated rectangle holding its
        outline's pixel centres (about 1 for a rectangle; a little over 1 can happen, the
        centres lying half a pixel inside the mask's edge).
    quad_iou : float in [0, 1]
        Intersection over union of the mask with the quadrilateral (at most four corners)
        that simplifies its convex hull.
    end_ratio : float
        The length of that quadrilateral's bottom edge over its top edge's: the edges whose
        midpoints lie farthest against and along ``up`` from the corners' mean.

    Raises
    ------
    MaskError
        If ``mask`` is not a usable garment mask.
    ArgumentValueError
        If ``up`` is not a finite nonzero 2-vector.
    """
    up = np.asarray(up, np.float64)
    if up.shape != (2,) or not np.all(np.isfinite(up)) or not np.any(up):
        raise ArgumentValueError(f"up must be a finite nonzero 2-vector, got {up!r}")
    pixels = np.ascontiguousarray(validate_mask(mask)).view(np.uint8)
    contours, _ = cv2.findContours(pixels, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    outline = max(contours, key=cv2.contourArea)
    area = float(np.count_nonzero(pixels))
    (_, _), (width, height), _ = cv2.minAreaRect(outline)
    fill = area / max(float(width * height), 1.0)
    hull = cv2.convexHull(outline)
    tolerance = _FIRST_TOLERANCE * cv2.arcLength(hull, True)
    quad = hull
    for _ in range(_MAX_TRIES):
        quad = cv2.approxPolyDP(hull, tolerance, True)
        if len(quad) <= 4:
            break
        tolerance *= _TOLERANCE_STEP
    covered = np.zeros_like(pixels)
    cv2.fillPoly(covered, [quad.reshape(-1, 2).astype(np.int32)], 1)
    union = float(np.count_nonzero(covered | pixels))
    corners = quad.reshape(-1, 2).astype(np.float64)
    ends = np.roll(corners, -1, axis=0)
    along_up = (0.5 * (corners + ends) - corners.mean(axis=0)) @ up
    lengths = np.linalg.norm(ends - corners, axis=1)
    end_ratio = float(lengths[np.argmin(along_up)] / max(lengths[np.argmax(along_up)], 1.0))
    return fill, float(np.count_nonzero(covered & pixels)) / union, end_ratio


def looks_like_towel(
    mask: np.ndarray, up: np.ndarray | tuple[float, float], towel_probability: float
) -> bool:
    """Whether a garment the classifier takes for a skirt with its waist towards ``up``,
    giving the towel ``towel_probability``, is a towel: see the module docstring and the
    thresholds ``_TOWEL_PROBABILITY``, ``_RECT_FILL``, ``_QUAD_IOU`` and
    ``_HEM_OVER_WAIST``.

    Parameters
    ----------
    mask : (H, W) bool
    up : (2,) float
        Image coordinates (x right, y down).
    towel_probability : float in [0, 1]

    Returns
    -------
    bool

    Raises
    ------
    MaskError
        If ``mask`` is not a usable garment mask.
    ArgumentValueError
        If ``towel_probability`` is not in [0, 1] or ``up`` is not a finite nonzero 2-vector.
    """
    if not 0.0 <= towel_probability <= 1.0:
        raise ArgumentValueError(f"towel_probability must be in [0, 1], got {towel_probability}")
    if towel_probability < _TOWEL_PROBABILITY:
        return False
    fill, quad_iou, end_ratio = quadrilateral_cues(mask, up)
    return fill >= _RECT_FILL and quad_iou >= _QUAD_IOU and end_ratio <= _HEM_OVER_WAIST
