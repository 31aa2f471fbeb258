"""Small geometry helpers shared by every layer: polygons, polylines, rotations.

Plain numpy in, numpy out; the lowest layer (``robots``) holds them so that ``planners`` and
``graphcloth`` can use the same ones. Polygons are ``(N, 2)`` arrays of vertices, closed
implicitly (the last vertex joins the first), in whatever unit the caller uses (pixels or
metres).
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError, as_float_array

__all__ = [
    "UP",
    "distance_to_polygon",
    "points_in_polygon",
    "polyline_length",
    "quaternion_from_rotation",
    "signed_area",
]

#: The world's vertical axis (Baxter's base frame: z up), shape (3,).
UP = np.array([0.0, 0.0, 1.0])


def signed_area(polygon: np.ndarray) -> float:
    """Shoelace signed area of a closed polygon, in the square of its unit.

    Parameters
    ----------
    polygon : ndarray, shape (N, 2)
        Vertices (x, y) as stored.

    Returns
    -------
    float
        Positive when the vertices run counter-clockwise in the (x, y) frame; with y pointing
        down (images) such a polygon is drawn clockwise on screen.
    """
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def points_in_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Whether each point lies inside the closed polygon (even-odd rule).

    Parameters
    ----------
    points : ndarray, shape (M, 2)
    polygon : ndarray, shape (N, 2)

    Returns
    -------
    ndarray of bool, shape (M,)
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    polygon = np.asarray(polygon, dtype=np.float64)
    x, y = points[:, 0:1], points[:, 1:2]
    x0, y0 = polygon[:, 0], polygon[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    spans = (y0 > y) != (y1 > y)
    # Horizontal edges never span a row, so their division by zero is masked out by `spans`.
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing_x = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return (spans & (x < crossing_x)).sum(axis=1) % 2 == 1


def distance_to_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance of each point to the closed polygon's boundary.

    Parameters
    ----------
    points : ndarray, shape (K, 2)
    polygon : ndarray, shape (N, 2)

    Returns
    -------
    ndarray, shape (K,)
        Distances in the polygon's unit.
    """
    q = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    a = np.asarray(polygon, dtype=np.float64)
    d = np.roll(a, -1, axis=0) - a
    rel = q[:, None, :] - a[None, :, :]
    length2 = np.maximum((d * d).sum(axis=1), np.finfo(float).tiny)
    t = np.clip((rel * d[None]).sum(axis=2) / length2, 0.0, 1.0)
    nearest = a[None] + t[..., None] * d[None]
    return np.linalg.norm(q[:, None, :] - nearest, axis=2).min(axis=1)


def polyline_length(path: np.ndarray) -> float:
    """Length of a piecewise-linear path (sum of Euclidean segment lengths).

    Parameters
    ----------
    path : ndarray, shape (K >= 1, D)
        Points in any dimension D (pixels, metres, or joint angles in radians).

    Raises
    ------
    ValueError
        If ``path`` is not a non-empty 2-D array.
    """
    path = as_float_array(path, "path")
    if path.ndim != 2 or len(path) == 0:
        raise ArgumentValueError(f"path must have shape (K >= 1, D), got {path.shape}")
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def quaternion_from_rotation(rotation: np.ndarray) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation matrix, as MuJoCo stores orientations.

    Parameters
    ----------
    rotation : ndarray, shape (3, 3)
    """
    import mujoco  # MuJoCo's own conversion, so that generated models match it bit for bit.

    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(rotation, dtype=np.float64).ravel())
    return quaternion.tolist()
