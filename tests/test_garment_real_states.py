"""Real garment states: sleeves folded over, cap sleeves, collars, hoods, waistbands, belts and
asymmetric drape (graphcloth.garments.real_states), and the plans made on them."""

import cv2
import numpy as np
import pytest
from shapely import Polygon

from graphcloth.frame_evaluation import _plan_right
from graphcloth.framed_fold import plan_in_frame
from graphcloth.garments.real_states import (
    SHAPE_STATE_CATEGORIES,
    SHAPE_STATES,
    apply_shape_state,
)
from graphcloth.garments.shape import sample_shape
from graphcloth.garments.states import STATES, sample_lying_garment, state_applies
from graphcloth.graphs import skeleton_graph
from graphcloth.masks import fill_holes


def _shape(category, state, seed):
    rng = np.random.default_rng(seed)
    return sample_shape(category, rng=rng), rng


def _height_above_neck(shape):
    neck = min(shape.keypoints["neck_left"][1], shape.keypoints["neck_right"][1])
    return neck - shape.outline[:, 1].min()  # metres above the neck points (y down)


@pytest.mark.parametrize("state", SHAPE_STATES)
def test_every_shape_state_is_one_simple_garment_with_its_keypoints_on_it(state):
    for category in SHAPE_STATE_CATEGORIES[state]:
        for seed in range(300_000, 300_004):
            plain, rng = _shape(category, state, seed)
            shape = apply_shape_state(plain, state, rng)
            polygon = Polygon(shape.outline)
            assert polygon.is_valid, (category, seed)
            # Same orientation as the generator's, bounding box centred, every keypoint kept
            # and an outline vertex.
            assert polygon.exterior.is_ccw == Polygon(plain.outline).exterior.is_ccw
            centre = 0.5 * (shape.outline.min(axis=0) + shape.outline.max(axis=0))
            np.testing.assert_allclose(centre, 0.0, atol=1e-12)
            assert set(shape.keypoints) == set(plain.keypoints)
            for xy in shape.keypoints.values():
                assert np.min(np.linalg.norm(shape.outline - xy, axis=1)) < 1e-12
            lying = sample_lying_garment(category, rng=seed, state=state)
            mask = lying.garment.mask
            count = cv2.connectedComponents(mask.astype(np.uint8), connectivity=8)[0] - 1
            assert count == 1 and np.array_equal(fill_holes(mask), mask), (category, seed)
            skeleton_graph(mask)


def test_shape_states_change_the_garment_as_described():
    plain, rng = _shape("long-sleeve-top", "hood", 1)
    hood = apply_shape_state(plain, "hood", rng)
    # A hood lying flat stands 22-32 cm above the neck (less the 2 cm it overlaps).
    assert 0.18 < _height_above_neck(hood) - _height_above_neck(plain) < 0.33
    plain, rng = _shape("short-sleeve-top", "collar", 1)
    collar = apply_shape_state(plain, "collar", rng)
    assert 0.005 < _height_above_neck(collar) - _height_above_neck(plain) < 0.06
    plain, rng = _shape("short-sleeve-top", "short_sleeves", 1)
    short = apply_shape_state(plain, "short_sleeves", rng)
    assert 0.03 <= short.params["sleeve_length"] <= 0.08 < plain.params["sleeve_length"]
    plain, rng = _shape("trousers", "belt", 1)
    belt = apply_shape_state(plain, "belt", rng)
    band = apply_shape_state(plain, "waistband", np.random.default_rng(1).spawn(1)[0])
    # The belt's free end hangs out beyond the waistband at one side.
    assert np.ptp(belt.outline[:, 0]) > np.ptp(plain.outline[:, 0]) + 0.05
    assert Polygon(band.outline).area > Polygon(plain.outline).area
    # The waist corners are the band's top corners: at the top, 1-3 cm out on each side.
    for shape in (belt, band):
        assert shape.keypoints["waist_left"][1] - shape.outline[:, 1].min() < 1e-3
        width = np.linalg.norm(shape.keypoints["waist_right"] - shape.keypoints["waist_left"])
        plain_width = np.linalg.norm(plain.keypoints["waist_right"] - plain.keypoints["waist_left"])
        assert 0.02 - 1e-3 < width - plain_width < 0.06 + 1e-3


