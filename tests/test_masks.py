"""Garment masks from RGB images, mask files, and every kind of bad input."""

import cv2
import numpy as np
import pytest

from graphcloth.garments import CATEGORIES, render_garment, sample_garment
from graphcloth.garments.photo import corrupt_photo
from graphcloth.io import write_image
from graphcloth.masks import (
    DoubtfulMaskError,
    MaskError,
    garment_mask,
    load_mask,
    plain_mask_estimate,
    validate_mask,
)
from graphcloth.photo_mask import MaskEstimate, estimate_garment_mask


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


@pytest.mark.parametrize("image_size", [(160, 160), (640, 480)])
def test_masks_match_the_rendered_garments(image_size):
    scores = []
    for category in CATEGORIES:
        for seed in range(4):
            garment = sample_garment(category, rng=seed, image_size=image_size)
            mask = garment_mask(garment.image)
            assert mask.shape == garment.mask.shape and mask.dtype == bool
            scores.append(_iou(mask, garment.mask))
    assert min(scores) > 0.9
    assert np.median(scores) > 0.97


@pytest.mark.parametrize("texture", ["plain", "stripes", "checks", "noise"])
def test_colours_close_to_the_background_and_every_texture(texture):
    for seed in range(3):
        garment = sample_garment("short-sleeve-top", rng=seed)
        rendering = render_garment(
            garment.outline,
            garment.image_size,
            rng=np.random.default_rng(seed),
            texture=texture,
            close_colour_probability=1.0,
        )
        image, truth = rendering.image, rendering.mask
        assert _iou(garment_mask(image), truth) > 0.9


def test_the_plain_mask_says_how_far_it_can_be_trusted():
    garment = sample_garment("trousers", rng=3, image_size=(640, 480))
    estimate = plain_mask_estimate(garment.image)
    assert not estimate.doubtful and estimate.confidence > 0.9
    np.testing.assert_array_equal(estimate.mask, garment_mask(garment.image))


def test_a_plain_mask_of_the_tables_hue_is_doubtful_and_the_photograph_mask_taken():
    # Tuning seed 297: a top of the table's hue, darker, read as the table in shadow (IoU
    # 0.34); with lightness at full weight the whole top differs from the table.
    garment = sample_garment("short-sleeve-top", rng=297, image_size=(640, 480))
    plain = plain_mask_estimate(garment.image)
    assert _iou(plain.mask, garment.mask) < 0.5 and plain.confidence < 0.5
    assert any("lightness" in doubt for doubt in plain.doubts)
    # garment_mask does not return it: the photograph mask, confident here, instead.
    assert not estimate_garment_mask(garment.image).doubtful
    assert _iou(garment_mask(garment.image), garment.mask) > 0.95


def test_a_doubtful_mask_is_refused_by_garment_mask():
    # Tuning seed 228: the plain mask finds two large regions, the photograph mask one whose
    # region changes with its threshold (confidence 0.01): refused as doubtful, not returned.
    garment = sample_garment("short-sleeve-dress", rng=228, image_size=(640, 480))
    with pytest.raises(MaskError, match="several large regions"):
        plain_mask_estimate(garment.image)
    with pytest.raises(DoubtfulMaskError, match="doubtful.*low confidence"):
        garment_mask(garment.image)


def test_load_mask_takes_the_file_as_is(tmp_path):
    truth = sample_garment("socks", rng=1).mask
    write_image(truth, tmp_path / "mask.png")
    np.testing.assert_array_equal(load_mask(tmp_path / "mask.png"), truth)
    with pytest.raises(MaskError, match="cannot read"):
        load_mask(tmp_path / "missing.png")
    (tmp_path / "corrupt.png").write_bytes(b"\x89PNG not really")
    with pytest.raises(MaskError, match="cannot read"):
        load_mask(tmp_path / "corrupt.png")


def test_no_garment_in_a_blank_or_uniform_image():
    with pytest.raises(MaskError, match="constant"):
        garment_mask(np.full((120, 160, 3), 90, np.uint8))
    noise = np.random.default_rng(0).integers(80, 100, (120, 160, 3)).astype(np.uint8)
    with pytest.raises(MaskError, match="no garment"):
        garment_mask(noise)


def test_two_garments_are_refused():
    left = sample_garment("vest", rng=0, image_size=(160, 160))
    right = sample_garment("vest", rng=1, image_size=(160, 160))
    background = cv2.resize(left.image[:8, :8], (320, 160))
    pair = background.copy()
    pair[:, :160][left.mask] = left.image[left.mask]
    pair[:, 160:][right.mask] = left.image[left.mask].mean(axis=0).astype(np.uint8)
    with pytest.raises(MaskError, match="several large regions"):
        garment_mask(pair)


def test_mask_touching_all_borders_is_refused():
    with pytest.raises(MaskError, match="all four image borders"):
        validate_mask(np.ones((30, 30), bool))


@pytest.mark.parametrize(
    ("image", "match"),
    [
        (np.zeros((50, 50), np.uint8), "shape"),
        (np.zeros((50, 50, 4), np.uint8), "shape"),
        (np.zeros((50, 50, 3), np.float32), "uint8"),
        (np.zeros((4, 4, 3), np.uint8), "too small"),
        ([[1, 2, 3]], "numpy array"),
    ],
)
def test_bad_images(image, match):
    with pytest.raises(MaskError, match=match):
        garment_mask(image)


def test_a_bad_threshold_is_refused_before_any_mask_is_tried():
    image = sample_garment("vest", rng=0).image
    for function in (garment_mask, plain_mask_estimate):
        with pytest.raises(MaskError, match="threshold must be positive"):
            function(image, threshold=0.0)


