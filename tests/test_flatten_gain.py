"""A flatten step's predicted gain and the rule that a step not worth its risk is not taken."""

import numpy as np
import pytest

from graphcloth.pipeline.config import ConfigError
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.pipeline.flatten_gates import predicted_step_error
from graphcloth.pipeline.flattening import flat_enough, worth_the_risk
from planners.task import PlanError, Step, Target, flatten_error, predicted_flatten_error
from robots.checks import ArgumentValueError

# a 64-node circle of radius 60 px, the target outline
ANGLES = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
TARGET = np.c_[100 + 60 * np.cos(ANGLES), 100 + 60 * np.sin(ANGLES)]


def _flap(centre: int, offset: tuple[float, float], width: int = 8) -> np.ndarray:
    """The target with the part around ``centre`` folded in by ``offset``, falling off
    linearly over ``width`` ring steps (as a pull drags it)."""
    current = TARGET.copy()
    for k in range(-width, width + 1):
        current[(centre + k) % 64] += np.multiply(offset, 1 - abs(k) / (width + 1))
    return current


def _pull(current: np.ndarray, node: int) -> Step:
    return Step(Target(node, tuple(current[node])), Target(node, tuple(TARGET[node])))


def test_pulling_a_folded_in_flap_back_is_predicted_to_flatten_it():
    current = _flap(0, (-30.0, 0.0))  # the flap at angle 0 pushed 30 px towards the centre
    before = flatten_error(current, TARGET)
    assert before > 3.0
    # pulled out by its centre node, the flap lies flat again
    assert predicted_flatten_error(current, TARGET, _pull(current, 0)) == pytest.approx(
        0.0, abs=1e-6
    )
    # a pull cut to 10 px of the 30 leaves two thirds of the flap's error
    cut = predicted_flatten_error(current, TARGET, _pull(current, 0), carry_px=10.0)
    assert cut == pytest.approx(before * 2 / 3, rel=1e-6)
    # pulling a node off the flap (it is on its target) predicts no gain
    assert predicted_flatten_error(current, TARGET, _pull(current, 32)) == pytest.approx(before)


def test_a_lone_node_off_its_target_is_predicted_to_gain_little():
    current = TARGET.copy()
    current[10] += (0.0, 20.0)  # one node 20 px off: e = 20 / 64 px
    before = flatten_error(current, TARGET)
    assert before == pytest.approx(20.0 / 64)
    # the pull drags the node's neighbours off their targets: predicted worse, not better
    assert predicted_flatten_error(current, TARGET, _pull(current, 10)) > before
    # with no drag the node alone comes back
    assert predicted_flatten_error(current, TARGET, _pull(current, 10), drag=0) == pytest.approx(
        0.0
    )


def test_prediction_checks_its_arguments():
    with pytest.raises(PlanError, match="pick node 64"):
        predicted_flatten_error(TARGET, TARGET, Step(Target(64, (0, 0)), Target(0, (0, 0))))
    with pytest.raises(PlanError, match="node count"):
        predicted_flatten_error(TARGET[:32], TARGET, _pull(TARGET, 0))
    with pytest.raises(ValueError, match="carry_px"):
        predicted_flatten_error(TARGET, TARGET, _pull(TARGET, 0), carry_px=0.0)


def test_a_pull_that_slides_the_whole_garment_is_predicted_to_move_every_node():
    # a garment lying 12 px off its target as a whole, pulled back by one node
    shifted = TARGET + (12.0, 0.0)
    back = _pull(shifted, 0)
    assert flatten_error(shifted, TARGET) == pytest.approx(12.0)
    # the whole garment sliding with the pull brings it back; the dragged part alone does not
    assert predicted_flatten_error(shifted, TARGET, back, slide=1.0) == pytest.approx(0.0, abs=1e-9)
    assert predicted_flatten_error(shifted, TARGET, back) > 9.0
    # a flap pulled out while the rest, on its target, slides half the carry along: the
    # slide costs what the flap gains elsewhere
    flap = _flap(0, (-30.0, 0.0))
    spread = predicted_flatten_error(flap, TARGET, _pull(flap, 0))
    sliding = predicted_flatten_error(flap, TARGET, _pull(flap, 0), slide=0.5)
    assert spread == pytest.approx(0.0, abs=1e-6) and sliding > 5.0
    # the picked node reaches its place whatever the slide
    with pytest.raises(ValueError, match="slide"):
        predicted_flatten_error(flap, TARGET, _pull(flap, 0), slide=1.5)


