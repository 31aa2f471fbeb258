"""The learned mask network: its input and output contract, the shipped weights on real
renderings, saving and loading, seeded training, and refused input."""

from pathlib import Path

import cv2
import numpy as np
import pytest

import graphcloth
from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.garments.photo import CORRUPTIONS, corrupt_photo
from graphcloth.mask_model import (
    DEFAULT_MASK_WEIGHTS,
    IN_CHANNELS,
    garment_probability,
    input_features,
    learned_region,
    load_mask_network,
    save_mask_network,
    train_mask_network,
)
from graphcloth.masks import MaskError
from graphcloth.photo_mask import estimate_garment_mask
from robots.checks import ArgumentTypeError, ArgumentValueError


def _iou(a, b):
    return (a & b).sum() / (a | b).sum()


def test_features_and_probabilities_keep_the_image_shape():
    garment = sample_garment("trousers", rng=3, image_size=(130, 100))
    features = input_features(garment.image)
    assert features.shape == (IN_CHANNELS, 100, 130) and features.dtype == np.float32
    # The second three channels are the colour less the frame's: the table is about zero.
    assert abs(float(np.median(features[3:, ~garment.mask]))) < 0.05
    probability = garment_probability(garment.image)  # sides not multiples of 8: padded
    assert probability.shape == (100, 130) and probability.dtype == np.float32
    assert probability.min() >= 0.0 and probability.max() <= 1.0


def test_the_shipped_network_is_small():
    assert DEFAULT_MASK_WEIGHTS.stat().st_size <= 1_000_000


@pytest.mark.parametrize("kinds", [(), ("jpeg",), ("shadow",)])
def test_the_shipped_network_separates_the_garment_from_the_table(kinds):
    # Tuning seeds 200-203, every corruption the network was trained under drawn alike.
    scores = []
    for seed in range(200, 204):
        garment = sample_garment(CATEGORIES[seed % len(CATEGORIES)], rng=seed)
        image = corrupt_photo(garment.image, garment.mask, rng=1000 + seed, kinds=kinds)
        probability = garment_probability(image)
        assert np.median(probability[garment.mask]) > 0.9
        assert np.median(probability[~garment.mask]) < 0.1
        scores.append(_iou(learned_region(probability), garment.mask))
    # Its boundary is a pixel or two off (why the thresholds stay the default off JPEG).
    assert min(scores) > 0.8 and np.median(scores) > 0.9


def _corrupted(seed, kinds, size=(160, 160)):
    garment = sample_garment(CATEGORIES[seed % len(CATEGORIES)], rng=seed, image_size=size)
    return garment, corrupt_photo(garment.image, garment.mask, rng=1000 + seed, kinds=kinds)


def test_the_photograph_mask_joins_the_learned_mask_when_asked():
    garment, image = _corrupted(0, ("jpeg",))
    joined = estimate_garment_mask(image, learned=True)
    thresholds = estimate_garment_mask(image, learned=False)
    region = learned_region(garment_probability(image))
    # The learned region, its one-pixel boundary band decided by the thresholds' mask.
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    near = cv2.dilate(region.view(np.uint8), disc).view(bool)
    core = cv2.erode(region.view(np.uint8), disc).view(bool)
    assert joined.mask[core].all() and not joined.mask[~near].any()
    band = near & ~core
    np.testing.assert_array_equal(joined.mask[band], thresholds.mask[band])
    assert joined.confidence == thresholds.confidence
    assert _iou(joined.mask, garment.mask) > _iou(thresholds.mask, garment.mask)
    with pytest.raises(ArgumentTypeError, match="learned"):
        estimate_garment_mask(image, learned="yes")


