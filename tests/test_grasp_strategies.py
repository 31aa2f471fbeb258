"""Every grasp strategy: a valid point inside its area on hand-made depth maps; bad input raises."""

import numpy as np
import pytest

from graphcloth.grasp import STRATEGIES, GraspError, grasp_areas, grasp_centroid, grasp_highest
from graphcloth.grasp.chamfer import grasp_chamfer
from graphcloth.grasp.synthetic import synthetic_ridge


def _l_shape() -> tuple[np.ndarray, np.ndarray]:
    """An L-shaped area (its centroid lies outside it) on a 0.9 m table, a bump in one arm."""
    area = np.zeros((60, 60), bool)
    area[5:55, 5:20] = True  # vertical arm
    area[40:55, 5:55] = True  # horizontal arm
    rows, cols = np.mgrid[0:60, 0:60]
    depth = np.full((60, 60), 0.9, np.float32)
    bump = 0.03 * np.exp(-((cols - 12.0) ** 2) / (2 * 3.0**2))  # a vertical wrinkle in x = 12
    depth[area] = (0.88 - bump)[area]
    return area, depth


@pytest.mark.parametrize("strategy", sorted(STRATEGIES))
def test_each_strategy_returns_points_inside_the_area(strategy):
    area, depth = _l_shape()
    depth[45, 30] = np.nan  # one invalid pixel, never to be chosen
    points = STRATEGIES[strategy](area, depth, count=3)
    assert points.strategy == strategy and 1 <= len(points) <= 3
    scores = [c.score for c in points.candidates]
    assert scores == sorted(scores, reverse=True)
    for candidate in points.candidates:
        x, y = (int(round(c)) for c in candidate.xy)
        assert area[y, x] and np.isfinite(depth[y, x])
        assert candidate.depth == pytest.approx(float(depth[y, x]))


def test_centroid_outside_the_area_snaps_to_the_nearest_area_pixel():
    area, depth = _l_shape()
    rows, cols = np.nonzero(area)
    centroid = np.array([cols.mean(), rows.mean()])
    assert not area[int(round(centroid[1])), int(round(centroid[0]))]
    best = grasp_centroid(area, depth).best
    distances = np.linalg.norm(np.stack([cols, rows], 1) - centroid, axis=1)
    assert np.linalg.norm(np.array(best.xy) - centroid) == pytest.approx(distances.min())


def test_highest_point_is_the_least_depth():
    area, depth = _l_shape()
    depth[50, 50] = 0.7  # a spike on top
    assert grasp_highest(area, depth).best.xy == (50.0, 50.0)


def test_chamfer_is_the_centre_of_a_disc():
    rows, cols = np.mgrid[0:41, 0:41]
    area = (cols - 23) ** 2 + (rows - 17) ** 2 <= 12**2
    best = grasp_chamfer(area, np.ones((41, 41), np.float32)).best
    assert best.xy == (23.0, 17.0)
    assert best.score == pytest.approx(np.hypot(12, 1))  # nearest outside pixel: (+12, +1)


def test_ranked_candidates_are_separated():
    area, depth = _l_shape()
    points = grasp_highest(area, depth, count=5, separation=6.0)
    xy = np.array([c.xy for c in points.candidates])
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=-1)[np.triu_indices(len(xy), 1)]
    assert len(points) == 5 and gaps.min() >= 6.0


@pytest.mark.parametrize("strategy", sorted(STRATEGIES))
def test_bad_input_raises_a_clear_error(strategy):
    function = STRATEGIES[strategy]
    area, depth = _l_shape()
    with pytest.raises(GraspError, match="empty"):
        function(np.zeros_like(area), depth)
    with pytest.raises(GraspError, match="valid depth"):
        function(area, np.full(depth.shape, np.nan, np.float32))
    with pytest.raises(GraspError, match="differs"):
        function(area, depth[:-1])
    with pytest.raises(GraspError, match="bool"):
        function(area.astype(np.uint8), depth)


def test_grasp_areas_runs_a_strategy_per_label():
    ridge = synthetic_ridge((40, 80), angle_deg=90.0, rng=0)
    labels = np.zeros((40, 80), np.int32)
    labels[5:35, 5:38] = 1
    labels[5:35, 42:76] = 2  # 1020 px, area 1 has 990
    result = grasp_areas(labels, ridge.depth, strategy="filter_chain", edge_margin=0.0)
    assert sorted(result) == [1, 2]
    for label, points in result.items():
        x, y = (int(c) for c in points.best.xy)
        assert labels[y, x] == label
    assert sorted(grasp_areas(labels, ridge.depth, strategy="chamfer", min_pixels=1000)) == [2]
    flat = np.full((40, 80), 1.0, np.float32)
    with pytest.raises(GraspError, match="area 1: no 17-pixel window"):
        grasp_areas(labels, flat, strategy="wrinkles")
    with pytest.raises(GraspError, match="unknown grasp strategy"):
        grasp_areas(labels, ridge.depth, strategy="magic")
    with pytest.raises(GraspError, match="no area"):
        grasp_areas(np.zeros_like(labels), ridge.depth)
