"""The synthetic Rep-fashion dataset: categories, split, representations and the disk cache."""

import numpy as np
import pytest
import torch

from graphcloth.datasets import GarmentCollection, rep_fashion, rep_fashion_cache_path
from graphcloth.garments import REP_FASHION_CATEGORIES


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return tmp_path_factory.mktemp("rep_fashion")


@pytest.fixture(scope="module")
def collection(root):
    return rep_fashion(root, per_category=4, rng=3, test_fraction=0.25, progress=False)


def test_nine_categories_images_and_graphs(collection):
    assert collection.categories == list(REP_FASHION_CATEGORIES)
    assert len(collection) == 36
    assert collection.images.shape == (36, 160, 160, 3) and collection.images.dtype == torch.uint8
    assert collection.masks.shape == (36, 160, 160) and collection.masks.dtype == torch.bool
    assert torch.equal(torch.bincount(collection.labels), torch.full((9,), 4))
    masked = collection.masked_images
    assert torch.all(masked[~collection.masks] == 0)
    assert torch.equal(masked[collection.masks], collection.images[collection.masks])
    for label, skeleton, contour in zip(
        collection.labels, collection.skeletons, collection.contours, strict=True
    ):
        assert skeleton.graph_kind == "skeleton" and contour.graph_kind == "contour"
        assert skeleton.category == contour.category == REP_FASHION_CATEGORIES[label]
        assert contour.num_nodes == 64


def test_split_is_fixed_per_category(collection):
    test = collection.test_index.numpy()
    train = collection.train_index.numpy()
    assert len(np.intersect1d(test, train)) == 0 and len(test) + len(train) == 36
    assert np.all(np.bincount(collection.labels.numpy()[test], minlength=9) == 1)


def test_processed_once_and_loaded_equal(root, collection):
    path = rep_fashion_cache_path(
        root, per_category=4, rng=3, test_fraction=0.25, image_size=160, contour_nodes=64
    )
    assert path.exists()
    stamp = path.stat().st_mtime_ns
    again = rep_fashion(root, per_category=4, rng=3, test_fraction=0.25, progress=False)
    assert path.stat().st_mtime_ns == stamp
    assert torch.equal(again.images, collection.images)
    assert torch.equal(again.test_index, collection.test_index)
    for a, b in zip(again.skeletons, collection.skeletons, strict=True):
        assert torch.equal(a.edge_index, b.edge_index) and torch.equal(a.pos, b.pos)
        assert torch.equal(a.path_points, b.path_points)
        assert torch.equal(a.path_sizes, b.path_sizes)
        assert a.num_nodes == b.num_nodes
    assert isinstance(GarmentCollection.load(path), GarmentCollection)


def test_other_seed_gives_other_garments(root, collection):
    other = rep_fashion(root, per_category=4, rng=4, test_fraction=0.25, progress=False)
    assert not torch.equal(other.images, collection.images)


def test_bad_parameters(root):
    with pytest.raises(ValueError, match="per_category"):
        rep_fashion(root, per_category=1)
    with pytest.raises(ValueError, match="test_fraction"):
        rep_fashion(root, per_category=4, test_fraction=1.0)
