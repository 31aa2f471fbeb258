"""The second look at a garment taken for a skirt: a towel stays a quadrilateral."""

import cv2
import numpy as np
import pytest

from graphcloth import orientation, towel_look
from graphcloth.garments.states import sample_lying_garment
from graphcloth.masks import MaskError
from graphcloth.orientation import estimate_frame
from graphcloth.towel_look import looks_like_towel, quadrilateral_cues
from robots.checks import ArgumentValueError


def _rotated_rectangle() -> np.ndarray:
    mask = np.zeros((120, 120), np.uint8)
    box = cv2.boxPoints(((60.0, 60.0), (70.0, 40.0), 25.0))
    cv2.fillPoly(mask, [np.rint(box).astype(np.int32)], 1)
    return mask.astype(bool)


def test_a_rectangle_fills_its_rectangle_and_its_quadrilateral_and_a_disc_does_not():
    fill, quad_iou, end_ratio = quadrilateral_cues(_rotated_rectangle(), (0.0, -1.0))
    assert fill > 0.95 and quad_iou > 0.95
    assert end_ratio == pytest.approx(1.0, abs=0.05)
    disc = np.zeros((120, 120), np.uint8)
    cv2.circle(disc, (60, 60), 35, 1, -1)
    fill, quad_iou, _ = quadrilateral_cues(disc.astype(bool), (0.0, -1.0))
    assert fill < 0.82 and quad_iou < 0.85


def test_a_trapezoid_is_wider_at_the_bottom_the_way_up_says():
    trapezoid = np.zeros((120, 120), np.uint8)
    cv2.fillPoly(trapezoid, [np.array([[45, 20], [75, 20], [95, 100], [25, 100]], np.int32)], 1)
    mask = trapezoid.astype(bool)
    _, quad_iou, end_ratio = quadrilateral_cues(mask, (0.0, -1.0))
    assert quad_iou > 0.95
    assert end_ratio == pytest.approx(70.0 / 30.0, rel=0.1)
    assert quadrilateral_cues(mask, (0.0, 1.0))[2] == pytest.approx(30.0 / 70.0, rel=0.1)


def test_a_draped_towel_taken_for_a_skirt_is_told_by_its_quadrilateral(monkeypatch):
    # Tuning seed 220058: a draped towel the classifier alone calls a skirt (towel 0.17);
    # it fills 0.94 of its rectangle and its quadrilateral covers it at 0.955.
    lying = sample_lying_garment("towel", rng=220_058, state="drape")
    assert looks_like_towel(lying.garment.mask, lying.up, 0.17)
    assert estimate_frame(lying.garment.mask).category.category == "towel"
    monkeypatch.setattr(towel_look, "_QUAD_IOU", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "skirt"


def test_a_towel_with_a_corner_under_taken_for_a_skirt_is_a_towel_again():
    # Tuning seed 220154: the classifier alone gives skirt 0.50, towel 0.50.
    lying = sample_lying_garment("towel", rng=220_154, state="corner_under")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "towel"
    assert frame.category.probabilities["skirt"] == 0.0


@pytest.mark.parametrize(
    ("seed", "state"),
    [
        # A short skirt about as wide at the waist, hips and hem: fill 0.957, towel 0.27,
        # but the hem's arc and the hips leave its quadrilateral (IoU 0.878).
        (220_030, "flat"),
        # A waistband and towel 0.36; fill 0.906.
        (220_194, "waistband"),
        # A waistband and fill 0.961; towel 0.025.
        (220_043, "waistband"),
        # Hem 1.16 times the waist, towel 0.26, fill 0.924, quadrilateral IoU 0.961.
        (200_195, "waistband"),
        *((seed, "waistband") for seed in range(300_000, 300_004)),
    ],
)
def test_skirts_stay_skirts(seed, state):
    lying = sample_lying_garment("skirt", rng=seed, state=state)
    assert estimate_frame(lying.garment.mask).category.category == "skirt"


def test_a_near_rectangular_skirt_leaves_its_quadrilateral():
    lying = sample_lying_garment("skirt", rng=220_030, state="flat")
    fill, quad_iou, _ = quadrilateral_cues(lying.garment.mask, lying.up)
    assert fill >= towel_look._RECT_FILL
    assert quad_iou < towel_look._QUAD_IOU
    assert not looks_like_towel(lying.garment.mask, lying.up, 0.3)


def test_a_quadrilateral_skirt_is_told_by_its_hem_wider_than_its_waist(monkeypatch):
    # Tuning seed 200060: towel 0.089, fill 0.937, quadrilateral IoU 0.955, but the hem is
    # 1.22 times the waist.
    lying = sample_lying_garment("skirt", rng=200_060, state="flat")
    fill, quad_iou, end_ratio = quadrilateral_cues(lying.garment.mask, lying.up)
    assert fill >= towel_look._RECT_FILL and quad_iou >= towel_look._QUAD_IOU
    assert end_ratio > towel_look._HEM_OVER_WAIST
    assert estimate_frame(lying.garment.mask).category.category == "skirt"
    monkeypatch.setattr(towel_look, "_HEM_OVER_WAIST", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "towel"


def test_a_cap_sleeved_top_with_a_shallow_neckline_it_is_likely_given_is_a_top(monkeypatch):
    # Tuning seed 220136: the classifier says towel but gives the necked categories 0.44; the
    # neckline is two pixels (0.029 of the square root of the area) deep.
    lying = sample_lying_garment("short-sleeve-top", rng=220_136, state="short_sleeves")
    frame = estimate_frame(lying.garment.mask)
    assert frame.category.category == "short-sleeve-top"
    assert float(np.dot(frame.orientation.up, lying.up)) > np.cos(np.deg2rad(10.0))
    monkeypatch.setattr(orientation, "_NECKED_LIKELY", np.inf)
    assert estimate_frame(lying.garment.mask).category.category == "towel"


def test_bad_input_is_refused():
    with pytest.raises(MaskError):
        quadrilateral_cues(np.zeros((20, 20), bool), (0.0, -1.0))
    with pytest.raises(ArgumentValueError):
        looks_like_towel(_rotated_rectangle(), (0.0, -1.0), 1.5)
    with pytest.raises(ArgumentValueError):
        quadrilateral_cues(_rotated_rectangle(), (0.0, 0.0))