def test_the_episode_predicts_a_slide_only_when_configured():
    shifted = TARGET + (12.0, 0.0)
    back = _pull(shifted, 0)
    # no carry limit: the prediction needs no view to cut the pull by
    plain = predicted_step_error(None, shifted, TARGET, back, None)
    slid = predicted_step_error(
        None, shifted, TARGET, back, None, slide=FlattenConfig(gain_slide=1.0).gain_slide
    )
    assert slid == pytest.approx(0.0, abs=1e-9) and plain > 9.0
    # by default only the short sleeve top, which slides as a whole under a pull, is
    # predicted to slide
    assert FlattenConfig().slide_for("short-sleeve-top") > 0.0
    assert FlattenConfig().slide_for("trousers") == FlattenConfig().slide_for("vest") == 0.0
    for bad in (-0.1, 1.5, True, "half"):
        with pytest.raises(ConfigError, match="gain_slide"):
            FlattenConfig(gain_slide=bad)
    # a share per garment category; the categories not named do not slide
    per_garment = FlattenConfig(gain_slide={"short-sleeve-top": 0.5})
    assert per_garment.slide_for("short-sleeve-top") == 0.5
    assert per_garment.slide_for("trousers") == 0.0
    assert FlattenConfig.from_mapping(per_garment.to_json()) == per_garment
    with pytest.raises(ConfigError, match=r"unknown garment categories \['t-shirt'\]"):
        FlattenConfig(gain_slide={"t-shirt": 0.5})
    with pytest.raises(ConfigError, match="gain_slide must be a number in"):
        FlattenConfig(gain_slide={"trousers": 2.0})
    # the mask model reads no slide, whatever the table says
    assert FlattenConfig(gain_model="mask").gain_model == "mask"
    with pytest.raises(ArgumentValueError, match="the mask model takes no slide"):
        predicted_step_error(None, shifted, TARGET, back, None, model="mask", slide=0.5)
    with pytest.raises(ArgumentValueError, match="a view is needed"):
        predicted_step_error(None, shifted, TARGET, back, 0.05)


def test_a_step_predicted_to_gain_less_than_its_risk_is_refused_with_the_reason():
    flap = _flap(0, (-30.0, 0.0))
    current = flap.copy()
    current[32] += (0.0, 2.0)  # and a node on the other side barely off
    before = flatten_error(current, TARGET)
    steps = [_pull(current, 32), _pull(current, 0)]
    predicted = [predicted_flatten_error(current, TARGET, step) for step in steps]
    # the flap's pull gains several pixels, the lone node's nothing: only the flap's is kept
    kept, why = worth_the_risk(steps, before, predicted, risk_px=2.0)
    assert kept == [steps[1]] and why is None
    # cut to 1 px of carry neither pull is worth a 2 px risk: none kept, the reason says why
    short = [predicted_flatten_error(current, TARGET, s, carry_px=1.0) for s in steps]
    kept, why = worth_the_risk(steps, before, short, risk_px=2.0)
    assert kept == []
    gain = before - short[1]
    assert 0.0 < gain < 2.0
    assert "node 0" in why and f"gain {gain:.1f} px" in why and "below the risk" in why
    with pytest.raises(ArgumentValueError, match="one predicted error per step"):
        worth_the_risk(steps, before, predicted[:1], risk_px=2.0)


def test_ranked_by_gain_the_best_predicted_pull_comes_first():
    current = _flap(10, (0.0, 25.0))
    steps = [_pull(current, node) for node in (3, 10, 16)]
    before = flatten_error(current, TARGET)
    predicted = [before - 4.0, before - 20.0, None]
    in_order, _ = worth_the_risk(steps, before, predicted, 2.0)
    best_first, _ = worth_the_risk(steps, before, predicted, 2.0, best_first=True)
    assert [s.pick.node for s in in_order] == [3, 10]
    assert [s.pick.node for s in best_first] == [10, 3]


def test_a_saved_config_with_a_removed_field_loads_only_where_it_was_off():
    # a record of the nineteenth pass: the fields it had, the removed ones at their off value
    removed = {"outward_cos": None, "leg_pull_px": None}
    removed.update(unfold_leg_px=None, unfold_leg_error_px=20.0, pin_behind_m=None)
    removed.update(slide_turn=False, peak_width=None, replan_unstarted=False)
    saved = {**FlattenConfig().to_json(), **removed}
    saved["by_category"] = {"trousers": {"unfold_leg_px": None, "step_risk_px": 1.0}}
    loaded = FlattenConfig.from_mapping(saved)
    assert loaded == FlattenConfig(by_category={"trousers": {"step_risk_px": 1.0}})
    assert not set(removed) & set(loaded.to_json())
    for name, value in (
        ("outward_cos", 0.0),
        ("leg_pull_px", 20.0),
        ("unfold_leg_px", 20.0),
        ("unfold_leg_error_px", 0.0),
        ("pin_behind_m", 0.15),
        ("slide_turn", True),
        ("peak_width", 4),
        ("replan_unstarted", True),
    ):
        for changed in ({name: value}, {"by_category": {"trousers": {name: value}}}):
            with pytest.raises(ConfigError, match=f"{name} was removed"):
                FlattenConfig.from_mapping({**saved, **changed})
    with pytest.raises(ConfigError, match="unknown FlattenConfig field"):
        FlattenConfig.from_mapping({"outward": 0.0})


