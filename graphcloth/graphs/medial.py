"""A medial skeleton that keeps the branches into convex corners.

Thinning (Zhang-Suen, :func:`graphcloth.graphs.thinning.thin`: scikit-image's ``skeletonize``,
pixel for pixel) is fast and keeps the topology, but it erodes corners, so a shirt's hem
corners get no branch of their own, although the medial axis (points equidistant to the
boundary) has one: the ridge of the distance transform running from the corner along its
bisector. :func:`medial_skeleton` adds those ridges back: from each sharp convex corner of the
outline it climbs the distance transform until it meets the thinned skeleton and draws the
climb into it. A climb that stops beside the end of a short thinned spur can close a loop a
pixel or two round; a loop around no hole of the mask is no part of the medial axis, so
:func:`close_artefact_loops` fills it and thins the skeleton again.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit
from scipy import ndimage

from graphcloth.graphs.thinning import thin
from robots.geometry import signed_area

__all__ = ["close_artefact_loops", "convex_corners", "medial_skeleton"]

_STEPS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)])


def convex_corners(
    mask: np.ndarray, *, max_angle_deg: float = 135.0, arm_fraction: float = 0.025
) -> np.ndarray:
    """Pixels ``(K, 2)`` (row, col) of the outline's convex corners sharper than ``max_angle_deg``.

    The angle at a contour point is the one between the chords to the points ``arm`` contour
    steps before and after it (``arm`` = ``arm_fraction`` of the perimeter, at least 3), which
    measures a slightly rounded corner as a corner; corners are the local minima of that angle.
    """
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    corners = []
    for contour in contours:
        points = contour[:, 0, :].astype(np.float64)
        n = len(points)
        arm = max(int(round(arm_fraction * n)), 3)
        if n < 2 * arm + 1:
            continue
        cosine, turn = _chord_cosines(points, arm)
        angle = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
        if np.isnan(angle).any():
            # Chords of length zero (an outline that doubles back): scipy's filter keeps its
            # own NaN rules.
            is_minimum = angle <= ndimage.minimum_filter1d(angle, 2 * arm + 1, mode="wrap")
            keep = (turn * _orientation(points) < 0) & (angle < max_angle_deg) & is_minimum
            keep &= ~np.roll(keep, 1)
        else:
            keep = _first_minima(angle, turn * _orientation(points) < 0, max_angle_deg, arm)
        corners.append(points[keep][:, ::-1])
    return np.concatenate(corners).astype(np.int64) if corners else np.zeros((0, 2), np.int64)


@njit(cache=True, error_model="numpy")  # 0 / 0 gives NaN, as in numpy
def _chord_cosines(points: np.ndarray, arm: int) -> tuple[np.ndarray, np.ndarray]:
    """For each point of the closed outline ``points`` ((N, 2) float64), the cosine of the
    angle between its chords to the points ``arm`` steps before and after it, and their
    cross product (the turn): numpy's ``np.roll`` chords, row sums and norms, the same
    operations in the same order."""
    n = len(points)
    cosine = np.empty(n)
    turn = np.empty(n)
    for i in range(n):
        j, k = (i - arm) % n, (i + arm) % n
        bx, by = points[j, 0] - points[i, 0], points[j, 1] - points[i, 1]
        ax, ay = points[k, 0] - points[i, 0], points[k, 1] - points[i, 1]
        cosine[i] = (bx * ax + by * ay) / (np.sqrt(bx * bx + by * by) * np.sqrt(ax * ax + ay * ay))
        turn[i] = bx * ay - by * ax
    return cosine, turn


@njit(cache=True)
def _first_minima(angle: np.ndarray, convex: np.ndarray, max_angle: float, arm: int) -> np.ndarray:
    """Convex points sharper than ``max_angle`` whose angle is the least within ``arm``
    points either way round the outline (no NaN in ``angle``), the first of each run of
    such points kept: the minimum filter (scipy's ``mode="wrap"``) and roll of
    :func:`convex_corners`."""
    n = len(angle)
    corner = np.zeros(n, np.bool_)
    for i in range(n):
        if not convex[i] or not angle[i] < max_angle:
            continue
        least = angle[i]
        for d in range(-arm, arm + 1):
            least = min(least, angle[(i + d) % n])
        corner[i] = angle[i] <= least
    keep = np.zeros(n, np.bool_)
    for i in range(n):
        keep[i] = corner[i] and not corner[i - 1]
    return keep


def _orientation(polygon: np.ndarray) -> float:
    """+1 if the polygon runs clockwise on screen (positive shoelace area with y down), else -1."""
    return 1.0 if signed_area(polygon) > 0 else -1.0


def medial_skeleton(
    mask: np.ndarray, *, distance: np.ndarray | None = None, max_corner_angle_deg: float = 135.0
) -> np.ndarray:
    """One-pixel skeleton of a ``bool`` ``(H, W)`` mask, with branches into its convex corners.

    The mask must not touch the image border (pad it first). ``distance`` is the mask's
    Euclidean distance transform, if the caller has it already.
    """
    skeleton = thin(mask)
    corners = convex_corners(mask, max_angle_deg=max_corner_angle_deg)
    if corners.size == 0 or not skeleton.any():
        return skeleton
    if distance is None:
        distance = cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5)
    near_skeleton = cv2.dilate(skeleton.view(np.uint8), np.ones((3, 3), np.uint8))
    climbs, joins = _climb(
        mask.view(np.uint8), distance, near_skeleton, skeleton.view(np.uint8), corners, _STEPS
    )
    for row, col, to_row, to_col in joins.tolist():
        # A ridge top off the thinned skeleton: joined straight to the skeleton.
        cv2.line(climbs, (col, row), (to_col, to_row), 1)
    # The climbs are 8-connected one-pixel paths that stop next to the skeleton, so the union
    # stays thin; the tracer merges the junction pixels where they meet.
    union = skeleton | (climbs.view(bool) & mask)
    if len(joins):
        union = _joined(union, skeleton)
    return close_artefact_loops(union, mask)


def _joined(union: np.ndarray, skeleton: np.ndarray) -> np.ndarray:
    """The 8-connected parts of ``union`` that hold a pixel of the thinned ``skeleton``.

    A straight join that leaves the mask (a one-pixel spike of the outline is its own ridge
    top) is cut where it does, and the climb before the cut would be a part of its own: an
    isolated node or a two-leaf piece of the graph, no branch of the garment's medial axis.
    Thinning keeps the one region's skeleton in one piece, so only such cut climbs are
    dropped.
    """
    n_labels, labels = cv2.connectedComponents(union.view(np.uint8), connectivity=8)
    if n_labels <= 2:
        return union
    return np.isin(labels, np.unique(labels[skeleton])) & union


def close_artefact_loops(skeleton: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``skeleton`` with every loop that encloses no hole of ``mask`` filled and thinned away.

    Thinning keeps a mask's topology, so each loop of its skeleton goes round a hole of the
    mask. A corner's climb that ends diagonally beside a thinned spur's end closes a loop
    round a pixel or two of garment instead (without it that limb's end is a ring, not a
    leaf); such loops are the 4-connected regions off the skeleton that do not reach the
    image border and hold no pixel outside the mask.

    Parameters
    ----------
    skeleton, mask : numpy.ndarray
        ``bool`` ``(H, W)`` skeleton and the mask it was drawn in (not touching the border).

    Returns
    -------
    numpy.ndarray
        ``bool`` ``(H, W)``: ``skeleton`` itself when it has no such loop, else the loops
        filled and thinned (:func:`graphcloth.graphs.thinning.thin`) within two pixels of
        them, the rest as it was.
    """
    # 4-connected background regions: a diagonal gap between two skeleton pixels is no way
    # out of a loop of the 8-connected skeleton.
    n_labels, regions = cv2.connectedComponents((~skeleton).view(np.uint8), connectivity=4)
    if n_labels <= 2:
        return skeleton  # label 0 is the skeleton, 1 the outside: no loop at all
    border = np.unique(np.concatenate([regions[0], regions[-1], regions[:, 0], regions[:, -1]]))
    # Regions holding a pixel off the mask (the outside, a hole of the mask) are real.
    real = np.unique(regions[~mask & ~skeleton])
    enclosed = np.setdiff1d(np.arange(1, n_labels), np.union1d(border, real))
    if enclosed.size == 0:
        return skeleton
    filled = np.isin(regions, enclosed)
    # Thinned again only round the loops: thinning the whole skeleton again also moves
    # pixels far from them (staircase corners, junction clusters).
    near = cv2.dilate(filled.view(np.uint8), np.ones((5, 5), np.uint8)).view(bool)
    return np.where(near, thin(skeleton | filled), skeleton)


@njit(cache=True)
def _climb(
    mask: np.ndarray,
    distance: np.ndarray,
    near_skeleton: np.ndarray,
    skeleton: np.ndarray,
    corners: np.ndarray,
    steps: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """From each corner pixel (row, col) of ``corners`` on the mask, the climb up the
    distance transform to the first pixel next to the skeleton (``near_skeleton`` set), each
    step to the neighbour of largest distance (the first in ``steps`` order on ties): the
    ``uint8`` image of the climbs, and for each climb that stops on a ridge top off the
    skeleton, (row, col, skeleton row, skeleton col) of the straight join to be drawn to the
    nearest pixel of ``skeleton`` (the first in raster order on ties), ``(J, 4)``."""
    climbs = np.zeros(mask.shape, np.uint8)
    joins = np.empty((len(corners), 4), np.int64)
    n_joins = 0
    for k in range(len(corners)):
        row, col = corners[k, 0], corners[k, 1]
        if not mask[row, col]:
            continue
        while not near_skeleton[row, col]:
            climbs[row, col] = 1
            best, best_value = 0, distance[row + steps[0, 0], col + steps[0, 1]]
            for s in range(1, len(steps)):
                value = distance[row + steps[s, 0], col + steps[s, 1]]
                if value > best_value:
                    best, best_value = s, value
            if best_value <= distance[row, col]:
                # Joins are few: the skeleton is scanned for each, in raster order.
                nearest_row, nearest_col, nearest_distance = 0, 0, -1
                for r in range(skeleton.shape[0]):
                    for c in range(skeleton.shape[1]):
                        if not skeleton[r, c]:
                            continue
                        dr, dc = r - row, c - col
                        if nearest_distance < 0 or dr * dr + dc * dc < nearest_distance:
                            nearest_row, nearest_col = r, c
                            nearest_distance = dr * dr + dc * dc
                joins[n_joins, 0], joins[n_joins, 1] = row, col
                joins[n_joins, 2], joins[n_joins, 3] = nearest_row, nearest_col
                n_joins += 1
                break
            row, col = row + steps[best, 0], col + steps[best, 1]
        climbs[row, col] = 1
    return climbs, joins[:n_joins]
