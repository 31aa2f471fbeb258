"""Garments as photographed: any rotation, back side up, real states, towels; their plans."""

import cv2
import networkx as nx
import numpy as np
import pytest
from shapely import Point

from graphcloth.frame_evaluation import _plan_right
from graphcloth.framed_fold import plan_in_frame, with_mirrored_leaves
from graphcloth.garments.states import LYING_CATEGORIES, STATES, sample_lying_garment
from graphcloth.garments.towel import TOWEL_KEYPOINTS, sample_towel_shape
from graphcloth.graphs import skeleton_graph
from graphcloth.masks import fill_holes
from planners.task import PlanError
from planners.task.fold_bottoms import legs_fold_plan, with_leg_corners
from planners.task.fold_towel import towel_fold_plan


def _upright_x(lying, name):
    ux, uy = lying.up
    return float(np.array([-uy, ux]) @ lying.garment.keypoints[name])


def test_samples_are_seeded_and_keep_their_mirror_as_worn():
    a = sample_lying_garment("short-sleeve-top", rng=4)
    b = sample_lying_garment("short-sleeve-top", rng=4)
    np.testing.assert_array_equal(a.garment.mask, b.garment.mask)
    for mirrored in (False, True):
        lying = sample_lying_garment("short-sleeve-top", rng=9, mirrored=mirrored)
        assert lying.mirrored is mirrored
        left, right = _upright_x(lying, "sleeve_end_left"), _upright_x(lying, "sleeve_end_right")
        # Turned upright, the left sleeve is on the image's left unless back side up.
        assert (left < right) is (not mirrored)
        np.testing.assert_allclose(np.linalg.norm(lying.up), 1.0)


def test_rotations_cover_the_whole_turn():
    angles = [
        np.rad2deg(np.arctan2(*sample_lying_garment("vest", rng=s).up)) % 360 for s in range(40)
    ]
    assert min(angles) < 60 and max(angles) > 300


def test_states_change_the_mask_as_described():
    def area_m2(garment):
        return garment.mask.sum() / garment.pixels_per_metre**2

    flat = sample_lying_garment("trousers", rng=2, state="flat").garment
    under = sample_lying_garment("trousers", rng=2, state="corner_under").garment
    assert area_m2(under) < 0.98 * area_m2(flat)
    flat = flat.mask
    ragged = sample_lying_garment("trousers", rng=2, state="ragged_outline").garment.mask
    iou = (ragged & flat).sum() / (ragged | flat).sum()
    assert 0.8 < iou < 1.0


def test_towels_are_rectangles_with_their_corners_named():
    shape = sample_towel_shape(rng=0)
    assert tuple(shape.keypoints) == TOWEL_KEYPOINTS
    width, height = np.ptp(shape.outline, axis=0)
    assert width <= height
    assert "towel" in LYING_CATEGORIES


def test_bad_states_and_categories():
    with pytest.raises(ValueError, match="unknown state"):
        sample_lying_garment("towel", rng=0, state="crumpled")
    with pytest.raises(ValueError, match="unknown category"):
        sample_lying_garment("tablecloth", rng=0)
    with pytest.raises(ValueError, match="no sleeve"):
        sample_lying_garment("trousers", rng=0, state="sleeve_under")
    with pytest.raises(ValueError, match="no hood state"):
        sample_lying_garment("trousers", rng=0, state="hood")
    assert {"flat", "corner_under", "sleeve_under", "drape", "ragged_outline"} < set(STATES)


def test_a_sleeve_folded_under_shortens_it():
    def reach(lying):
        # How far the farther sleeve end sticks out from the garment's centre line.
        ux, uy = lying.up
        across = np.array([-uy, ux])
        keypoints = lying.garment.keypoints
        middle = 0.5 * (keypoints["neck_left"] + keypoints["neck_right"])
        ends = [abs((keypoints[f"sleeve_end_{s}"] - middle) @ across) for s in ("left", "right")]
        return np.array(ends) / lying.garment.pixels_per_metre

    flat = reach(sample_lying_garment("long-sleeve-top", rng=8, state="flat"))
    under = reach(sample_lying_garment("long-sleeve-top", rng=8, state="sleeve_under"))
    assert under.min() < flat.min() - 0.05  # metres


def test_towel_plan_folds_corners_onto_corners_in_half_twice():
    for seed in range(200_000, 200_006):
        lying = sample_lying_garment("towel", rng=seed, mirrored=False)
        skeleton = skeleton_graph(lying.garment.mask)
        plan = towel_fold_plan(skeleton, up=tuple(lying.up))
        assert len(plan) == 3 and plan.category == "towel"
        limit = 0.2 * np.sqrt(lying.garment.mask.sum())
        keypoints = lying.garment.keypoints
        expected = [
            ("corner_bottom_left", "corner_top_left"),
            ("corner_bottom_right", "corner_top_right"),
            ("corner_top_right", "corner_top_left"),
        ]
        for step, (pick, place) in zip(plan.steps, expected, strict=True):
            assert np.linalg.norm(np.asarray(step.pick.xy) - keypoints[pick]) < limit
            assert np.linalg.norm(np.asarray(step.place.xy) - keypoints[place]) < limit


