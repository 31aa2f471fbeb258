"""Cheap path shortening: greedy vertex skipping, then seeded random shortcuts.

OMPL's ``simplifySolution`` costs several times the planning itself on Baxter (about 100 ms);
these two passes use the batched edge checks of :class:`CollisionChecker` and stop early, and
every edge they keep has been checked, so the result stays valid.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

EdgeCheck = Callable[[np.ndarray, np.ndarray], bool]


def path_length(path: np.ndarray) -> float:
    """Joint-space length of a piecewise-linear path (sum of Euclidean edge lengths, radians)."""
    path = np.asarray(path, dtype=np.float64)
    if path.ndim != 2 or len(path) == 0:
        raise ValueError(f"path must have shape (K >= 1, nq), got {path.shape}")
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def skip_vertices(path: np.ndarray, edge_valid: EdgeCheck) -> np.ndarray:
    """Greedily connect each kept waypoint to the farthest later waypoint it sees directly.

    Parameters
    ----------
    path : np.ndarray, shape (K, nq)
        Valid piecewise-linear path.
    edge_valid : callable (q0, q1) -> bool
        Straight-edge validity.

    Returns
    -------
    np.ndarray, shape (M, nq), M <= K
        Sub-sequence of the waypoints, same start and end.
    """
    path = np.asarray(path, dtype=np.float64)
    kept = [0]
    current = 0
    last = len(path) - 1
    while current < last:
        # Farthest first: one success replaces many short checks; the direct next waypoint is
        # known valid, so the loop always advances.
        for candidate in range(last, current, -1):
            if candidate == current + 1 or edge_valid(path[current], path[candidate]):
                kept.append(candidate)
                current = candidate
                break
    return path[kept]


def random_shortcuts(
    path: np.ndarray,
    edge_valid: EdgeCheck,
    rng: np.random.Generator,
    *,
    attempts: int = 10,
    min_gain: float = 0.02,
) -> np.ndarray:
    """Try ``attempts`` shortcuts between random points on two different edges of the path.

    Parameters
    ----------
    path : np.ndarray, shape (K, nq)
        Valid piecewise-linear path.
    edge_valid : callable (q0, q1) -> bool
        Straight-edge validity.
    rng : numpy.random.Generator
        Source of the random points.
    attempts : int
        Number of shortcut tries.
    min_gain : float
        A shortcut is taken only if it shortens the path by at least this fraction.

    Returns
    -------
    np.ndarray, shape (M, nq)
        A path no longer than the input, same start and end, every edge checked.
    """
    if attempts < 0:
        raise ValueError(f"attempts must be >= 0, got {attempts}")
    if not 0.0 <= min_gain < 1.0:
        raise ValueError(f"min_gain must be within [0, 1), got {min_gain}")
    path = np.asarray(path, dtype=np.float64)
    for _ in range(attempts):
        if len(path) < 3:
            break
        first, second = sorted(rng.choice(len(path) - 1, size=2, replace=False))
        if second - first < 1:
            continue
        a = path[first] + rng.uniform() * (path[first + 1] - path[first])
        b = path[second] + rng.uniform() * (path[second + 1] - path[second])
        old = path_length(np.vstack([a, path[first + 1 : second + 1], b]))
        # Tiny gains are not worth three edge checks (about 1 ms each on Baxter).
        if np.linalg.norm(b - a) >= old - min_gain * path_length(path):
            continue
        # The partial edges lie on valid edges, yet are checked too: their configurations at
        # the checker's resolution differ from the original edges' ones.
        if edge_valid(a, b) and edge_valid(path[first], a) and edge_valid(b, path[second + 1]):
            path = np.vstack([path[: first + 1], a, b, path[second + 1 :]])
    return path


def shorten_path(
    path: np.ndarray,
    edge_valid: EdgeCheck,
    rng: np.random.Generator | int,
    *,
    attempts: int = 10,
) -> np.ndarray:
    """Vertex skipping, random shortcuts, then vertex skipping again (drops the split points).

    Parameters
    ----------
    path : np.ndarray, shape (K, nq)
    edge_valid : callable (q0, q1) -> bool
    rng : numpy.random.Generator or int
        Generator or seed.
    attempts : int
        Random shortcut tries.

    Returns
    -------
    np.ndarray, shape (M, nq)
    """
    generator = np.random.default_rng(rng)
    shorter = skip_vertices(path, edge_valid)
    shorter = random_shortcuts(shorter, edge_valid, generator, attempts=attempts)
    return skip_vertices(shorter, edge_valid)