def test_bad_masks():
    with pytest.raises(MaskError, match="0/1 or 0/255"):
        validate_mask(np.full((10, 10), 7, np.uint8))
    assert validate_mask(np.pad(np.full((4, 4), 255, np.uint8), 3)).dtype == bool


def _corrupted(kinds, seeds):
    for seed in seeds:
        garment = sample_garment(CATEGORIES[seed % len(CATEGORIES)], rng=seed)
        yield garment, corrupt_photo(garment.image, garment.mask, rng=1000 + seed, kinds=kinds)


def test_cast_shadows_stay_table():
    scores = [
        _iou(estimate_garment_mask(image).mask, g.mask)
        for g, image in _corrupted(("shadow",), range(12))
    ]
    assert np.median(scores) > 0.96
    assert np.mean(np.array(scores) > 0.9) >= 0.9


def test_noise_and_white_balance_keep_the_garment():
    for kinds in (("noise",), ("white_balance",)):
        scores = [
            _iou(estimate_garment_mask(image).mask, g.mask)
            for g, image in _corrupted(kinds, range(10))
        ]
        assert np.median(scores) > 0.95, kinds


def test_a_doubtful_mask_says_so():
    garment = sample_garment("trousers", rng=3)
    clean = estimate_garment_mask(garment.image)
    assert isinstance(clean, MaskEstimate) and not clean.doubtful and clean.confidence > 0.9
    # A garment cut by the image border is flagged.
    cut = estimate_garment_mask(np.ascontiguousarray(garment.image[:, :110]))
    assert any("border" in doubt for doubt in cut.doubts)


def test_corruptions_are_seeded_and_checked():
    garment = sample_garment("vest", rng=0)
    first = corrupt_photo(garment.image, garment.mask, rng=5)
    np.testing.assert_array_equal(first, corrupt_photo(garment.image, garment.mask, rng=5))
    assert not np.array_equal(first, garment.image)
    with pytest.raises(ValueError, match="unknown corruptions"):
        corrupt_photo(garment.image, garment.mask, rng=0, kinds=("fog",))
    with pytest.raises(ValueError, match="mask must be bool"):
        corrupt_photo(garment.image, garment.mask[1:], rng=0)


def test_strong_jpeg_is_doubtful_and_its_boundary_re_placed():
    plain, refined, doubtful = [], [], []
    for garment, image in _corrupted(("jpeg",), range(8)):
        # The distance thresholds' own JPEG handling (the default joins the learned mask to it).
        estimate = estimate_garment_mask(image, learned=False)
        doubtful.append(estimate.doubtful)
        refined.append(_iou(estimate.mask, garment.mask))
        thresholds = estimate_garment_mask(image, refine=False, learned=False)
        plain.append(_iou(thresholds.mask, garment.mask))
    assert np.mean(doubtful) >= 0.5
    assert np.median(refined) > np.median(plain) and np.median(refined) > 0.85


def test_jpeg_blocks_are_found_and_the_table_patches_they_lift_stay_table():
    from graphcloth.photo_mask import _JPEG_BLOCKINESS, _blockiness

    scores = []
    for garment, image in _corrupted(("jpeg",), range(7)):
        assert _blockiness(image) > _JPEG_BLOCKINESS
        assert _blockiness(garment.image) < _JPEG_BLOCKINESS
        scores.append(_iou(estimate_garment_mask(image, learned=False).mask, garment.mask))
    # Quality 10-30 quantises flat table patches' colour block by block, above the
    # threshold; they lie well below the garment's distances and are cut.
    assert min(scores) > 0.9


def test_a_terrace_of_table_under_strong_jpeg_stays_table():
    # Seed 7 (a tuning seed): JPEG at quality 10-30 flattens the table's shading into two
    # tones, the frame's commonest and a band down the left side; with the frame's one tone
    # the band was garment (IoU 0.40).
    ((garment, image),) = _corrupted(("jpeg",), [7])
    assert _iou(estimate_garment_mask(image, learned=False).mask, garment.mask) > 0.95


def test_a_concavity_smeared_by_jpeg_chroma_stays_table(monkeypatch):
    # Seed 258 (a tuning seed): 4:2:0 chroma smear lifts the table in the garment's
    # concavities above the level; the stripe closing at the width kept for unblocked
    # images filled them back in (IoU 0.928).
    import graphcloth.photo_mask as photo_mask

    ((garment, image),) = _corrupted(("jpeg",), [258])
    narrow = _iou(estimate_garment_mask(image, learned=False).mask, garment.mask)
    monkeypatch.setattr(photo_mask, "_JPEG_STRIPE", photo_mask._STRIPE)
    wide = _iou(estimate_garment_mask(image, learned=False).mask, garment.mask)
    assert narrow > 0.95 and narrow > wide + 0.02


def test_blur_keeps_the_boundary_where_it_was():
    scores = [
        _iou(estimate_garment_mask(image).mask, g.mask)
        for g, image in _corrupted(("blur",), range(12))
    ]
    assert np.median(scores) > 0.975 and min(scores) > 0.94


def test_a_refined_mask_is_the_same_on_every_call():
    # GrabCut starts from OpenCV's global random state; the mask must not depend on it.
    import cv2

    for _, image in _corrupted(("jpeg",), range(3)):
        first = estimate_garment_mask(image, refine=True, learned=False).mask
        cv2.setRNGSeed(12345)
        cv2.randu(np.empty((4, 4)), 0, 1)  # someone else draws from it in between
        again = estimate_garment_mask(image, refine=True, learned=False).mask
        np.testing.assert_array_equal(again, first)
