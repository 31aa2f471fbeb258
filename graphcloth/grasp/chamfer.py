"""Chamfer grasp point: the area pixel farthest from the area's boundary (laundry-sorting study)."""

from __future__ import annotations

import numpy as np
from scipy.ndimage import distance_transform_edt

from graphcloth.grasp.base import GraspPoints, area_pixels, check_area_depth, rank_points

__all__ = ["grasp_chamfer"]


def grasp_chamfer(
    area: np.ndarray, depth: np.ndarray, *, count: int = 5, separation: float = 5.0
) -> GraspPoints:
    """Grasp where the distance transform of the area peaks.

    The image border counts as boundary: an area cut by the frame is not assumed to go on.

    Parameters
    ----------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float, shape (H, W)
        Metres; invalid pixels are never chosen.
    count : int
        At most this many candidates (default 5).
    separation : float
        Minimum distance between ranked candidates, pixels (default 5).

    Returns
    -------
    GraspPoints
        Score = Euclidean distance to the nearest pixel outside the area, pixels.
    """
    area, depth = check_area_depth(area, depth)
    rows, cols = np.nonzero(area)
    r0, c0 = rows.min(), cols.min()
    # The transform of the area's box with a one-pixel ring of background is exact: no pixel
    # outside the ring is nearer to a box pixel than the ring is.
    box = np.pad(area[r0 : rows.max() + 1, c0 : cols.max() + 1], 1)
    distance = distance_transform_edt(box)
    xy = area_pixels(area, depth)
    scores = distance[xy[:, 1].astype(int) - r0 + 1, xy[:, 0].astype(int) - c0 + 1]
    return rank_points(xy, scores, depth, "chamfer", count=count, separation=separation)
