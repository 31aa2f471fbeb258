"""The trousers' leg pulls: a short leg's fold edge pulled along the template's leg axis."""

import numpy as np
import pytest

from graphcloth.graphs import contour_graph
from graphcloth.pipeline.config import ConfigError
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.pipeline.flatten_legs import leg_pulls, trouser_legs, unfold_legs
from planners.task import match_nodes
from planners.task.flatten import _positions
from robots.checks import ArgumentValueError


def _trousers(right_hem: int = 400, left_hem: int = 400) -> np.ndarray:
    """A 640x480 mask of flat trousers, waist up (rows 100-200), legs down to the hems (rows),
    the gap between the legs columns 290-330."""
    mask = np.zeros((480, 640), bool)
    mask[100:200, 240:380] = True
    mask[200:left_hem, 240:290] = True
    mask[200:right_hem, 330:380] = True
    return mask


def _contours(**hems: int):
    goal = contour_graph(_trousers(), n_nodes=64, category="trousers")
    current = contour_graph(_trousers(**hems), n_nodes=64, category="trousers")
    return current, goal, match_nodes(current, goal)


def test_the_template_gives_the_axis_from_the_waist_to_the_hems_and_two_legs():
    axis, (waist, hem), legs = trouser_legs(contour_graph(_trousers(), n_nodes=64))
    # down the image (rows grow towards the hems), not up: the crotch's gap opens downwards
    assert axis == pytest.approx([0.0, 1.0], abs=0.05)
    assert waist == pytest.approx(100, abs=3) and hem == pytest.approx(399, abs=3)
    points = _positions(contour_graph(_trousers(), n_nodes=64))
    columns = [points[leg, 0] for leg in legs]
    # one leg each side of the gap, every node of it below the crotch (row 200)
    assert sorted(side.mean() > 310 for side in columns) == [False, True]
    assert all((points[leg, 1] > 195).all() for leg in legs)
    with pytest.raises(ArgumentValueError, match="convex"):
        square = np.zeros((480, 640), bool)
        square[100:300, 200:400] = True
        trouser_legs(contour_graph(square, n_nodes=64))


def test_a_folded_leg_is_pulled_from_its_fold_edge_to_the_template_hem():
    # the right leg folded up to row 300: 100 px short of its hem, the left leg whole
    current, goal, matched = _contours(right_hem=300)
    pulls = leg_pulls(current, goal, matched, 20.0)
    assert len(pulls) == 1
    (pull,) = pulls
    # held at the fold edge of the right leg, carried down to the middle of its hem
    assert pull.pick.xy[1] == pytest.approx(299, abs=4) and 330 <= pull.pick.xy[0] <= 380
    assert pull.place.xy == pytest.approx((355, 399), abs=6)
    # a leg short by less than the threshold is left to the plan
    assert leg_pulls(current, goal, matched, 110.0) == []
    # both legs short: the shorter first
    current, goal, matched = _contours(right_hem=330, left_hem=280)
    first, second = leg_pulls(current, goal, matched, 20.0)
    assert first.pick.xy[0] < 300 < second.pick.xy[0]
    # flat trousers have no short leg
    assert leg_pulls(*_contours(), 5.0) == []
    goal = contour_graph(_trousers(), n_nodes=64, category="trousers")
    # the whole pair moved up: no leg is short, the plan moves it
    moved = contour_graph(np.roll(_trousers(), -40, axis=0), n_nodes=64)
    assert leg_pulls(moved, goal, match_nodes(moved, goal), 20.0) == []
    # the right leg folded up and the pair moved 90 px right: the hem's place lies more
    # beside the fold edge than beyond it, the leg is moved, not unfolded
    moved = contour_graph(np.roll(_trousers(right_hem=360), 90, axis=1), n_nodes=64)
    assert leg_pulls(moved, goal, match_nodes(moved, goal), 20.0) == []
    moved = contour_graph(np.roll(_trousers(right_hem=360), 20, axis=1), n_nodes=64)
    assert len(leg_pulls(moved, goal, match_nodes(moved, goal), 20.0)) == 1
    with pytest.raises(ArgumentValueError, match="min_shortfall_px"):
        leg_pulls(current, goal, matched, 0.0)


def test_a_leg_is_pulled_once_an_episode():
    current, goal, matched = _contours(right_hem=330, left_hem=280)
    first, second = leg_pulls(current, goal, matched, 20.0)
    # the shorter (left) leg's hem placed by an earlier step: only the right leg is pulled
    (right,) = leg_pulls(current, goal, matched, 20.0, done_targets=[first.place.node])
    assert right == second
    assert leg_pulls(current, goal, matched, 20.0, done_targets=[0, 1, 2]) == [first, second]


def test_leg_pulls_only_on_trousers_far_from_flat():
    current, goal, matched = _contours(right_hem=300)
    config = FlattenConfig(unfold_leg_px=20.0, unfold_leg_error_px=25.0)
    expected = leg_pulls(current, goal, matched, 20.0)
    assert expected
    assert unfold_legs(config, "trousers", 25.0, current, goal, matched, []) == expected
    # a view within unfold_leg_error_px of flat, another garment or the option off: none
    assert unfold_legs(config, "trousers", 24.9, current, goal, matched, []) == []
    assert unfold_legs(config, "short-sleeve-top", 60.0, current, goal, matched, []) == []
    off = FlattenConfig(unfold_leg_error_px=0.0)
    assert unfold_legs(off, "trousers", 60.0, current, goal, matched, []) == []


def test_unfold_leg_is_checked():
    assert FlattenConfig().unfold_leg_px is None
    for bad in (0.0, -5.0):
        with pytest.raises(ConfigError, match="unfold_leg_px"):
            FlattenConfig(unfold_leg_px=bad)
    with pytest.raises(ConfigError, match="unfold_leg_error_px"):
        FlattenConfig(unfold_leg_error_px=-1.0)


@pytest.mark.slow
def test_an_episode_with_leg_pulls_pulls_a_short_leg_first(cache):
    # about 30 s on 2 loaded cores: the scene, its first view and one pull
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    views = []
    # trousers seed 8 lie with a leg folded up (tuning seed; the defaults pull node 22)
    config = FlattenConfig(max_steps=1, by_category={"trousers": {"unfold_leg_px": 20.0}})
    with make_scene("trousers", seed=8, state="displaced", cache=cache) as scene:
        goal = contour_graph(scene.flat_mask, n_nodes=config.n_nodes, category="trousers")
        result = run_flatten_episode(scene, config, rng=9, on_perception=views.append)
    current = views[0].graph
    expected = leg_pulls(current, goal, match_nodes(current, goal), 20.0)
    assert expected, "the first view has a short leg"
    (step,) = result.steps
    assert (step.pick_node, step.place_node) == (expected[0].pick.node, expected[0].place.node)
    # the plan alone would not have pulled that node
    assert expected[0].pick.node not in [s.pick.node for s in views[0].plan.steps]