@pytest.mark.parametrize(
    ("state", "seed"),
    [
        # A cut taking most of the short side: the hull's fifth corner is too shallow to see.
        ("corner_under", 200_128),
        ("corner_under", 200_184),
        # A draped towel's rectangle skewed against it: a true corner is a chord's end.
        ("drape", 200_124),
    ],
)
def test_towel_corners_are_found_where_the_rectangle_misleads(state, seed):
    lying = sample_lying_garment("towel", rng=seed, state=state)
    planned = plan_in_frame(lying.garment.mask, "towel", tuple(lying.up))
    garment = lying.garment
    assert _plan_right(planned.plan, garment.keypoints, "towel", float(garment.mask.sum()))


@pytest.mark.parametrize("seed", [200_128, 200_130])
def test_a_thin_sleeve_is_kept_in_one_skeleton_with_the_body(seed):
    # The default smoothing breaks these cuffs, a few pixels wide, off the garment (200128)
    # or off its skeleton (200130, a stray node).
    lying = sample_lying_garment("long-sleeve-top", rng=seed, state="sleeve_under")
    garment = lying.garment
    planned = plan_in_frame(garment.mask, "long-sleeve-top", tuple(lying.up))
    assert nx.is_connected(planned.skeleton)
    assert _plan_right(
        planned.plan, garment.keypoints, "long-sleeve-top", float(garment.mask.sum())
    )


def test_leg_folds_carry_the_outer_corner_over_the_centre_line():
    for seed in range(200_000, 200_008):
        lying = sample_lying_garment("shorts", rng=seed, mirrored=False)
        up = tuple(lying.up)
        skeleton = with_leg_corners(skeleton_graph(lying.garment.mask), lying.garment.mask, up=up)
        first = legs_fold_plan(skeleton, "shorts", up=up).steps[0]
        keypoints = lying.garment.keypoints
        pick = np.asarray(first.pick.xy)
        place = np.asarray(first.place.xy)
        outer = np.linalg.norm(pick - keypoints["leg_outer_left"])
        assert outer < np.linalg.norm(pick - keypoints["leg_inner_left"]), seed
        assert np.linalg.norm(place - keypoints["leg_outer_right"]) < np.linalg.norm(
            place - keypoints["leg_inner_right"]
        ), seed


def test_leg_corners_are_added_where_pruning_left_one_leaf():
    grown = 0
    for seed in range(2000, 2010):
        lying = sample_lying_garment("trousers", rng=seed)
        mask = lying.garment.mask
        skeleton = skeleton_graph(mask, inner_spacing=0.25 * np.sqrt(mask.sum()))
        before = skeleton.number_of_nodes()
        added = with_leg_corners(skeleton, mask, up=tuple(lying.up))
        assert skeleton.number_of_nodes() == before  # the input is left alone
        for node in range(before, added.number_of_nodes()):
            grown += 1
            assert added.nodes[node]["kind"] == "leaf" and added.degree[node] == 1
            assert mask[int(added.nodes[node]["pos"][1]), int(added.nodes[node]["pos"][0])]
        assert len(plan_in_frame(mask, "trousers", tuple(lying.up)).plan) == 2
    # Narrow trouser cuffs often keep one leaf each after pruning.
    assert grown >= 3


def test_a_leg_the_skeleton_missed_gets_its_end_back():
    # Tuning seeds 200053 and 200059: one leg swung in against the other leaves a slit too
    # thin for the skeleton to keep that leg's branch.
    for seed in (200_053, 200_059):
        lying = sample_lying_garment("trousers", rng=seed, state="leg_swing")
        garment = lying.garment
        up = tuple(lying.up)
        planned = plan_in_frame(garment.mask, "trousers", up)
        assert _plan_right(planned.plan, garment.keypoints, "trousers", garment.mask.sum())
        skeleton = skeleton_graph(garment.mask, inner_spacing=0.25 * np.sqrt(garment.mask.sum()))
        with pytest.raises(PlanError, match="a leaf at each leg's opening"):
            legs_fold_plan(with_leg_corners(skeleton, garment.mask, up=up), "trousers", up=up)


def test_plans_refuse_graphs_they_cannot_fold():
    lying = sample_lying_garment("towel", rng=1)
    skeleton = skeleton_graph(lying.garment.mask)
    with pytest.raises(PlanError, match="non-zero"):
        towel_fold_plan(skeleton, up=(0.0, 0.0))
    tiny = skeleton.subgraph([0, *skeleton.neighbors(0)]).copy()
    tiny.graph.update(skeleton.graph)
    with pytest.raises(PlanError, match="four corner leaves"):
        towel_fold_plan(tiny)


