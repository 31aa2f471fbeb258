"""Hausdorff distances between many pixel sets at once, on one grid of distance transforms.

The directed distance from a set Q to a set D is the largest value of D's Euclidean distance
transform at Q's pixels, so one transform per set serves every pair. Sets of different pixel
sizes (zoomed photographs) are put on one grid whose cell is their smallest size, coarser
where that grid would be wider than ``2 * MAX_HALF + 1`` cells; their points are rounded to
it. Where it is coarser, the pairs of sets that reach half as far from their origins are
measured again on a grid of half the cell, and so on down to their smallest pixel: small
items compared with small items keep their fine pixels at a bounded cost. The transforms are
made :data:`CHUNK` at a time, so memory stays bounded.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["CHUNK", "MAX_HALF", "hausdorff"]

#: Largest half side of the common grid of :func:`hausdorff`, cells (memory and time).
MAX_HALF = 320

#: Distance transforms held at once by :func:`_directed` (memory: CHUNK grids of float32).
CHUNK = 48


def _distance_stack(point_sets: Sequence[np.ndarray], half: np.ndarray) -> np.ndarray:
    """Euclidean distance transforms, float32 (N, 2 half_r + 1, 2 half_c + 1), of centred sets."""
    from scipy.ndimage import distance_transform_edt

    shape = tuple(int(v) for v in 2 * half + 1)
    stack = np.empty((len(point_sets), *shape), dtype=np.float32)
    for i, points in enumerate(point_sets):
        grid = np.ones(shape, dtype=bool)
        grid[points[:, 0] + half[0], points[:, 1] + half[1]] = False
        stack[i] = distance_transform_edt(grid)
    return stack


def _directed(sources: Sequence[np.ndarray], targets: Sequence[np.ndarray], half) -> np.ndarray:
    """Directed Hausdorff distances (Ns, Nt) from each source set to each target set, cells."""
    out = np.empty((len(sources), len(targets)), dtype=np.float64)
    for start in range(0, len(targets), CHUNK):
        stack = _distance_stack(targets[start : start + CHUNK], half)
        for i, points in enumerate(sources):
            p = points + half
            out[i, start : start + len(stack)] = stack[:, p[:, 0], p[:, 1]].max(axis=1)
    return out


def hausdorff(
    queries: Sequence[np.ndarray],
    database: Sequence[np.ndarray],
    query_sizes: Sequence[float] | None = None,
    database_sizes: Sequence[float] | None = None,
) -> np.ndarray:
    """Hausdorff distances (Nq, Nd) between centred pixel sets, in pixel sizes.

    Parameters
    ----------
    queries, database : sequences of np.ndarray of int64, shapes (P, 2)
        (row, column) pixels relative to a common origin (the silhouette's centroid), each
        set non-empty. ``database`` may be ``queries`` itself (the same list object, with the
        same sizes object): each direction is then computed once.
    query_sizes, database_sizes : sequences of float, optional
        Each set's pixel size (default 1).

    Returns
    -------
    np.ndarray of float64, shape (Nq, Nd)
        In the pixel sizes' unit; exact where every size is the same.
    """
    same = database is queries and database_sizes is query_sizes
    sizes_q = np.ones(len(queries)) if query_sizes is None else np.asarray(query_sizes, float)
    sizes_d = (
        np.ones(len(database)) if database_sizes is None else np.asarray(database_sizes, float)
    )
    reach_q = np.array([np.abs(p).max() * s for p, s in zip(queries, sizes_q, strict=True)])
    reach_d = (
        reach_q
        if same
        else np.array([np.abs(p).max() * s for p, s in zip(database, sizes_d, strict=True)])
    )
    out = np.empty((len(queries), len(database)), dtype=np.float64)
    # tiers: all pairs on a grid at most MAX_HALF cells wide, then again, finer, the pairs of
    # sets reaching at most half as far, ...: each pair ends measured on the finest grid its
    # two sets fit, down to their smallest pixel
    bound = float(max(reach_q.max(), reach_d.max()))
    while True:
        rows, cols = np.flatnonzero(reach_q <= bound), np.flatnonzero(reach_d <= bound)
        if len(rows) == 0 or len(cols) == 0:
            break
        finest = float(min(sizes_q[rows].min(), sizes_d[cols].min()))
        cell = max(finest, bound / MAX_HALF)
        out[np.ix_(rows, cols)] = _on_grid(
            [queries[i] for i in rows],
            None if same else [database[j] for j in cols],
            sizes_q[rows],
            sizes_d[cols],
            cell,
        )
        if cell == finest:
            break
        bound /= 2
    return out


def _on_grid(
    queries: list[np.ndarray],
    database: list[np.ndarray] | None,
    sizes_q: np.ndarray,
    sizes_d: np.ndarray,
    cell: float,
) -> np.ndarray:
    """Hausdorff distances with every set rounded to one grid of ``cell``; ``database`` None:
    the queries against themselves."""

    def on_grid(sets: Sequence[np.ndarray], sizes: np.ndarray) -> list[np.ndarray]:
        return [np.round(p * (s / cell)).astype(np.int64) for p, s in zip(sets, sizes, strict=True)]

    q = on_grid(queries, sizes_q)
    d = q if database is None else on_grid(database, sizes_d)
    half = np.max([np.abs(p).max(axis=0) for p in q + ([] if database is None else d)], axis=0) + 1
    q_to_d = _directed(q, d, half)
    d_to_q = q_to_d if database is None else _directed(d, q, half)
    return cell * np.maximum(q_to_d, d_to_q.T)
