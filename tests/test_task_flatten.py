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
    warped_correspondence,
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


@pytest.mark.parametrize("correspond", [contour_correspondence, warped_correspondence])
def test_correspondence_undoes_start_node_and_direction(correspond):
    for shift in range(8):
        for reverse in (False, True):
            relabelled = np.roll(SQUARE, shift, axis=0)
            if reverse:
                relabelled = relabelled[::-1]
            match = correspond(relabelled, SQUARE)
            np.testing.assert_array_equal(SQUARE[match.target_index], relabelled)
            assert match.reversed == reverse
            assert flatten_error(relabelled, SQUARE) == 0.0
    with pytest.raises(PlanError, match="same node count"):
        correspond(SQUARE, SQUARE[:6])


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
    target = contour_graph(sample_garment("short-sleeve-top", rng=seed).mask, n_nodes=48)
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
    with pytest.raises(ValueError, match="max_steps must be an integer in \\[1, inf\\)"):
        flatten_plan(flat, flat, max_steps=0)
    with pytest.raises(PlanError, match="shape"):
        flatten_error(np.zeros((8, 3)), SQUARE)


def _circle(n: int = 32, radius: float = 40.0) -> np.ndarray:
    angles = 2 * np.pi * np.arange(n) / n
    return np.column_stack([100 + radius * np.cos(angles), 100 + radius * np.sin(angles)])


def test_a_displaced_flap_ranks_above_a_larger_isolated_error():
    target = _circle()
    current = target.copy()
    current[5] -= [0.0, 30.0]  # one node pushed in by 30 px
    for k in range(18, 23):  # a flap of five nodes folded in by 20 px
        current[k] -= 20.0 * (target[k] - 100) / 40
    first = flatten_plan(_ring(current), _ring(target), max_steps=1).steps[0]
    assert first.pick.node in range(18, 23)
    by_own_error = flatten_plan(_ring(current), _ring(target), max_steps=1, flap_width=0)
    assert by_own_error.steps[0].pick.node == 5


def test_the_flap_peak_picks_the_fold_edge_s_most_displaced_node_not_its_corner():
    target = _circle(64)  # a flap is a node and its 64 // 32 = 2 ring neighbours either side
    current = target.copy()
    # a layer folded in (tuning seed 8's hem, by the ratios): two fold-edge nodes 32 px in, the
    # corner beside them 8 px, then 3.5 and 2.2 px
    for k, depth in {20: 32.0, 21: 32.0, 22: 8.0, 23: 3.5, 24: 2.2}.items():
        current[k] -= depth * (target[k] - 100) / 40
    ranked = flatten_plan(_ring(current), _ring(target), max_steps=1).steps[0]
    peak = flatten_plan(_ring(current), _ring(target), max_steps=1, flap_peak=True).steps[0]
    # ranked by the flap's mean displacement, the corner's window (20-24) wins
    assert ranked.pick.node == 22
    # its flap's largest own error is on the fold edge, pulled to its own target
    assert peak.pick.node in (20, 21)
    assert peak.place.xy == pytest.approx(tuple(target[peak.pick.node]))
    with pytest.raises(TypeError, match="flap_peak"):
        flatten_plan(_ring(current), _ring(target), flap_peak=1)


def test_picks_spreading_outward_come_before_pulls_into_the_garment():
    target = _circle()
    current = target.copy()
    for k in range(3, 6):  # pushed out by 25 px: its target lies inside the current contour
        current[k] += 25.0 * (target[k] - 100) / 40
    for k in range(19, 22):  # folded in by 15 px: its target lies outside
        current[k] -= 15.0 * (target[k] - 100) / 40
    plan = flatten_plan(_ring(current), _ring(target), max_steps=2)
    assert plan.steps[0].pick.node in range(19, 22)
    assert plan.steps[1].pick.node in range(3, 6)
    inward_too = flatten_plan(_ring(current), _ring(target), max_steps=1, outward_first=False)
    assert inward_too.steps[0].pick.node in range(3, 6)
    with pytest.raises(ValueError, match="flap_width"):
        flatten_plan(_ring(current), _ring(target), flap_width=-1)


def test_parts_placed_by_earlier_steps_are_left_out():
    target = _circle()
    current = target.copy()
    for k in range(3, 6):  # two flaps folded in, the first by more
        current[k] -= 20.0 * (target[k] - 100) / 40
    for k in range(19, 22):
        current[k] -= 10.0 * (target[k] - 100) / 40
    assert flatten_plan(_ring(current), _ring(target), max_steps=1).steps[0].pick.node == 4
    relabelled = _ring(np.roll(current, 7, axis=0))  # node numbers of a new view differ
    later = flatten_plan(relabelled, _ring(target), max_steps=4, done_targets=[4])
    assert [step.place.node for step in later.steps] == [20]
    with pytest.raises(PlanError, match="done_targets"):
        flatten_plan(_ring(current), _ring(target), done_targets=[32])


def _drifted(n: int, drift: np.ndarray, start: float = 0.0) -> np.ndarray:
    """Points of the 40 px circle at arc positions ``i + drift[i]`` (in node spacings)."""
    angles = 2 * np.pi * (np.arange(n) + drift + start) / n
    return np.column_stack([100 + 40 * np.cos(angles), 100 + 40 * np.sin(angles)])


def test_the_warp_does_not_pull_nodes_that_only_drifted_along_the_outline():
    # every current node lies on the target outline, but a stretch of the ring has drifted
    # 3 node spacings along it (as arc-length resampling does around a part folded under)
    n = 32
    drift = np.zeros(n)
    drift[8:16] = 3.0 * np.sin(np.pi * np.arange(1, 9) / 9)
    target, current = _drifted(n, np.zeros(n)), _drifted(n, drift, start=0.25)
    shifted = contour_correspondence(current, target).target_index
    warped = warped_correspondence(current, target).target_index
    spacing = 2 * np.pi * 40 / n
    shift_error = np.hypot(*(target[shifted] - current).T)
    warp_error = np.hypot(*(target[warped] - current).T)
    assert shift_error.max() > 2 * spacing  # the cyclic shift pulls them along the outline
    assert warp_error.max() < 0.6 * spacing  # the warp matches each to the target beside it
    # so a plan that warps has nothing left to pull, where one that shifts pulls along it
    min_error = spacing  # L1 of a half spacing is at most 0.71 spacing
    assert len(flatten_plan(_ring(current), _ring(target), min_error=min_error)) == 0
    along = flatten_plan(_ring(current), _ring(target), min_error=min_error, match="shift")
    assert len(along) > 0
    with pytest.raises(PlanError, match="match"):
        flatten_plan(_ring(current), _ring(target), match="nearest")


def test_the_warp_keeps_a_displaced_flap_on_its_own_targets():
    target = _circle()
    current = target.copy()
    for k in range(18, 23):  # a flap folded in by 20 px
        current[k] -= 20.0 * (target[k] - 100) / 40
    relabelled = np.roll(current, 5, axis=0)[::-1]
    match = warped_correspondence(relabelled, target)
    expected = np.roll(np.arange(32), 5)[::-1]
    np.testing.assert_array_equal(match.target_index, expected)
    first = flatten_plan(_ring(relabelled), _ring(target), max_steps=1).steps[0]
    assert first.place.node in range(18, 23)
    np.testing.assert_allclose(first.place.xy, target[first.place.node])