def test_a_confident_thresholds_mask_is_kept_under_jpeg():
    # Tuning seed 281 (a skirt) under JPEG: the thresholds are sure of their mask.
    _, image = _corrupted(281, ("jpeg",))
    thresholds = estimate_garment_mask(image, learned=False)
    assert thresholds.confidence >= 0.9 and not thresholds.doubtful
    default = estimate_garment_mask(image)
    np.testing.assert_array_equal(default.mask, thresholds.mask)
    assert default.doubts == thresholds.doubts


def test_a_sure_learned_mask_is_taken_where_the_thresholds_are_unsure():
    # Tuning seed 259 (a skirt) under JPEG: the thresholds took part of it (IoU 0.41,
    # confidence 0), the two masks disagree, and the network is sure of its region.
    garment, image = _corrupted(259, ("jpeg",))
    thresholds = estimate_garment_mask(image, learned=False)
    default = estimate_garment_mask(image)
    assert thresholds.confidence < 0.5 and _iou(thresholds.mask, garment.mask) < 0.5
    assert _iou(default.mask, garment.mask) > 0.9
    assert any("disagrees" in doubt and "taken" in doubt for doubt in default.doubts)


def test_a_learned_mask_of_another_region_gives_way():
    # Tuning seed 219 (underwear) under JPEG: the network took a small other region.
    garment, image = _corrupted(219, ("jpeg",))
    thresholds = estimate_garment_mask(image, learned=False)
    default = estimate_garment_mask(image)
    np.testing.assert_array_equal(default.mask, thresholds.mask)
    assert any("disagrees" in doubt for doubt in default.doubts)
    assert not any("taken" in doubt for doubt in default.doubts)
    # Under every corruption at once the network sees no garment at all: the same.
    garment, image = _corrupted(219, CORRUPTIONS)
    with pytest.raises(MaskError, match="no garment"):
        learned_region(garment_probability(image))
    default = estimate_garment_mask(image)
    np.testing.assert_array_equal(default.mask, estimate_garment_mask(image, learned=False).mask)
    assert any("learned mask was refused" in doubt for doubt in default.doubts)


def test_where_the_thresholds_find_no_garment_the_learned_mask_says_so():
    # Tuning seed 259 under every corruption: the thresholds find two large regions.
    garment, image = _corrupted(259, CORRUPTIONS)
    with pytest.raises(MaskError, match="several large regions"):
        estimate_garment_mask(image, learned=False)
    default = estimate_garment_mask(image)
    assert _iou(default.mask, garment.mask) > 0.9
    assert default.confidence == 0.0 and default.doubtful
    assert default.doubts[0].startswith("the thresholds found no garment (several large regions")


def test_saved_weights_give_the_same_probabilities(tmp_path):
    network = load_mask_network()
    path = tmp_path / "copy.safetensors"
    save_mask_network(network, path)
    image = sample_garment("skirt", rng=4).image
    np.testing.assert_array_equal(
        garment_probability(image, network=load_mask_network(path)),
        garment_probability(image, network=network),
    )


def test_training_is_seeded():
    options = {"n_garments": 3, "steps": 2, "batch": 2, "crop": 32}
    first, again = (train_mask_network(seed=5, **options) for _ in range(2))
    other = train_mask_network(seed=6, **options)
    pairs = zip(first.state_dict().values(), again.state_dict().values(), strict=True)
    assert all(np.array_equal(a.numpy(), b.numpy()) for a, b in pairs)
    pairs = zip(first.state_dict().values(), other.state_dict().values(), strict=True)
    assert not all(np.array_equal(a.numpy(), c.numpy()) for a, c in pairs)


