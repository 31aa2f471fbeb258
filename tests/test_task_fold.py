"""Fold plans on synthetic garments: step counts, picks at the right keypoints, bad graphs."""

import networkx as nx
import numpy as np
import pytest

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.graphs import leaves, skeleton_graph
from graphcloth.planning import fold_plan_from_image
from planners.task import FOLD_STEPS, PlanError, fold_plan, leaf_parent

SEEDS = range(40)
# Which keypoint each pick role of the reference plans must hit.
KEYPOINT_OF_ROLE = {
    "sleeve_left": "sleeve_end_left",
    "sleeve_right": "sleeve_end_right",
    "hem_left": "hem_left",
    "hem_right": "hem_right",
    "bottom_left": "leg_end_left",
    "bottom_right": "leg_end_right",
}


@pytest.mark.parametrize(
    ("category", "n_steps"), [("short-sleeve-top", 4), ("long-sleeve-top", 3), ("trousers", 2)]
)
def test_reference_plans_have_their_step_counts_and_pick_the_right_leaves(category, n_steps):
    for seed in SEEDS:
        garment = sample_garment(category, rng=seed)
        result = fold_plan_from_image(garment.mask, category=category)
        plan, skeleton = result.plan, result.skeleton
        assert len(plan) == n_steps, f"seed {seed}"
        tips = leaves(skeleton)
        for (role, _), step in zip(FOLD_STEPS[category], plan.steps, strict=True):
            keypoint = garment.keypoints[KEYPOINT_OF_ROLE[role]]
            distance = {
                n: np.linalg.norm(np.asarray(skeleton.nodes[n]["pos"]) - keypoint) for n in tips
            }
            nearest = min(distance, key=distance.get)
            # The two corners of one wide cuff fork are equally near its midpoint.
            same_fork = leaf_parent(skeleton, step.pick.node) == leaf_parent(skeleton, nearest)
            assert step.pick.node == nearest or same_fork, f"seed {seed}: {role}"
            assert distance[step.pick.node] < 0.25 * np.sqrt(garment.mask.sum())


def test_steps_fold_leaves_onto_their_parents_and_legs_onto_each_other():
    garment = sample_garment("short-sleeve-top", rng=0)
    skeleton = skeleton_graph(garment.mask)
    plan = fold_plan(skeleton, category="short-sleeve-top")
    for step in plan.steps:
        assert skeleton.nodes[step.pick.node]["kind"] == "leaf"
        assert step.place.node == leaf_parent(skeleton, step.pick.node)
        assert step.pick.xy == skeleton.nodes[step.pick.node]["pos"]
    trousers = fold_plan_from_image(
        sample_garment("trousers", rng=1).mask, category="trousers"
    ).plan
    first, second = trousers.steps
    assert first.pick.xy[0] < first.place.xy[0], "the left leg goes onto the right leg"
    assert second.pick.node == first.place.node
    assert second.place.xy[1] < second.pick.xy[1], "then the legs fold up to the waist"


def test_sleeves_come_before_the_body():
    plan = fold_plan_from_image(
        sample_garment("long-sleeve-top", rng=3).mask, category="long-sleeve-top"
    ).plan
    xs = [step.pick.xy[0] for step in plan.steps]
    assert xs[0] == min(xs) and xs[1] == max(xs)


@pytest.mark.parametrize("category", [c for c in CATEGORIES])
def test_every_category_gets_a_plan_of_leaves(category):
    for seed in range(5):
        result = fold_plan_from_image(sample_garment(category, rng=seed).mask, category=category)
        assert len(result.plan) == len(FOLD_STEPS[category])
        for step in result.plan.steps:
            assert result.skeleton.nodes[step.pick.node]["kind"] == "leaf"
            assert step.place.node != step.pick.node


def test_generic_plan_without_category():
    skeleton = skeleton_graph(sample_garment("vest", rng=1).mask)
    plan = fold_plan(skeleton)
    assert plan.category is None and len(plan) >= 1
    assert all(step.place.node == leaf_parent(skeleton, step.pick.node) for step in plan.steps)


def test_plan_follows_the_up_direction():
    garment = sample_garment("short-sleeve-top", rng=5)
    rotated = np.ascontiguousarray(np.rot90(garment.mask, k=-1))  # top now points right
    skeleton = skeleton_graph(rotated)
    plan = fold_plan(skeleton, category="short-sleeve-top", up=(1.0, 0.0))
    height = garment.mask.shape[0]
    for (role, _), step in zip(FOLD_STEPS["short-sleeve-top"], plan.steps, strict=True):
        x, y = garment.keypoints[KEYPOINT_OF_ROLE[role]]
        expected = np.array([height - 1 - y, x])  # where rot90(k=-1) moved the keypoint
        assert np.linalg.norm(np.asarray(step.pick.xy) - expected) < 0.25 * np.sqrt(rotated.sum())


def test_graphs_without_usable_leaves_are_refused():
    ring = nx.cycle_graph(6)
    for n in ring.nodes:
        ring.nodes[n].update(pos=(float(n), 0.0), kind="inner")
    ring.graph["image_size"] = (10, 10)
    with pytest.raises(PlanError, match="no leaf"):
        fold_plan(ring)
    line = nx.path_graph(2)
    for n in line.nodes:
        line.nodes[n].update(pos=(float(10 * n), 5.0), kind="leaf")
    line.graph["image_size"] = (20, 10)
    with pytest.raises(PlanError, match="short-sleeve-top fold plan needs"):
        fold_plan(line, category="short-sleeve-top")
    with pytest.raises(PlanError, match="no fold plan for category"):
        fold_plan(line, category="cape")
    with pytest.raises(ValueError, match="up must be a non-zero direction"):
        fold_plan(line, up=(0.0, 0.0))


def test_a_long_sleeve_hanging_lowest_is_still_a_sleeve():
    # 27.148 + 1.0 * (61.008 - 27.148) rounds below 61.008: a sleeve zone of "the whole
    # height" computed so left the lowest leaf out, and the hem corner beside a long sleeve
    # hanging down was picked as that sleeve.
    assert 27.148 + 1.0 * (61.008 - 27.148) < 61.008
    positions = [(50.0, 40.0), (10.0, 40.0), (45.0, 27.148), (55.0, 30.0)]
    positions += [(30.0, 60.0), (70.0, 60.0), (95.0, 61.008)]
    star = nx.star_graph(len(positions) - 1)
    for n, pos in enumerate(positions):
        star.nodes[n].update(pos=pos, kind="junction" if n == 0 else "leaf")
    for a, b in star.edges:
        star.edges[a, b]["length"] = float(np.hypot(*np.subtract(positions[a], positions[b])))
    star.graph["image_size"] = (100, 70)
    plan = fold_plan(star, category="long-sleeve-top")
    assert [step.pick.node for step in plan.steps] == [1, 6, 4]
