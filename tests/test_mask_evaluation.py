"""The mask-robustness evaluation, and plans that refuse a doubtful photograph mask."""

import numpy as np
import pytest

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.garments.photo import corrupt_photo
from graphcloth.mask_evaluation import evaluate_masks, evaluate_plain_masks
from graphcloth.masks import MaskError, garment_mask
from graphcloth.photo_mask import _blockiness, estimate_garment_mask
from graphcloth.planning import fold_plan_from_image
from robots.checks import ArgumentValueError


def test_scores_are_the_iou_of_each_image():
    (shadow,) = evaluate_masks(range(3, 6), kinds=("shadow",))
    assert shadow.kind == "shadow" and shadow.seeds.tolist() == [3, 4, 5]
    # Recomputed independently for the first seed: the same garment, corruption and mask.
    garment = sample_garment(CATEGORIES[3], rng=3)
    image = corrupt_photo(garment.image, garment.mask, rng=1003, kinds=("shadow",))
    mask = estimate_garment_mask(image).mask
    expected = np.logical_and(mask, garment.mask).sum() / np.logical_or(mask, garment.mask).sum()
    assert shadow.ious[0] == pytest.approx(expected)
    assert np.all((shadow.ious > 0.5) & (shadow.ious <= 1.0))
    assert shadow.share_at_least(0.0) == 1.0 and shadow.share_at_least(1.01) == 0.0
    with pytest.raises(ArgumentValueError, match="unknown corruptions"):
        evaluate_masks(range(2), kinds=("fog",))
    with pytest.raises(ArgumentValueError, match="empty"):
        evaluate_masks(range(0))


def test_scores_at_another_size_are_of_images_rendered_and_corrupted_at_it():
    (jpeg,) = evaluate_masks(range(7, 8), kinds=("jpeg",), image_size=(200, 120))
    garment = sample_garment(CATEGORIES[7], rng=7, image_size=(200, 120))
    image = corrupt_photo(garment.image, garment.mask, rng=1007, kinds=("jpeg",))
    mask = estimate_garment_mask(image).mask
    assert mask.shape == (120, 200)
    assert jpeg.ious[0] == pytest.approx((mask & garment.mask).sum() / (mask | garment.mask).sum())
    for size in ((200,), (200, 0), (160.0, 160)):
        with pytest.raises(ArgumentValueError, match="image_size"):
            evaluate_masks(range(1), image_size=size)


def test_plain_scores_count_refusals_doubts_and_silent_errors():
    scores = evaluate_plain_masks(range(228, 229))
    assert scores.categories.tolist() == list(CATEGORIES) and set(scores.seeds) == {228}
    at = CATEGORIES.index("short-sleeve-dress")  # refused as doubtful (see test_masks.py)
    assert scores.outcomes[at] == "doubtful" and scores.ious[at] == 0.0
    returned = scores.outcomes == "mask"
    assert returned.sum() >= 9 and np.all(scores.ious[returned] > 0.0)
    # Recomputed independently for the first category.
    garment = sample_garment(CATEGORIES[0], rng=228, image_size=(640, 480))
    mask = garment_mask(garment.image)
    expected = (mask & garment.mask).sum() / (mask | garment.mask).sum()
    assert scores.ious[0] == pytest.approx(expected)
    assert np.array_equal(scores.silently_wrong(1.01), returned)
    assert not scores.silently_wrong(0.0).any()
    assert scores.cpu_seconds.shape == scores.ious.shape and np.all(scores.cpu_seconds > 0.0)
    with pytest.raises(ArgumentValueError, match="empty"):
        evaluate_plain_masks(range(0))
    with pytest.raises(ArgumentValueError, match="repeats"):
        evaluate_plain_masks(range(1), repeats=0)


def test_a_plan_on_a_doubtful_photograph_mask_is_refused_unless_accepted():
    garment = sample_garment("short-sleeve-top", rng=0)
    # JPEG at quality 10-30: the mask changes with the threshold, a low confidence.
    image = corrupt_photo(garment.image, garment.mask, rng=1000, kinds=("jpeg",))
    assert estimate_garment_mask(image).doubtful
    with pytest.raises(MaskError, match="doubtful.*not planning on it"):
        fold_plan_from_image(image)
    accepted = fold_plan_from_image(image, accept_doubtful_mask=True)
    assert any(doubt.startswith("mask: low confidence") for doubt in accepted.doubts)
    # The clean rendering is planned on without a mask doubt.
    clean = fold_plan_from_image(garment.image)
    assert not any(doubt.startswith("mask:") for doubt in clean.doubts)


