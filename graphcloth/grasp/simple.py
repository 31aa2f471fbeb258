"""Baseline grasp points: the area's centroid and its highest point (nearest the camera)."""

from __future__ import annotations

import numpy as np

from graphcloth.grasp.base import GraspPoints, area_pixels, check_area_depth, rank_points

__all__ = ["grasp_centroid", "grasp_highest"]


def grasp_centroid(
    area: np.ndarray, depth: np.ndarray, *, count: int = 5, separation: float = 5.0
) -> GraspPoints:
    """Grasp at the area's centroid, snapped to the nearest area pixel with a valid depth.

    The centroid of a bent or ring-shaped area can fall outside it; the ranking is then by
    distance to the centroid, so the best candidate is the area pixel nearest it.

    Parameters
    ----------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float, shape (H, W)
        Metres; invalid pixels (NaN, <= 0) are never chosen.
    count : int
        At most this many candidates (default 5).
    separation : float
        Minimum distance between ranked candidates, pixels (default 5).

    Returns
    -------
    GraspPoints
        Score = minus the distance to the centroid, pixels.
    """
    area, depth = check_area_depth(area, depth)
    rows, cols = np.nonzero(area)
    centroid = np.array([cols.mean(), rows.mean()])
    xy = area_pixels(area, depth)
    scores = -np.linalg.norm(xy - centroid, axis=1)
    return rank_points(xy, scores, depth, "centroid", count=count, separation=separation)


def grasp_highest(
    area: np.ndarray, depth: np.ndarray, *, count: int = 5, separation: float = 5.0
) -> GraspPoints:
    """Grasp at the area's highest point: the valid pixel of least depth.

    Parameters
    ----------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float, shape (H, W)
        Metres.
    count : int
        At most this many candidates (default 5).
    separation : float
        Minimum distance between ranked candidates, pixels (default 5).

    Returns
    -------
    GraspPoints
        Score = minus the depth, metres.
    """
    area, depth = check_area_depth(area, depth)
    xy = area_pixels(area, depth)
    scores = -depth[xy[:, 1].astype(int), xy[:, 0].astype(int)].astype(np.float64)
    return rank_points(xy, scores, depth, "highest", count=count, separation=separation)
