"""The mask-robustness evaluation, and plans that refuse a doubtful photograph mask."""

import numpy as np
import pytest

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.garments.photo import corrupt_photo
from graphcloth.mask_evaluation import evaluate_masks
from graphcloth.masks import MaskError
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