def test_a_swung_limb_moves_only_its_own_keypoints():
    for category, state, moving in (
        ("long-sleeve-top", "sleeve_swing", ("sleeve_end",)),
        ("trousers", "leg_swing", ("leg_end", "leg_outer", "leg_inner")),
    ):
        plain, rng = _shape(category, state, 5)
        swung = apply_shape_state(plain, state, rng)
        # Compared in the un-centred frame: the body's keypoints pin the offset.
        anchor = "neck_left" if "neck_left" in plain.keypoints else "waist_left"
        shift = plain.keypoints[anchor] - swung.keypoints[anchor]
        moved = {
            name
            for name, xy in swung.keypoints.items()
            if np.linalg.norm(xy + shift - plain.keypoints[name]) > 0.01
        }
        assert moved, state
        assert all(name.startswith(moving) for name in moved), moved
        assert len({name.rsplit("_", 1)[1] for name in moved}) == 1  # one side only


def test_a_sleeve_folded_over_has_the_under_silhouette_and_shows_its_crease():
    for seed in range(300_000, 300_004):
        under = sample_lying_garment("long-sleeve-top", rng=seed, state="sleeve_under").garment
        over = sample_lying_garment("long-sleeve-top", rng=seed, state="sleeve_over").garment
        # The same fold seen from above: the same outline, keypoints at the fold's edge, and
        # the flap lying on the body drawn darker, its crease showing.
        np.testing.assert_array_equal(under.mask, over.mask)
        for name in under.keypoints:
            np.testing.assert_allclose(under.keypoints[name], over.keypoints[name])
        inside = cv2.erode(over.mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
        brightness = [g.image.astype(float).sum(axis=2) for g in (over, under)]
        darker = brightness[0] < 0.95 * brightness[1]
        assert (darker & inside).sum() > 20, seed


def test_states_apply_to_the_categories_that_have_the_part():
    assert state_applies("trousers", "belt") and not state_applies("towel", "belt")
    assert state_applies("short-sleeve-top", "hood") and not state_applies("vest", "hood")
    assert all(state_applies("towel", s) for s in ("flat", "drape", "corner_under"))
    assert set(SHAPE_STATES) <= set(STATES) and "sleeve_over" in STATES


def test_cap_sleeves_are_picked_not_the_hem_corners_beside_them():
    right = []
    for seed in range(300_000, 300_012):
        lying = sample_lying_garment("short-sleeve-top", rng=seed, state="short_sleeves")
        garment = lying.garment
        plan = plan_in_frame(garment.mask, "short-sleeve-top", tuple(lying.up)).plan
        right.append(_plan_right(plan, garment.keypoints, "short-sleeve-top", garment.mask.sum()))
        # A hem flared or draped wider than cap sleeves is still picked as the hem: the
        # sleeves are looked for in the top 60 % of the garment only.
        sleeves = [np.asarray(step.pick.xy) for step in plan.steps[:2]]
        hems = [garment.keypoints[f"hem_{side}"] for side in ("left", "right")]
        limit = 0.2 * np.sqrt(garment.mask.sum())
        assert all(np.linalg.norm(hem - pick) >= limit for hem in hems for pick in sleeves), seed
    assert np.mean(right) >= 11 / 12


@pytest.mark.parametrize(
    ("category", "state"),
    [
        ("short-sleeve-top", "hood"),
        ("long-sleeve-top", "collar"),
        ("trousers", "belt"),
        ("shorts", "waistband"),
        ("shorts", "leg_swing"),
        ("short-sleeve-top", "sleeve_swing"),
        ("long-sleeve-top", "sleeve_over"),
    ],
)
def test_plans_in_the_true_frame_pick_the_keypoints_in_real_states(category, state):
    right = []
    for seed in range(300_000, 300_010):
        lying = sample_lying_garment(category, rng=seed, state=state)
        garment = lying.garment
        plan = plan_in_frame(garment.mask, category, tuple(lying.up)).plan
        right.append(_plan_right(plan, garment.keypoints, category, garment.mask.sum()))
    assert np.mean(right) >= 0.9, right


def test_shape_states_refuse_unknown_states_and_categories_without_the_part():
    towel_like, rng = _shape("vest", "hood", 0)
    with pytest.raises(ValueError, match="no hood state"):
        apply_shape_state(towel_like, "hood", rng)
    with pytest.raises(ValueError, match="unknown shape state"):
        apply_shape_state(towel_like, "sleeve_under", rng)
    # A seed works as well as a Generator, and the same seed gives the same shape.
    trousers, _ = _shape("trousers", "belt", 0)
    a, b = (apply_shape_state(trousers, "belt", 11) for _ in range(2))
    np.testing.assert_array_equal(a.outline, b.outline)
