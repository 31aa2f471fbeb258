"""Path shortening on a small plane problem: a disc obstacle in 2-D, checked at a resolution."""

import math

import numpy as np
import pytest

from planners.motion.shortcut import edge_steps, path_length, random_shortcuts, shorten_path

CENTRE = np.array([0.5, 0.0])
RADIUS = 0.3
RESOLUTION = 0.01


def _free(q: np.ndarray) -> bool:
    return float(np.linalg.norm(q - CENTRE)) > RADIUS


class EvenlyCheckedEdges:
    """Edge validity at evenly spaced points, as CollisionChecker.motion_valid does it."""

    def __init__(self):
        self.checked: list[np.ndarray] = []
        self.calls = 0

    def __call__(self, q0, q1):
        self.calls += 1
        steps = edge_steps(q0, q1, RESOLUTION)
        points = q0 + (np.arange(1, steps + 1) / steps)[:, None] * (q1 - q0)
        self.checked.extend(points)
        return all(_free(p) for p in points)


def _detour() -> np.ndarray:
    # Around the disc from (0, 0) to (1, 0) through points well clear of it.
    return np.array([[0.0, 0.0], [0.0, 0.5], [0.25, 0.5], [0.5, 0.5], [0.75, 0.5], [1.0, 0.5],
                     [1.0, 0.0]])  # fmt: skip


def _covered(path: np.ndarray, checked: np.ndarray) -> bool:
    """Every point of the path lies within RESOLUTION / 2 of a checked (or vertex) point."""
    known = np.vstack([checked, path])
    for a, b in zip(path[:-1], path[1:], strict=True):
        for t in np.linspace(0.0, 1.0, 200):
            q = a + t * (b - a)
            if np.min(np.linalg.norm(known - q, axis=1)) > RESOLUTION / 2 + 1e-9:
                return False
    return True


def test_grid_shortcuts_check_one_edge_per_try_and_stay_covered():
    path = _detour()
    edges = EvenlyCheckedEdges()
    # The detour's own edges count as checked, as the planner's edges are.
    for a, b in zip(path[:-1], path[1:], strict=True):
        edges(a, b)
    edges.calls = 0
    rng = np.random.default_rng(4)
    shorter = random_shortcuts(path, edges, rng, attempts=30, resolution=RESOLUTION)
    assert edges.calls <= 30
    assert path_length(shorter) < path_length(path) - 0.2
    np.testing.assert_array_equal(shorter[0], path[0])
    np.testing.assert_array_equal(shorter[-1], path[-1])
    assert _covered(shorter, np.array(edges.checked))
    dense = [a + t * (b - a) for a, b in zip(shorter[:-1], shorter[1:], strict=True)
             for t in np.linspace(0, 1, 101)]  # fmt: skip
    assert all(_free(q) for q in dense)


def test_shortcuts_without_resolution_check_every_new_edge_whole():
    edges = EvenlyCheckedEdges()
    path = _detour()
    shorter = random_shortcuts(path, edges, np.random.default_rng(4), attempts=30)
    assert path_length(shorter) < path_length(path)
    # Each edge of the result is an edge of the input or was itself checked.
    known = {(a.tobytes(), b.tobytes()) for a, b in zip(path[:-1], path[1:], strict=True)}
    seen = EvenlyCheckedEdges()
    for a, b in zip(shorter[:-1], shorter[1:], strict=True):
        assert (a.tobytes(), b.tobytes()) in known or seen(a, b)


def test_shorten_path_ends_valid_and_no_longer():
    edges = EvenlyCheckedEdges()
    path = _detour()
    shorter = shorten_path(path, edges, 2, attempts=20, resolution=RESOLUTION)
    assert path_length(shorter) <= path_length(path)
    # Going around a disc of radius 0.3 from (0, 0) to (1, 0) takes at least its arc.
    assert path_length(shorter) > 1.0
    dense = [a + t * (b - a) for a, b in zip(shorter[:-1], shorter[1:], strict=True)
             for t in np.linspace(0, 1, 101)]  # fmt: skip
    assert all(_free(q) for q in dense)


def test_edge_steps_and_bad_settings():
    assert edge_steps(np.zeros(2), np.array([0.05, 0.0]), 0.01) == 5
    assert edge_steps(np.zeros(2), np.array([0.051, 0.0]), 0.01) == 6
    assert edge_steps(np.zeros(2), np.zeros(2), 0.01) == 1
    assert math.isclose(path_length(_detour()), 2.0)
    with pytest.raises(ValueError, match="resolution"):
        random_shortcuts(_detour(), EvenlyCheckedEdges(), np.random.default_rng(0), resolution=0)
