"""Flatten error, score and plans, as DESIGN.md defines them."""

import networkx as nx
import numpy as np
import pytest

from graphcloth.garments import sample_garment
from graphcloth.graphs import contour_graph, node_positions
from planners.task import (
    PlanError,
    contour_correspondence,
    flatten_error,
    flatten_plan,
    flatten_score,
)


def _ring(points: np.ndarray) -> nx.Graph:
    graph = nx.cycle_graph(len(points))
    for n, xy in enumerate(points):
        graph.nodes[n].update(pos=tuple(float(c) for c in xy), kind="contour")
    graph.graph.update(kind="contour", image_size=(200, 200), category=None)
    return graph


SQUARE = np.array([[0, 0], [10, 0], [20, 0], [20, 10], [20, 20], [10, 20], [0, 20], [0, 10]], float)


def test_error_is_the_mean_l1_distance_of_matched_nodes():
    shifted = SQUARE + [3.0, 4.0]
    assert flatten_error(shifted, SQUARE) == pytest.approx(7.0)
    assert flatten_error(shifted, SQUARE, align=False) == pytest.approx(7.0)
    moved = SQUARE.copy()
    moved[2] += [8.0, -4.0]
    assert flatten_error(moved, SQUARE) == pytest.approx(12.0 / 8)


def test_correspondence_undoes_start_node_and_direction():
    for shift in range(8):
        for reverse in (False, True):
            relabelled = np.roll(SQUARE, shift, axis=0)
            if reverse:
                relabelled = relabelled[::-1]
            match = contour_correspondence(relabelled, SQUARE)
            np.testing.assert_array_equal(SQUARE[match.target_index], relabelled)
            assert flatten_error(relabelled, SQUARE) == 0.0


def test_score():
    assert flatten_score(10.0, 2.0) == pytest.approx(0.8)
    assert flatten_score(10.0, 10.0) == 0.0
    assert flatten_score(10.0, 15.0) == pytest.approx(-0.5)
    with pytest.raises(PlanError, match="already flat"):
        flatten_score(0.0, 0.0)
    with pytest.raises(PlanError, match="finite"):
        flatten_score(float("nan"), 1.0)


@pytest.mark.parametrize("seed", range(10))
def test_plans_lower_the_error_on_perturbed_contours(seed):
    rng = np.random.default_rng(seed)
    target = contour_graph(sample_garment("short-sleeve-top", seed=seed).mask, n_nodes=48)
    points = node_positions(target)
    current_points = points + rng.normal(0.0, 1.0, points.shape)
    for centre in rng.choice(48, size=2, replace=False):  # drag two parts of the outline
        offset = rng.uniform(-25, 25, 2)
        for k in range(-4, 5):
            current_points[(centre + k) % 48] += offset * (1 - abs(k) / 5)
    current_points = np.roll(current_points, int(rng.integers(48)), axis=0)
    current = _ring(current_points)
    plan = flatten_plan(current, target, max_steps=4)
    assert 0 < len(plan) <= 4
    assert len({step.pick.node for step in plan.steps}) == len(plan)
    before = flatten_error(current, target)
    after_points = node_positions(current)
    for step in plan.steps:
        np.testing.assert_allclose(step.place.xy, points[step.place.node])
        after_points[step.pick.node] = step.place.xy
    assert flatten_error(after_points, target) < before


def test_no_steps_when_already_flat_and_bad_inputs():
    flat = _ring(SQUARE)
    assert len(flatten_plan(flat, _ring(SQUARE + 0.5))) == 0
    with pytest.raises(PlanError, match="same node count"):
        flatten_plan(flat, _ring(SQUARE[:6]))
    with pytest.raises(PlanError, match="finite"):
        flatten_error(np.full((8, 2), np.nan), SQUARE)
    with pytest.raises(PlanError, match="max_steps"):
        flatten_plan(flat, flat, max_steps=0)
    with pytest.raises(PlanError, match="shape"):
        flatten_error(np.zeros((8, 3)), SQUARE)
