"""The category classifier: the shipped weights, saving and loading, training, bad files."""

import numpy as np
import pytest

from graphcloth.category import (
    DEFAULT_WEIGHTS,
    MaskClassifier,
    load_classifier,
    train_classifier,
    training_views,
)
from graphcloth.garments.states import LYING_CATEGORIES


def test_the_shipped_classifier_is_small_and_knows_every_category():
    assert DEFAULT_WEIGHTS.stat().st_size < 4_000_000
    classifier = load_classifier()
    assert classifier.categories == LYING_CATEGORIES
    views, labels = training_views(("towel", "trousers"), n_per_category=2, rng=123_456)
    p = classifier.probabilities(views)
    assert p.shape == (len(views), len(LYING_CATEGORIES), 5)
    np.testing.assert_allclose(p.sum(axis=(1, 2)), 1.0, rtol=1e-5)
    # Labels count category-major over the categories asked for: towel first here.
    assert set(labels.tolist()) == set(range(10))


# Three epochs do not converge; that is not the point here.
@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_training_is_seeded_and_round_trips_through_safetensors(tmp_path):
    options = dict(n_per_category=2, hidden=(8,), max_epochs=3)
    first = train_classifier(rng=5, **options)
    again = train_classifier(rng=5, **options)
    for a, b in zip(first.weights, again.weights, strict=True):
        np.testing.assert_array_equal(a, b)
    first.save(tmp_path / "c.safetensors")
    loaded = load_classifier(tmp_path / "c.safetensors")
    assert isinstance(loaded, MaskClassifier) and loaded.categories == first.categories
    views = np.random.default_rng(0).random((3, 32, 32), dtype=np.float32)
    np.testing.assert_allclose(loaded.probabilities(views), first.probabilities(views))


def test_bad_weight_files_and_options(tmp_path):
    from safetensors.numpy import save_file

    with pytest.raises(FileNotFoundError, match="no classifier weights"):
        load_classifier(tmp_path / "missing.safetensors")
    save_file({"weight_0": np.zeros((2, 2), np.float32)}, str(tmp_path / "other.safetensors"))
    with pytest.raises(ValueError, match="not a category classifier"):
        load_classifier(tmp_path / "other.safetensors")
    with pytest.raises(ValueError, match="n_per_category"):
        train_classifier(rng=0, n_per_category=0)