def test_bad_input_is_refused(tmp_path):
    image = sample_garment("skirt", rng=4).image
    with pytest.raises(MaskError, match="uint8"):
        garment_probability(image.astype(np.float32))
    with pytest.raises(MaskError, match="shape"):
        garment_probability(image[..., 0])
    with pytest.raises(MaskError, match="too small"):
        garment_probability(image[:6, :6])
    with pytest.raises(MaskError, match="no garment"):
        learned_region(np.zeros((16, 16), np.float32))
    with pytest.raises(FileNotFoundError):
        load_mask_network(tmp_path / "missing.safetensors")
    from safetensors.numpy import save_file

    save_file({"w": np.zeros(3, np.float32)}, str(tmp_path / "other.safetensors"))
    with pytest.raises(ArgumentValueError, match="not a mask network"):
        load_mask_network(tmp_path / "other.safetensors")
    save_file(
        {"w": np.zeros(3, np.float32)}, str(tmp_path / "wrong.safetensors"), {"widths": "8,16"}
    )
    with pytest.raises(ArgumentValueError, match="do not fit"):
        load_mask_network(tmp_path / "wrong.safetensors")
    with pytest.raises(ArgumentValueError, match="multiple of 8"):
        train_mask_network(crop=30)
    with pytest.raises(ArgumentValueError, match="steps"):
        train_mask_network(steps=0)


def test_the_command_line_retrains_it(tmp_path, capsys):
    from graphcloth.cli import main

    out = tmp_path / "mask.safetensors"
    assert main(["train", "mask-model", "--out", str(out), "--steps", "2", "--garments", "2"]) == 0
    assert "wrote" in capsys.readouterr().out
    image = sample_garment("skirt", rng=4).image
    assert garment_probability(image, network=load_mask_network(out)).shape == (160, 160)


def test_two_garments_under_jpeg_stay_refused():
    # The thresholds refuse two large regions; the learned mask alone must not answer with
    # one of them (the one-garment rule).
    left = sample_garment("vest", rng=0, image_size=(160, 160))
    right = sample_garment("vest", rng=1, image_size=(160, 160))
    pair = cv2.resize(left.image[:8, :8], (320, 160))
    pair[:, :160][left.mask] = left.image[left.mask]
    pair[:, 160:][right.mask] = left.image[left.mask].mean(axis=0).astype(np.uint8)
    _, data = cv2.imencode(".jpg", pair[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, 20])
    image = np.ascontiguousarray(cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1])
    from graphcloth.photo_mask import _JPEG_BLOCKINESS, _blockiness

    assert _blockiness(image) > _JPEG_BLOCKINESS
    for learned in (None, True):
        with pytest.raises(MaskError, match="several large regions"):
            estimate_garment_mask(image, learned=learned)


def test_a_larger_jpeg_photograph_keeps_a_confident_thresholds_mask():
    # The 640 x 480 example is blocky (JPEG mode), and the thresholds are sure of its mask:
    # theirs is kept. Forced, the join keeps the gap between the legs (the network shrunk to
    # 160 px alone filled it: IoU 0.79 with the thresholds' mask).
    from graphcloth.io import read_image
    from graphcloth.photo_mask import _JPEG_BLOCKINESS, _blockiness

    image = read_image(Path(graphcloth.__file__).parent / "data" / "examples" / "trousers.jpg")
    assert _blockiness(image) > _JPEG_BLOCKINESS
    thresholds = estimate_garment_mask(image, learned=False)
    assert thresholds.confidence >= 0.9
    np.testing.assert_array_equal(estimate_garment_mask(image).mask, thresholds.mask)
    assert _iou(estimate_garment_mask(image, learned=True).mask, thresholds.mask) > 0.97


def test_a_larger_jpeg_photograph_with_a_doubtful_mask_gets_the_join():
    # Tuning seed 263 (underwear) at 640 x 480 under JPEG: the thresholds are unsure
    # (confidence 0.30); the network, run at 320 x 240, and their boundary band of 4 px.
    garment, image = _corrupted(263, ("jpeg",), size=(640, 480))
    thresholds = estimate_garment_mask(image, learned=False)
    assert thresholds.confidence < 0.9
    default = estimate_garment_mask(image)
    assert default.confidence == thresholds.confidence and default.doubtful
    assert _iou(default.mask, garment.mask) > max(0.97, _iou(thresholds.mask, garment.mask))