def _blockiness_in_float(image: np.ndarray) -> float:
    """The blockiness measure written out in float arithmetic, as a reference."""
    import cv2

    ratios = []
    for plane in cv2.split(cv2.cvtColor(image, cv2.COLOR_RGB2YCrCb).astype(np.float64)):
        per_axis = []
        for axis in (0, 1):
            steps = np.abs(np.diff(plane, axis=axis)).mean(axis=1 - axis)
            at_edge = np.arange(len(steps)) % 8 == 7
            per_axis.append(steps[at_edge].mean() / max(steps[~at_edge].mean(), 1e-6))
        ratios.append(min(per_axis))
    return max(ratios)


def test_blockiness_in_integers_matches_the_float_reference():
    garment = sample_garment("skirt", rng=2, image_size=(96, 80))
    jpeg = corrupt_photo(garment.image, garment.mask, rng=2, kinds=("jpeg",))
    for image in (garment.image, jpeg):
        assert _blockiness(image) == pytest.approx(_blockiness_in_float(image), rel=1e-6)


def _blended(garment_colour, table_colour, shadow: float = 0.0):
    """A 60 x 60 image: a square garment (rows and columns 20-39) on a table, its edge mixed
    as a lens would (Gaussian, sigma 0.6), the table darkened by ``shadow`` right of it."""
    import cv2

    mask = np.zeros((60, 60), bool)
    mask[20:40, 20:40] = True
    table = np.broadcast_to(np.float32(table_colour), (60, 60, 3)).copy()
    table[18:42, 40:46] *= 1.0 - shadow  # a sharp cast shadow touching the right edge
    alpha = cv2.GaussianBlur(mask.astype(np.float32), (3, 3), 0.6)[..., None]
    image = table + alpha * (np.float32(garment_colour) - table)
    return np.clip(image, 0, 255).astype(np.uint8), mask


def test_the_rim_of_a_dark_garment_and_the_halo_of_a_bright_one_are_re_placed():
    from graphcloth.mask_boundary import replace_boundary

    cross = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8)
    import cv2

    # A dark garment, its rim lost (the mask one pixel too small): the rim comes back.
    image, mask = _blended((25, 20, 30), (190, 225, 205))
    eroded = cv2.erode(mask.view(np.uint8), cross).astype(bool)
    restored = replace_boundary(image, eroded)
    # Every pixel next to (4-connected) the mask given is re-decided: all of the rim but the
    # square's four corners, which touch the eroded square only diagonally.
    wrong = np.argwhere(restored != mask)
    assert {tuple(p) for p in wrong} <= {(20, 20), (20, 39), (39, 20), (39, 39)}
    assert restored.sum() > eroded.sum() + 60
    # A bright garment with a one-pixel halo of table taken: the halo goes.
    image, mask = _blended((250, 245, 240), (120, 90, 80))
    dilated = cv2.dilate(mask.view(np.uint8), cross).astype(bool)
    np.testing.assert_array_equal(replace_boundary(image, dilated), mask)


def test_a_cast_shadow_next_to_a_dark_garment_stays_table():
    import cv2

    from graphcloth.mask_boundary import replace_boundary

    # Table darkened to 45 % beside the garment: darker table, not garment, though darker
    # than the half-way colour between table and garment.
    image, mask = _blended((60, 30, 30), (180, 200, 230), shadow=0.55)
    dilated = cv2.dilate(mask.view(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    found = replace_boundary(image, dilated)
    assert not found[:, 40:].any()
    np.testing.assert_array_equal(found, mask)


def test_dark_garments_keep_their_rim_in_a_photograph():
    # Tuning seeds whose near-black garments lost a one-pixel ring all round to "shadow"
    # (IoU 0.93-0.95 before the rim was re-placed pixel by pixel).
    for category, seed in (("short-sleeve-top", 242), ("vest", 333), ("short-sleeve-dress", 370)):
        garment = sample_garment(category, rng=seed)
        mask = estimate_garment_mask(garment.image).mask
        iou = np.logical_and(mask, garment.mask).sum() / np.logical_or(mask, garment.mask).sum()
        assert iou > 0.98, (category, seed, iou)
