"""Linear evaluation and k-NN: accuracy, top-5 and validation-only model selection."""

import numpy as np
import pytest
import torch

from graphcloth.learn.evaluation import (
    knn_evaluation,
    linear_evaluation,
    split_validation,
    top_k_accuracy,
)


def test_top_k_accuracy_by_hand():
    scores = torch.tensor([[0.1, 0.7, 0.2], [0.5, 0.3, 0.2], [0.2, 0.3, 0.5]])
    labels = torch.tensor([1, 2, 0])
    assert top_k_accuracy(scores, labels, k=1) == pytest.approx(1 / 3)
    assert top_k_accuracy(scores, labels, k=2) == pytest.approx(1 / 3)
    assert top_k_accuracy(scores, labels, k=3) == 1.0


def test_separable_embeddings_are_classified():
    rng = np.random.default_rng(9)
    centres = rng.normal(0, 4, size=(6, 5))

    def split(n, seed):
        labels = np.repeat(np.arange(6), n)
        return centres[labels] + np.random.default_rng(seed).normal(
            0, 0.3, (len(labels), 5)
        ), labels

    train, validation, test = split(20, 0), split(5, 1), split(10, 2)
    linear = linear_evaluation(train, validation, test)
    knn = knn_evaluation(train, validation, test)
    assert linear.top1 == 1.0 and linear.top5 == 1.0
    assert knn.top1 == 1.0


def test_random_embeddings_score_near_chance():
    rng = np.random.default_rng(0)

    def split(n):
        return rng.normal(size=(n, 8)), rng.integers(0, 6, n)

    result = linear_evaluation(split(120), split(60), split(300))
    assert result.top1 < 0.3 and result.top5 > 0.6


def test_selection_uses_validation_not_test():
    rng = np.random.default_rng(1)
    centres = rng.normal(0, 1, size=(4, 6))

    def split(n, seed):
        labels = np.repeat(np.arange(4), n)
        return centres[labels] + np.random.default_rng(seed).normal(
            0, 1.0, (len(labels), 6)
        ), labels

    train, validation, test = split(15, 0), split(8, 1), split(10, 2)
    shuffled_test = (test[0], np.random.default_rng(5).permutation(test[1]))
    for evaluate in (linear_evaluation, knn_evaluation):
        assert (
            evaluate(train, validation, test).selected
            == evaluate(train, validation, shuffled_test).selected
        )


def test_validation_split_is_stratified_and_seeded():
    labels = np.repeat(np.arange(3), 10)
    split = split_validation(labels, fraction=0.2, rng=0)
    train, validation = split.train, split.validation
    assert np.all(np.bincount(labels[validation]) == 2)
    assert len(np.intersect1d(train, validation)) == 0 and len(train) + len(validation) == 30
    again = split_validation(labels, fraction=0.2, rng=0)
    assert np.array_equal(again.validation, validation)
    # A Generator is accepted and advanced: the same stream as the seed it was made from.
    generator = np.random.default_rng(0)
    assert np.array_equal(
        split_validation(labels, fraction=0.2, rng=generator).validation, validation
    )
    other = split_validation(labels, fraction=0.2, rng=generator).validation
    assert not np.array_equal(other, validation)


def test_bad_inputs():
    good = (np.zeros((4, 2)), np.array([0, 1, 0, 1]))
    with pytest.raises(ValueError, match="NaN"):
        linear_evaluation(good, good, (np.full((4, 2), np.nan), good[1]))
    with pytest.raises(ValueError, match="labels"):
        knn_evaluation(good, good, (np.zeros((3, 2)), good[1]))