def test_the_trousers_stop_once_a_view_is_flat_within_15_px_by_default():
    # FLATTEN_BY_CATEGORY: the trousers test every view against 15 px, the tops the first
    # view against 10 px; a table given replaces the default whole
    trousers = FlattenConfig().for_category("trousers")
    assert (trousers.flat_error_px, trousers.stop_when_flat) == (15.0, True)
    for top in ("short-sleeve-top", "long-sleeve-top"):
        config = FlattenConfig().for_category(top)
        assert (config.flat_error_px, config.stop_when_flat, config.flap_peak) == (10, False, False)
    plain = FlattenConfig(by_category={}).for_category("trousers")
    assert (plain.flat_error_px, plain.stop_when_flat, plain.flap_peak) == (10.0, False, False)
    # and they pick each flap's most displaced node (the nineteenth pass)
    assert trousers.flap_peak
    # the gate the episode asks: a trousers view at 14 px after a step ends the episode
    assert "flat after 1 steps" in flat_enough(
        14.0, 1, flat_error_px=trousers.flat_error_px, every_view=trousers.stop_when_flat
    )
    assert flat_enough(14.0, 1, flat_error_px=10.0, every_view=False) is None


def test_a_garment_category_can_set_its_own_fields():
    config = FlattenConfig(by_category={"trousers": {"gain_model": "mask", "step_risk_px": 1.0}})
    trousers = config.for_category("trousers")
    assert (trousers.gain_model, trousers.step_risk_px, trousers.by_category) == ("mask", 1.0, {})
    top = config.for_category("short-sleeve-top")
    assert (top.gain_model, top.step_risk_px) == ("contour", FlattenConfig().step_risk_px)
    assert FlattenConfig.from_mapping(config.to_json()) == config
    for bad, message in (
        ({"t-shirt": {}}, "unknown garment categories"),
        ({"trousers": {"risk": 1.0}}, "names no FlattenConfig field"),
        ({"trousers": {"by_category": {}}}, "names no FlattenConfig field"),
        ({"trousers": {"gain_model": "depth"}}, "gain_model must be one of"),
        ({"trousers": 1.0}, "tables of fields"),
    ):
        with pytest.raises(ConfigError, match=message):
            FlattenConfig(by_category=bad)


def test_the_short_sleeve_top_alone_plans_a_refused_view_again_by_default():
    # FLATTEN_BY_CATEGORY: the short sleeve top's gate stops leave most of e on blocked parts
    assert FlattenConfig().for_category("short-sleeve-top").replan_refused
    for garment in ("trousers", "long-sleeve-top"):
        assert not FlattenConfig().for_category(garment).replan_refused
    assert not FlattenConfig(by_category={}).for_category("short-sleeve-top").replan_refused
    with pytest.raises(ConfigError, match="replan_refused must be true or false"):
        FlattenConfig(replan_refused=1)
    with pytest.raises(ConfigError, match="replan_refused"):
        FlattenConfig(by_category={"trousers": {"replan_refused": "yes"}})


def test_a_garment_flat_after_a_step_stops_the_episode_only_when_every_view_is_tested():
    assert "already flat" in flat_enough(8.0, 0, flat_error_px=10.0, every_view=False)
    assert flat_enough(12.0, 0, flat_error_px=10.0, every_view=True) is None
    assert flat_enough(8.0, 2, flat_error_px=10.0, every_view=False) is None
    assert "flat after 2 steps" in flat_enough(8.0, 2, flat_error_px=10.0, every_view=True)


def test_the_risk_is_positive_or_off():
    assert FlattenConfig(step_risk_px=None).step_risk_px is None
    with pytest.raises(ConfigError, match="step_risk_px"):
        FlattenConfig(step_risk_px=0.0)