def _components(mask):
    return cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)[0] - 1


@pytest.mark.parametrize(
    ("category", "state"),
    [
        ("long-sleeve-top", "sleeve_under"),
        ("short-sleeve-top", "sleeve_under"),
        ("long-sleeve-top", "corner_under"),
        ("towel", "corner_under"),
    ],
)
def test_a_folded_flap_leaves_one_garment_with_its_keypoints_on_it(category, state):
    for seed in range(400_000, 400_012):
        garment = sample_lying_garment(category, rng=seed, state=state).garment
        mask = garment.mask
        # The visible garment is the rest and the flap under it: one region, no notch cut
        # where the flap overlaps the body, no hole, and a skeleton can be made of it.
        assert _components(mask) == 1, seed
        assert np.array_equal(fill_holes(mask), mask), seed
        skeleton_graph(mask)
        inside = cv2.distanceTransform((~mask).view(np.uint8), cv2.DIST_L2, 3)
        for name, (x, y) in garment.keypoints.items():
            assert inside[int(round(y)), int(round(x))] <= 1.5, (seed, name)


def test_a_folded_corner_is_cut_off_and_its_keypoint_moves_to_the_folds_edge():
    from shapely import Polygon

    from graphcloth.garments.states import _corner_under

    shape = sample_towel_shape(rng=3)
    outline = shape.outline
    folded = _corner_under(outline, shape, np.random.default_rng(0))
    before, after = Polygon(outline), Polygon(folded.outline)
    # The flap lies under the towel: the visible area loses the flap, nothing is added
    # outside the towel, and the outline keeps its orientation.
    assert after.area == pytest.approx(before.area - folded.flap.area, rel=1e-6)
    assert before.buffer(1e-9).contains(after)
    assert after.exterior.is_ccw == before.exterior.is_ccw
    moved = [n for n, xy in shape.keypoints.items() if not np.allclose(folded.keypoint(xy), xy)]
    assert len(moved) == 1
    # The folded corner's keypoint is the middle of the fold's edge: on the new outline,
    # 8-20 % of the towel's size in from the corner.
    middle = folded.keypoint(shape.keypoints[moved[0]])
    assert after.exterior.distance(Point(middle)) < 1e-9
    depth = np.linalg.norm(middle - shape.keypoints[moved[0]]) / np.sqrt(before.area)
    assert 0.05 < depth < 0.3


@pytest.mark.parametrize("category", ["short-sleeve-top", "long-sleeve-top", "shorts", "towel"])
def test_a_corner_folded_under_is_picked_at_its_fold_and_said(category):
    right, said = [], []
    for state in ("flat", "corner_under"):
        for seed in range(400_000, 400_012):
            lying = sample_lying_garment(category, rng=seed, state=state)
            garment = lying.garment
            folded = plan_in_frame(garment.mask, category, tuple(lying.up))
            area = float(garment.mask.sum())
            right.append(_plan_right(folded.plan, garment.keypoints, category, area))
            said.append((state, bool(folded.doubts)))
            for doubt in folded.doubts:
                assert "folded under" in doubt
    # Pruning leaves no leaf on a folded corner's stub; the leaf put at the fold's edge is
    # picked, and the plan says a part looks folded under (never on a flat garment here).
    assert np.mean(right) >= 23 / 24
    assert not any(doubt for state, doubt in said if state == "flat")
    assert sum(doubt for state, doubt in said if state == "corner_under") >= 4


def test_mirrored_leaves_fill_in_a_missing_sleeve_and_leave_the_input_alone():
    lying = sample_lying_garment("long-sleeve-top", rng=400_001, state="sleeve_under")
    mask = lying.garment.mask
    skeleton = skeleton_graph(mask)
    before = skeleton.number_of_nodes()
    graph, added = with_mirrored_leaves(skeleton, mask, up=tuple(lying.up))
    assert skeleton.number_of_nodes() == before
    assert added and graph.number_of_nodes() == before + len(added)
    for node in added:
        x, y = graph.nodes[node]["pos"]
        assert graph.nodes[node]["kind"] == "leaf" and graph.degree[node] == 1
        assert mask[int(y), int(x)]
    with pytest.raises(ValueError, match="missing"):
        with_mirrored_leaves(skeleton, mask, up=tuple(lying.up), missing=0.0)


def test_the_plan_from_an_image_says_a_part_lies_folded_under():
    from graphcloth.planning import fold_plan_from_image

    said = []
    for seed in range(400_000, 400_006):
        mask = sample_lying_garment("trousers", rng=seed, state="corner_under").garment.mask
        result = fold_plan_from_image(mask)
        said.append(any(d.startswith("plan: a part looks folded under") for d in result.doubts))
        assert result.to_json()["doubts"] == list(result.doubts)
    flat = sample_lying_garment("trousers", rng=400_000).garment.mask
    assert any(said) and not fold_plan_from_image(flat).doubts
