"""The plain mask's doubt checks: table pockets at the outline and the table in shadow."""

import cv2
import numpy as np

from graphcloth.garments import sample_garment
from graphcloth.mask_doubts import notch_share, shadow_share
from graphcloth.masks import (
    MAX_NOTCH_SHARE,
    DoubtfulMaskError,
    garment_mask,
    plain_mask_estimate,
)


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def test_a_pocket_opening_onto_the_table_through_a_narrow_mouth_is_counted():
    region = np.zeros((100, 100), bool)
    region[20:80, 20:80] = True
    assert notch_share(region) == 0.0
    # A 16 x 16 patch left out at the outline, open to the table through a mouth 2 px wide.
    pocketed = region.copy()
    pocketed[40:56, 22:38] = False
    pocketed[47:49, 20:22] = False
    share = notch_share(pocketed)
    assert share > MAX_NOTCH_SHARE
    assert abs(share - (16 * 16 + 4) / pocketed.sum()) < 1e-9
    # A wide notch (the mouth as wide as the patch) is outline, not a pocket.
    notched = region.copy()
    notched[40:56, 20:38] = False
    assert notch_share(notched) < 0.01


def _lab(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB)


def test_the_table_in_shadow_is_told_from_a_garment():
    table = np.array([180, 150, 120], np.float32)
    image = np.empty((60, 60, 3), np.float32)
    image[:] = table
    image[10:50, 10:30] *= 0.75  # the table under a shadow (about half its luminance)
    image[10:50, 30:50] = (60, 40, 90)  # a garment
    lab = _lab(image.astype(np.uint8))
    centre = np.median(lab[:4].reshape(-1, 3).astype(np.float32), axis=0)
    spread = np.ones(3, np.float32)
    region = np.zeros((60, 60), bool)
    region[10:50, 10:50] = True
    share, inside = shadow_share(lab, region, centre, spread, 4.0)
    assert abs(share - 0.5) < 0.01
    # The interior (more than 4 px in: 30 x 30 pixels) is shadow in its left 16 columns.
    assert abs(inside - 16 / 30) < 0.05
    garment = np.zeros_like(region)
    garment[10:50, 30:50] = True
    assert shadow_share(lab, garment, centre, spread, 4.0) == (0.0, 0.0)
    # Darker than any shadow (1 % of the luminance): not the table in shadow.
    image[10:50, 10:30] = table * 0.12
    assert shadow_share(_lab(image.astype(np.uint8)), region, centre, spread, 4.0)[0] < 0.01


def test_a_garment_coloured_like_the_tables_shadow_is_not_taken_for_one():
    # Tuning seed 245: a top of the table's shadow colour, plain mask right (IoU 0.99): the
    # table in shadow throughout, interior too; no shadow doubt.
    garment = sample_garment("long-sleeve-top", rng=245, image_size=(640, 480))
    plain = plain_mask_estimate(garment.image)
    assert _iou(plain.mask, garment.mask) > 0.97
    assert not any("shadow" in doubt for doubt in plain.doubts)


def test_a_dark_garments_cast_shadow_taken_in_is_doubtful():
    # Tuning seed 8100024: dark purple trousers on a lilac table; the plain mask takes their
    # rendered shadow in along one side (IoU 0.87) with lightness agreement 0.97.
    garment = sample_garment("trousers", rng=8100024, image_size=(640, 480))
    plain = plain_mask_estimate(garment.image)
    assert _iou(plain.mask, garment.mask) < 0.9 and plain.confidence > 0.95
    assert any("shadow" in doubt for doubt in plain.doubts)
    # garment_mask takes the photograph mask, which models the shadow.
    assert _iou(garment_mask(garment.image), garment.mask) > 0.97


def test_a_melange_left_out_at_its_outline_is_doubtful():
    # Tuning seed 8100037: a melange vest whose table-coloured patches reach the outline (IoU
    # 0.65, lightness agreement 0.95); the photograph mask is doubtful too: refused.
    garment = sample_garment("vest", rng=8100037, image_size=(640, 480))
    plain = plain_mask_estimate(garment.image)
    assert _iou(plain.mask, garment.mask) < 0.7 and plain.confidence > 0.9
    assert any("pockets" in doubt for doubt in plain.doubts)
    try:
        mask = garment_mask(garment.image)
    except DoubtfulMaskError:
        return
    assert _iou(mask, garment.mask) > 0.9


def test_right_plain_masks_raise_no_new_doubt():
    # Tuning seeds: plain masks of IoU > 0.97 keep no doubt of either check.
    for category, seed in (
        ("trousers", 8000002),
        ("short-sleeve-top", 8000001),
        ("socks", 8000005),
    ):
        garment = sample_garment(category, rng=seed, image_size=(640, 480))
        plain = plain_mask_estimate(garment.image)
        assert _iou(plain.mask, garment.mask) > 0.97
        assert not plain.doubtful, plain.doubts
