"""DeepFashion2 reader on a small fixture in the DeepFashion2 format (tests/data)."""

from pathlib import Path

import numpy as np
import pytest
import torch

from graphcloth.datasets import (
    crop_to_square,
    deepfashion2_rep_fashion,
    keeps_item,
    subset_items,
)

FIXTURE = Path(__file__).parent / "data" / "deepfashion2_mini"
RULE = {"scale": 2, "occlusion": 1, "zoom_in": 1, "viewpoint": 2}


def test_subset_rule_and_category_removal():
    assert keeps_item({"category_id": 1, **RULE})
    for key, bad in [
        ("scale", 1),
        ("scale", 3),
        ("occlusion", 2),
        ("zoom_in", 2),
        ("viewpoint", 3),
    ]:
        assert not keeps_item({"category_id": 1, **{**RULE, key: bad}})
    for removed in (3, 6, 11, 13):
        assert not keeps_item({"category_id": removed, **RULE})
    with pytest.raises(ValueError, match="viewpoint"):
        keeps_item({"category_id": 1, "scale": 2, "occlusion": 1, "zoom_in": 1})


def test_fixture_items_kept():
    train = [(item.image_path.name, item.category) for item in subset_items(FIXTURE / "train")]
    assert train == [("000001.jpg", "short-sleeve-top"), ("000002.jpg", "trousers")]
    test = [(item.image_path.name, item.category) for item in subset_items(FIXTURE / "validation")]
    assert test == [("000005.jpg", "skirt")]


def test_collection_from_fixture(tmp_path):
    cache = tmp_path / "df2.pt"
    collection = deepfashion2_rep_fashion(
        FIXTURE / "train", FIXTURE / "validation", cache=cache, progress=False
    )
    assert collection.images.shape == (3, 160, 160, 3)
    assert collection.labels.tolist() == [0, 5, 6]
    assert collection.train_index.tolist() == [0, 1] and collection.test_index.tolist() == [2]
    # The garment is red-ish in RGB order (the fixture draws it in BGR (200, 60, 30) on disk).
    garment = collection.images[0][collection.masks[0]].float().mean(0)
    assert garment[2] > 150 and garment[0] < 80
    # The crop fills the longer side up to the margin and is centred.
    rows, cols = np.nonzero(collection.masks[1].numpy())
    assert rows.max() - rows.min() + 1 == pytest.approx(144, abs=2)
    assert abs((cols.min() + cols.max()) / 2 - 79.5) <= 1.5
    assert all(g.num_nodes >= 2 for g in collection.skeletons)
    assert cache.exists()
    again = deepfashion2_rep_fashion(FIXTURE / "train", FIXTURE / "validation", cache=cache)
    assert torch.equal(again.masks, collection.masks)


def test_crop_and_bad_input(tmp_path):
    image = np.zeros((50, 100, 3), np.uint8)
    mask = np.zeros((50, 100), bool)
    mask[10:20, 10:90] = True
    out = crop_to_square(image, mask, size=160, margin=0.0)
    out_image, out_mask = out.image, out.mask
    assert out_image.shape == (160, 160, 3) and out_mask.sum() == 160 * 20
    with pytest.raises(ValueError, match="empty"):
        crop_to_square(image, np.zeros((50, 100), bool), size=160)
    with pytest.raises(FileNotFoundError, match="annos"):
        list(subset_items(tmp_path))
