"""Cheap path shortening: greedy vertex skipping, then seeded random shortcuts.

OMPL's ``simplifySolution`` costs several times the planning itself on Baxter (about 100 ms);
these two passes use the edge checks of :class:`CollisionChecker`, which stop early, and
every edge they keep is made of checked configurations at most the checker's resolution
apart, so the result stays valid.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from robots.checks import ArgumentValueError, as_generator, check_integer, check_number

EdgeCheck = Callable[[np.ndarray, np.ndarray], bool]


def path_length(path: np.ndarray) -> float:
    """Joint-space length of a piecewise-linear path (sum of Euclidean edge lengths, radians)."""
    path = np.asarray(path, dtype=np.float64)
    if path.ndim != 2 or len(path) == 0:
        raise ArgumentValueError(f"path must have shape (K >= 1, nq), got {path.shape}")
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


def edge_steps(q0: np.ndarray, q1: np.ndarray, resolution: float) -> int:
    """Intervals an edge is checked in at ``resolution`` (as ``CollisionChecker`` does it)."""
    return max(1, math.ceil(float(np.linalg.norm(np.asarray(q1) - np.asarray(q0))) / resolution))


def random_shortcuts(
    path: np.ndarray,
    edge_valid: EdgeCheck,
    rng: np.random.Generator,
    *,
    attempts: int = 10,
    min_gain: float = 0.02,
    resolution: float | None = None,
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
    resolution : float, optional
        When ``edge_valid`` checks each edge at the configurations splitting it evenly into
        :func:`edge_steps` intervals (``CollisionChecker.motion_valid``), give its resolution:
        the shortcut ends are then drawn among those checked configurations, so that the two
        partial edges left of the old path consist of checked configurations at most
        ``resolution`` apart and need no new check (one edge check per try instead of three).

    Returns
    -------
    np.ndarray, shape (M, nq)
        A path no longer than the input, same start and end, every edge made of checked
        configurations at most ``resolution`` apart (or checked whole when none is given).
    """
    rng = as_generator(rng, name="random_shortcuts")
    attempts = check_integer(attempts, "attempts", minimum=0, maximum=100_000)
    min_gain = check_number(min_gain, "min_gain", minimum=0.0, maximum=1.0, high_open=True)
    if resolution is not None:
        # as CollisionChecker's: finer would count edges in millions of intervals
        resolution = check_number(resolution, "resolution", minimum=1e-3)
    path = np.asarray(path, dtype=np.float64)
    # Checked intervals of each edge; a partial edge cut at a checked configuration keeps
    # the intervals on its side.
    steps = (
        None
        if resolution is None
        else [edge_steps(a, b, resolution) for a, b in zip(path[:-1], path[1:], strict=True)]
    )
    for _ in range(attempts):
        if len(path) < 3:
            break
        first, second = sorted(rng.choice(len(path) - 1, size=2, replace=False))
        if steps is None:
            fraction_a, fraction_b = rng.uniform(size=2)
        else:
            cut_a = int(rng.integers(1, steps[first] + 1))
            cut_b = int(rng.integers(0, steps[second]))
            fraction_a, fraction_b = cut_a / steps[first], cut_b / steps[second]
        a = path[first] + fraction_a * (path[first + 1] - path[first])
        b = path[second] + fraction_b * (path[second + 1] - path[second])
        old = path_length(np.vstack([a, path[first + 1 : second + 1], b]))
        # Tiny gains are not worth the edge checks (about 1 ms each on Baxter).
        if np.linalg.norm(b - a) >= old - min_gain * path_length(path):
            continue
        if steps is None:
            # The partial edges lie on valid edges, yet are checked too: their
            # configurations at the checker's resolution differ from the original edges' ones.
            valid = (
                edge_valid(a, b) and edge_valid(path[first], a) and edge_valid(b, path[second + 1])
            )
        else:
            valid = edge_valid(a, b)
        if not valid:
            continue
        path = np.vstack([path[: first + 1], a, b, path[second + 1 :]])
        if steps is not None:
            steps = [
                *steps[:first],
                cut_a,
                edge_steps(a, b, resolution),
                steps[second] - cut_b,
                *steps[second + 1 :],
            ]
    return path


def shorten_path(
    path: np.ndarray,
    edge_valid: EdgeCheck,
    rng: np.random.Generator | int,
    *,
    attempts: int = 10,
    resolution: float | None = None,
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
    resolution : float, optional
        Resolution of ``edge_valid``'s evenly spaced checks, see :func:`random_shortcuts`.

    Returns
    -------
    np.ndarray, shape (M, nq)
    """
    generator = as_generator(rng, name="shorten_path")
    checked = remembered(edge_valid)
    shorter = skip_vertices(path, checked)
    shorter = random_shortcuts(
        shorter, checked, generator, attempts=attempts, resolution=resolution
    )
    return skip_vertices(shorter, checked)


def remembered(edge_valid: EdgeCheck) -> EdgeCheck:
    """``edge_valid`` answering again from memory for an edge it has already checked.

    The second vertex-skipping pass asks again about many edges of the first one (a third of
    its checks on the suite), most of them blocked ones, which cost tens of configurations
    each before the collision is found.
    """
    answers: dict[tuple[bytes, bytes], bool] = {}

    def check(q0: np.ndarray, q1: np.ndarray) -> bool:
        key = (
            np.asarray(q0, dtype=np.float64).tobytes(),
            np.asarray(q1, dtype=np.float64).tobytes(),
        )
        if key not in answers:
            answers[key] = edge_valid(q0, q1)
        return answers[key]

    return check
