"""Orientation from the mask: any rotation, back side up, with the category found with it."""

import numpy as np
import pytest

from graphcloth import orientation
from graphcloth.garments.states import sample_lying_garment
from graphcloth.masks import MaskError
from graphcloth.orientation import (
    Orientation,
    canonical_view,
    estimate_frame,
    symmetry_axes,
    up_vector,
)
from graphcloth.shape_cues import neck_depth, shoulder_spread

# Seeds far from the classifier's training stream and from the evaluation's (100000...).
SEEDS = range(300_000, 300_008)


def _error_deg(estimated, true) -> float:
    return float(np.rad2deg(np.arccos(np.clip(np.dot(estimated, true), -1.0, 1.0))))


def test_up_vector_turns_clockwise_on_screen():
    np.testing.assert_allclose(up_vector(0.0), [0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(up_vector(90.0), [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(up_vector(180.0), [0.0, 1.0], atol=1e-12)


def test_canonical_views_agree_whatever_the_rotation():
    views = []
    for mirrored in (False, True):
        lying = sample_lying_garment("long-sleeve-top", rng=7, mirrored=mirrored)
        views.append(canonical_view(lying.garment.mask, lying.up))
    upright, mirror = views
    assert upright.shape == (32, 32) and 0.0 <= upright.min() and upright.max() <= 1.0
    # Back side up is the mirror image once upright; the same seed gives the same shape.
    overlap = (
        np.minimum(upright, mirror[:, ::-1]).sum() / np.maximum(upright, mirror[:, ::-1]).sum()
    )
    assert overlap > 0.85
    # Turning up the other way turns the view by a half turn.
    lying = sample_lying_garment("long-sleeve-top", rng=7, mirrored=False)
    upside_down = canonical_view(lying.garment.mask, -lying.up)[::-1, ::-1]
    overlap = np.minimum(upright, upside_down).sum() / np.maximum(upright, upside_down).sum()
    assert overlap > 0.9


def test_a_symmetry_axis_is_the_up_axis():
    lying = sample_lying_garment("trousers", rng=11)
    axes = symmetry_axes(lying.garment.mask)
    true = np.rad2deg(np.arctan2(lying.up[0], -lying.up[1])) % 180.0
    gaps = [min(abs(a - true), 180.0 - abs(a - true)) for a in axes]
    assert min(gaps) < 5.0


@pytest.mark.parametrize("category", ["short-sleeve-top", "trousers", "towel", "vest"])
def test_up_and_category_are_found_at_any_rotation_and_either_side_up(category):
    errors, found = [], []
    for seed in SEEDS:
        lying = sample_lying_garment(category, rng=seed, mirrored=bool(seed % 2))
        frame = estimate_frame(lying.garment.mask)
        assert isinstance(frame.orientation, Orientation)
        error = _error_deg(frame.orientation.up, lying.up)
        errors.append(min(error, 180.0 - error) if category == "towel" else error)
        found.append(frame.category.category == category)
        assert frame.orientation.mirrored is None and frame.orientation.mirror_confidence == 0.5
        assert 0.0 <= frame.orientation.confidence <= 1.0
    assert np.median(errors) < 5.0
    assert np.mean(np.array(errors) < 20.0) >= 7 / 8
    assert np.mean(found) >= 7 / 8


def test_the_category_says_when_it_is_unsure():
    mask = sample_lying_garment("shorts", rng=3).garment.mask
    assert not estimate_frame(mask).category.doubtful
    assert estimate_frame(mask, min_confidence=1.01).category.doubtful


def test_bad_masks_are_refused():
    with pytest.raises(MaskError, match="no garment pixel"):
        estimate_frame(np.zeros((40, 40), bool))


def test_the_frame_goes_into_plan_json():
    import json

    frame = estimate_frame(sample_lying_garment("towel", rng=2).garment.mask)
    document = json.loads(json.dumps(frame.to_json()))
    assert document["category"] == frame.category.category
    assert document["mirrored"] is None and "as worn" in document["left_right"]
    np.testing.assert_allclose(document["up"], frame.orientation.up)


def test_a_neckline_is_deep_and_a_waist_or_towel_side_is_not():
    for seed in range(300_000, 300_006):
        top = sample_lying_garment("short-sleeve-top", rng=seed, state="short_sleeves")
        assert neck_depth(top.garment.mask, top.up) >= orientation._NECK_DEPTH, seed
        for category in ("skirt", "towel"):
            lying = sample_lying_garment(category, rng=seed)
            for up in (lying.up, -lying.up):
                assert neck_depth(lying.garment.mask, up) < orientation._NECK_DEPTH, seed


def test_a_cap_sleeved_top_taken_for_a_skirt_is_told_by_its_neckline(monkeypatch):
    # Tuning seed 200024: sleeves so short that the classifier alone says skirt.
    lying = sample_lying_garment("short-sleeve-top", rng=200_024, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-top"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_NECK_DEPTH", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "skirt"


def test_a_cap_sleeved_top_the_classifier_gives_little_neck_is_still_told_by_it(monkeypatch):
    # Tuning seed 200221: the classifier gives the necked categories 0.006 together and says
    # towel; its neckline is 0.067 deep.
    lying = sample_lying_garment("short-sleeve-top", rng=200_221, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-top"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_NECKED_PROBABILITY", 0.01)
    assert estimate_frame(lying.garment.mask).category.category == "towel"


def test_a_cap_sleeved_top_upside_down_is_turned_half_round(monkeypatch):
    # Tuning seed 220165: the classifier says towel, upside down (173 degrees off), with no
    # neckline at either end; turned half round it gives the necked categories 0.031.
    lying = sample_lying_garment("short-sleeve-top", rng=220_165, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-top"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_FLIPPED_NECKED_PROBABILITY", 0.05)
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "towel"
    assert _error_deg(frame.orientation.up, lying.up) > 170.0


def test_a_draped_towel_the_classifier_sees_a_little_top_in_stays_a_towel(monkeypatch):
    # Tuning seed 220010: turned half round the classifier gives the necked categories 0.018,
    # but that end bulges out a little (neckline -0.001).
    mask = sample_lying_garment("towel", rng=220_010, state="drape").garment.mask
    assert estimate_frame(mask).category.category == "towel"
    monkeypatch.setattr(orientation, "_FLIPPED_NECK_DEPTH", -0.005)
    assert estimate_frame(mask).category.category != "towel"


def test_a_cap_sleeved_top_taken_for_a_vest_is_told_by_its_shoulders(monkeypatch):
    # Tuning seed 200078: the classifier says vest; the shoulders spread 1.11 times the chest.
    lying = sample_lying_garment("short-sleeve-top", rng=200_078, state="short_sleeves")
    assert estimate_frame(lying.garment.mask).category.category == "short-sleeve-top"
    monkeypatch.setattr(orientation, "_SLEEVED_COUNTERPART", {"vest-dress": "short-sleeve-dress"})
    assert estimate_frame(lying.garment.mask).category.category == "vest"


def test_a_vest_is_left_a_vest_by_the_cap_sleeve_rules():
    for state in ("flat", "corner_under", "drape"):
        for seed in SEEDS:
            lying = sample_lying_garment("vest", rng=seed, state=state)
            frame = estimate_frame(lying.garment.mask)
            assert frame.category.category == "vest", (state, seed)
            spread = shoulder_spread(lying.garment.mask, frame.orientation.up)
            assert spread < orientation._SHOULDER_SPREAD, (state, seed)


def test_a_collared_top_taken_for_a_skirt_is_told_by_its_collar(monkeypatch):
    # Tuning seed 200045: a wide top with short sleeves whose collar fills the neckline; the
    # classifier alone says skirt, upside down.
    lying = sample_lying_garment("short-sleeve-top", rng=200_045, state="collar")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-top"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_COLLAR_RISE", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "skirt"


def test_a_skirts_waist_and_hem_do_not_rise_like_a_collar():
    for state in ("flat", "corner_under", "waistband", "belt", "drape"):
        for seed in SEEDS:
            lying = sample_lying_garment("skirt", rng=seed, state=state)
            for up in (lying.up, -lying.up):
                depth = neck_depth(lying.garment.mask, up)
                assert depth > -orientation._COLLAR_RISE, (state, seed)


def test_a_belted_skirt_taken_for_a_towel_is_told_by_its_strap(monkeypatch):
    # Tuning seed 200012: a short wide skirt whose belt end the 32-pixel view loses, so that
    # the classifier alone says towel.
    lying = sample_lying_garment("skirt", rng=200_012, state="belt")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "skirt"
    assert set(frame.category.probabilities) >= {"skirt", "towel"}
    assert frame.category.probabilities["towel"] == 0.0
    assert _error_deg(frame.orientation.up, lying.up) < 20.0
    monkeypatch.setattr(orientation, "_STRAP_SHARE", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "towel"


def test_a_cap_sleeved_dress_taken_for_a_vest_dress_is_told_by_its_sleeved_share(monkeypatch):
    # Tuning seed 200000: sleeves 3-8 cm long, which the classifier alone calls a vest-dress
    # while still giving a short sleeve dress about a third of the probability.
    lying = sample_lying_garment("short-sleeve-dress", rng=200_000, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-dress"
    assert frame.category.probabilities["vest-dress"] == 0.0
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_SLEEVED_PROBABILITY", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "vest-dress"


def test_a_cap_sleeved_dress_with_a_small_sleeved_share_is_told_too(monkeypatch):
    # Tuning seed 200063: the classifier gives a short sleeve dress 0.025 only, which the
    # former threshold of 0.1 left a vest-dress.
    lying = sample_lying_garment("short-sleeve-dress", rng=200_063, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-dress"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_SLEEVED_PROBABILITY", 0.1)
    monkeypatch.setattr(orientation, "_SHOULDER_SPREAD", np.inf)  # the share alone
    assert estimate_frame(lying.garment.mask).category.category == "vest-dress"


def test_a_hooded_jacket_taken_for_a_top_is_told_by_its_front_split(monkeypatch):
    # Tuning seed 200043: the hood covers the jacket's standing collar, and the pair and
    # mask classifiers alone say long sleeve top; its front panels part at the hem.
    lying = sample_lying_garment("long-sleeve-outwear", rng=200_043, state="hood")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "long-sleeve-outwear"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_NOTCH_ODDS", 0.0)
    assert estimate_frame(lying.garment.mask).category.category == "long-sleeve-top"


def test_a_collared_top_taken_for_a_jacket_is_told_by_its_collars_width(monkeypatch):
    # Tuning seed 200055: a shirt collar lying flat stands like a jacket's, and the pair and
    # mask classifiers alone say long sleeve outwear; the collar spreads past the neck.
    lying = sample_lying_garment("long-sleeve-top", rng=200_055, state="collar")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "long-sleeve-top"
    assert _error_deg(frame.orientation.up, lying.up) < 10.0
    monkeypatch.setattr(orientation, "_BAND_ODDS", 0.0)
    assert estimate_frame(lying.garment.mask).category.category == "long-sleeve-outwear"


def test_a_cap_sleeved_dress_taken_for_a_vest_dress_is_told_by_its_shoulders(monkeypatch):
    # Tuning seed 200078: the classifier gives a short sleeve dress 0.002 only; the cap
    # sleeves stick out past the chest.
    lying = sample_lying_garment("short-sleeve-dress", rng=200_078, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-dress"
    monkeypatch.setattr(orientation, "_SHOULDER_SPREAD", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "vest-dress"


def test_a_vest_dress_with_a_shallow_neckline_stays_a_vest_dress():
    # Tuning seed 200011 (drape): the shallowest vest-dress neckline of the tuning seeds.
    lying = sample_lying_garment("vest-dress", rng=200_011, state="drape")
    assert estimate_frame(lying.garment.mask).category.category == "vest-dress"
