"""The plain mask's outline check: garment left out just beyond the outline is a doubt."""

import cv2
import numpy as np
import pytest

from graphcloth.garments import sample_garment
from graphcloth.mask_doubts import left_out_share
from graphcloth.masks import MAX_LEFT_OUT_SHARE, garment_mask, plain_mask_estimate


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def _table(rng: np.random.Generator, shape=(240, 320)) -> np.ndarray:
    """A light-brown table with a little pixel noise, uint8 RGB."""
    table = np.empty(shape + (3,), np.float32)
    table[:] = (176, 132, 100)
    table += rng.normal(0.0, 2.0, table.shape)
    return table


def _rectangle(shape=(240, 320)) -> np.ndarray:
    truth = np.zeros(shape, bool)
    truth[60:180, 80:240] = True
    return truth


def test_an_outline_through_a_garment_of_the_tables_hue_is_doubted():
    # A garment of the table's hue on a table striped in lightness: its left half shaded
    # darker by far, its right half only a little (within the plain mask's threshold). The
    # mask found is the left half, whose right edge runs through the garment; with lightness
    # in full the same half is found, so the lightness check sees nothing.
    rng = np.random.default_rng(0)
    rows, cols = np.mgrid[:240, :320]
    image = _table(rng) * (1.0 + 0.08 * np.sin((rows + cols) / 4.0))[..., None]
    truth = _rectangle()
    garment = _table(rng) * np.where(cols < 160, 0.55, 0.8)[..., None].astype(np.float32)
    image[truth] = garment[truth]
    image = np.clip(image, 0, 255).astype(np.uint8)
    estimate = plain_mask_estimate(image)
    assert _iou(estimate.mask, truth) < 0.7  # the left half only
    assert estimate.confidence > 0.9
    assert any("outline" in doubt for doubt in estimate.doubts)


def test_an_outline_check_counts_the_band_just_outside():
    # The distance map of a region whose right side has garment just short of the threshold
    # beyond it: a quarter of the outline or more; the same region on a plain table: none.
    region = _rectangle()
    distance = np.where(region, 8.0, 0.8).astype(np.float32)
    assert left_out_share(region, distance, 4.0) == 0.0
    distance[60:180, 240:300] = 3.0
    share = left_out_share(region, distance, 4.0)
    assert 0.15 < share < 0.4  # the right side of four, with its corners
    assert left_out_share(region, distance, 4.0, level=0.8) == 0.0  # 3.0 is below 0.8 * 4


def test_a_right_mask_on_a_plain_table_is_not_doubted():
    rng = np.random.default_rng(1)
    image = _table(rng)
    truth = _rectangle()
    image[truth] = (60, 90, 150)
    image = cv2.GaussianBlur(np.clip(image, 0, 255).astype(np.uint8), (3, 3), 0)
    estimate = plain_mask_estimate(image)
    assert not estimate.doubtful and _iou(estimate.mask, truth) > 0.97
    # And a rendered garment (seed 3 trousers, whose mask is right): no doubt either.
    garment = sample_garment("trousers", rng=3, image_size=(640, 480))
    assert not plain_mask_estimate(garment.image).doubtful


def test_striped_trousers_cut_at_their_outline_are_doubted_and_the_photograph_mask_taken():
    # Tuning seed 8000013: dark stripes near the table's colour cut off at the outline (plain
    # IoU 0.886, agreement 0.902, no doubt before the outline check).
    garment = sample_garment("trousers", rng=8000013, image_size=(640, 480))
    plain = plain_mask_estimate(garment.image)
    assert _iou(plain.mask, garment.mask) < 0.9 and plain.confidence > 0.9
    assert any("outline" in doubt for doubt in plain.doubts)
    assert _iou(garment_mask(garment.image), garment.mask) > 0.95


def test_the_limit_is_a_share():
    assert 0.0 < MAX_LEFT_OUT_SHARE < 1.0


@pytest.mark.parametrize(
    ("region", "distance", "threshold", "options", "match"),
    [
        (np.ones((20, 20), np.uint8), np.zeros((20, 20), np.float32), 4.0, {}, "bool"),
        (np.ones((20, 20), bool), np.zeros((20, 21), np.float32), 4.0, {}, "shape"),
        (np.ones((20, 20), bool), np.zeros((20, 20), np.float32), 0.0, {}, "positive"),
        (np.ones((20, 20), bool), np.zeros((20, 20), np.float32), 4.0, {"inner": 8}, "inner"),
        (np.ones((20, 20), bool), np.zeros((20, 20), np.float32), 4.0, {"window": 16}, "window"),
    ],
)
def test_bad_input_is_refused(region, distance, threshold, options, match):
    with pytest.raises(ValueError, match=match):
        left_out_share(region, distance, threshold, **options)