@pytest.mark.slow
def test_a_displaced_garment_is_left_as_it_lies_when_no_pull_is_worth_the_risk(cache):
    # about 25 s on 2 loaded cores: building the MuJoCo scene and rendering its first view
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    # a risk no 5 cm pull can meet: the episode plans, predicts, and stops before the arm moves
    with make_scene("short-sleeve-top", seed=1, state="displaced", cache=cache) as scene:
        before = scene.cloth.vertices().copy()
        result = run_flatten_episode(scene, FlattenConfig(max_steps=1, step_risk_px=50.0))
        assert (scene.cloth.vertices() == before).all()
    assert result.errors[0] > FlattenConfig().flat_error_px and not result.steps
    document = result.to_json()
    assert document["stopped"].startswith("step 0 not taken: its best pull (node ")
    assert "below the risk of a step, 50.0 px" in document["stopped"]


@pytest.mark.slow
def test_a_risk_set_for_one_garment_category_acts_on_its_episode_and_is_recorded(cache):
    # about 25 s on 2 loaded cores: the scene and its first view
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    # a risk no 5 cm pull can meet, set for the trousers only: no step runs
    config = FlattenConfig(max_steps=1, by_category={"trousers": {"step_risk_px": 50.0}})
    with make_scene("trousers", seed=1, state="displaced", cache=cache) as scene:
        before = scene.cloth.vertices().copy()
        result = run_flatten_episode(scene, config)
        assert (scene.cloth.vertices() == before).all()
    assert result.errors[0] > config.flat_error_px and not result.steps
    document = result.to_json()
    assert document["stopped"].startswith("step 0 not taken: its best pull (node ")
    # the record keeps the whole table, not the trousers' fields alone
    assert config.to_json()["by_category"] == {"trousers": {"step_risk_px": 50.0}}
    assert result.provenance["config"]["by_category"] == {"trousers": {"step_risk_px": 50.0}}


@pytest.mark.slow
def test_an_episode_whose_pulls_cannot_be_started_stops_instead_of_planning_them_again(cache):
    # about 35 s on 2 loaded cores: the scene, one view and the IK restarts of one refused pull
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    # the garment lies at the table's far end, out of both arms' reach
    options = dict(state="displaced", position=(1.15, 0.0), cache=cache)
    config = FlattenConfig(max_steps=3, candidates=1, neighbour_steps=0, step_risk_px=None)
    with make_scene("short-sleeve-top", seed=1, **options) as scene:
        before = scene.cloth.vertices().copy()
        result = run_flatten_episode(scene, config)
        assert (scene.cloth.vertices() == before).all()
    (step,) = result.steps
    assert step.cause == "motion" and "motion planning: GoalUnreachable" in step.reason
    assert result.stopped.startswith("step 0: none of its 1 candidate pulls could be started")
    assert result.errors[0] == result.errors[1]


@pytest.mark.slow
def test_the_flap_peak_unfolds_a_folded_up_hem_that_its_corner_pull_folded_again(cache):
    # about 10 s on 2 loaded cores: tuning seed 8's trousers, whose right hem lies folded up
    from graphcloth.graphs import contour_graph
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene
    from planners.task import flatten_plan

    # the trousers' default (FLATTEN_BY_CATEGORY)
    config = FlattenConfig(max_steps=1)
    views = []
    with make_scene("trousers", seed=8, state="displaced", cache=cache) as scene:
        goal = contour_graph(scene.flat_mask, n_nodes=64, category="trousers")
        result = run_flatten_episode(scene, config, rng=9, on_perception=views.append)
    # the plan without the peak picks the corner of the fold edge (node 22, 16 px off its
    # target beside fold-edge nodes 64 px off), whose pull folded the hem along a diagonal
    # (32.2 -> 45.9 px, the defaults' episode); the peak holds the fold edge and unfolds it
    corner = flatten_plan(views[0].graph, goal, max_steps=1).steps[0].pick.node
    step = result.steps[0]
    assert corner == 22 and step.pick_node == 21 and step.reason is None
    assert result.errors[1] < result.errors[0] - 5.0


@pytest.mark.slow
def test_a_view_whose_pulls_are_all_refused_is_planned_again_with_no_part_blocked(cache):
    # about 30 s on 2 loaded cores: tuning seed 11's short sleeve top, three steps
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    # the short sleeve top's default (FLATTEN_BY_CATEGORY)
    config = FlattenConfig(max_steps=3)
    with make_scene("short-sleeve-top", seed=11, state="displaced", cache=cache) as scene:
        result = run_flatten_episode(scene, config, rng=12)
    # without the replan the episode stops before step 2 at 23.5 px: every pull of the blocked
    # plan is predicted to gain under 1 px (the largest errors lie near the first two steps'
    # targets); planned with no block, node 38's pull is predicted to gain 2.1 px
    assert len(result.steps) == 3 and all(step.reason is None for step in result.steps)
    assert result.errors[2] == pytest.approx(23.49, abs=0.01)
    assert result.steps[2].pick_node == 38
    assert result.errors[3] < result.errors[2] - 5.0
    assert result.stopped is None
