"""Evaluation of frozen embeddings: linear evaluation protocol and k-NN, top-1 and top-5.

Hyper-parameters (L2 strength, k) are chosen on a validation split only; the test split is used
once, for the reported accuracy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize
import torch
import torch.nn.functional as F

from graphcloth.randomness import as_generator
from robots.checks import ArgumentValueError


@dataclass(frozen=True)
class EvaluationResult:
    """Test accuracies (fractions in [0, 1]) and the validation-selected hyper-parameter."""

    top1: float
    top5: float
    selected: float
    validation_top1: float


def top_k_accuracy(scores: torch.Tensor, labels: torch.Tensor, *, k: int) -> float:
    """Share of rows whose label is among the ``k`` highest scores (ties broken by index)."""
    if scores.shape[0] != labels.shape[0]:
        raise ArgumentValueError("scores and labels must have the same number of rows")
    k = min(k, scores.shape[1])
    best = scores.topk(k, dim=1).indices
    return float((best == labels.unsqueeze(1)).any(dim=1).float().mean())


def _check_split(embeddings: np.ndarray, labels: np.ndarray, name: str) -> None:
    if embeddings.ndim != 2 or len(embeddings) == 0:
        raise ArgumentValueError(f"{name} embeddings must be a non-empty (N, D) array")
    if len(labels) != len(embeddings):
        raise ArgumentValueError(f"{name}: {len(embeddings)} embeddings but {len(labels)} labels")
    if not np.all(np.isfinite(embeddings)):
        raise ArgumentValueError(f"{name} embeddings contain NaN or infinite values")


def _standardise(train: np.ndarray, *others: np.ndarray) -> list[torch.Tensor]:
    mean = train.mean(axis=0)
    std = train.std(axis=0)
    std = np.where(std > 1e-12, std, 1.0)
    return [torch.from_numpy((a - mean) / std).to(torch.float64) for a in (train, *others)]


def _fit_logistic(
    features: torch.Tensor, labels: torch.Tensor, num_classes: int, l2: float
) -> torch.Tensor:
    """Multinomial logistic regression (weights with a bias row), L-BFGS on the exact gradient.

    Minimises ``mean cross-entropy + l2 * ||W||^2`` (the bias is not penalised).
    """
    design = np.concatenate([features.numpy(), np.ones((len(features), 1))], axis=1)
    onehot = np.eye(num_classes)[labels.numpy()]
    shape = (design.shape[1], num_classes)

    def objective(flat: np.ndarray) -> tuple[float, np.ndarray]:
        weights = flat.reshape(shape)
        logits = design @ weights
        logits -= logits.max(axis=1, keepdims=True)
        log_norm = np.log(np.exp(logits).sum(axis=1, keepdims=True))
        log_prob = logits - log_norm
        loss = -(onehot * log_prob).sum() / len(design) + l2 * np.sum(weights[:-1] ** 2)
        gradient = design.T @ (np.exp(log_prob) - onehot) / len(design)
        gradient[:-1] += 2 * l2 * weights[:-1]
        return float(loss), gradient.ravel()

    result = scipy.optimize.minimize(
        objective,
        np.zeros(np.prod(shape)),
        jac=True,
        method="L-BFGS-B",
        options={"maxiter": 500},
    )
    return torch.from_numpy(result.x.reshape(shape))


def _logits(weights: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
    ones = torch.ones(len(features), 1, dtype=torch.float64)
    return torch.cat([features, ones], dim=1) @ weights


def _prepared(
    train: tuple[np.ndarray, np.ndarray],
    validation: tuple[np.ndarray, np.ndarray],
    test: tuple[np.ndarray, np.ndarray],
) -> tuple[int, list[torch.Tensor], tuple[torch.Tensor, ...]]:
    """Checked splits: the class count, standardised embeddings and label tensors."""
    for name, (embeddings, labels) in zip(
        ("train", "validation", "test"), (train, validation, test), strict=True
    ):
        _check_split(np.asarray(embeddings), np.asarray(labels), name)
    num_classes = int(max(np.max(train[1]), np.max(validation[1]), np.max(test[1]))) + 1
    embeddings = _standardise(*(np.asarray(s[0], np.float64) for s in (train, validation, test)))
    labels = tuple(
        torch.as_tensor(np.asarray(s[1]), dtype=torch.long) for s in (train, validation, test)
    )
    return num_classes, embeddings, labels


def linear_evaluation(
    train: tuple[np.ndarray, np.ndarray],
    validation: tuple[np.ndarray, np.ndarray],
    test: tuple[np.ndarray, np.ndarray],
    *,
    l2_grid: Sequence[float] = (1e-4, 1e-3, 1e-2, 1e-1),
) -> EvaluationResult:
    """Logistic regression on standardised frozen embeddings.

    Each split is ``(embeddings (N, D), labels (N,) int)``. The L2 strength is the one with the
    best validation top-1; the classifier fitted on the train split with it is scored on test.
    """
    num_classes, (train_x, val_x, test_x), (train_y, val_y, test_y) = _prepared(
        train, validation, test
    )
    best = None
    for l2 in l2_grid:
        weights = _fit_logistic(train_x, train_y, num_classes, l2)
        score = top_k_accuracy(_logits(weights, val_x), val_y, k=1)
        if best is None or score > best[0]:
            best = (score, l2, weights)
    score, l2, weights = best
    test_logits = _logits(weights, test_x)
    return EvaluationResult(
        top1=top_k_accuracy(test_logits, test_y, k=1),
        top5=top_k_accuracy(test_logits, test_y, k=5),
        selected=l2,
        validation_top1=score,
    )


def _knn_scores(
    reference: torch.Tensor,
    reference_labels: torch.Tensor,
    queries: torch.Tensor,
    k: int,
    num_classes: int,
) -> torch.Tensor:
    """Class scores: cosine similarities of the ``k`` nearest references, summed per class."""
    similarity = F.normalize(queries, dim=1) @ F.normalize(reference, dim=1).t()
    k = min(k, reference.shape[0])
    values, indices = similarity.topk(k, dim=1)
    scores = torch.zeros(len(queries), num_classes, dtype=similarity.dtype)
    # Shift similarities to be positive so that a farther neighbour never lowers a class score.
    scores.scatter_add_(1, reference_labels[indices], values + 1.0)
    return scores


def knn_evaluation(
    train: tuple[np.ndarray, np.ndarray],
    validation: tuple[np.ndarray, np.ndarray],
    test: tuple[np.ndarray, np.ndarray],
    *,
    k_grid: Sequence[int] = (1, 5, 10, 20),
) -> EvaluationResult:
    """Cosine k-nearest-neighbour classifier on frozen embeddings; ``k`` chosen on validation."""
    num_classes, (train_x, val_x, test_x), (train_y, val_y, test_y) = _prepared(
        train, validation, test
    )
    best = None
    for k in k_grid:
        score = top_k_accuracy(_knn_scores(train_x, train_y, val_x, k, num_classes), val_y, k=1)
        if best is None or score > best[0]:
            best = (score, k)
    score, k = best
    test_scores = _knn_scores(train_x, train_y, test_x, k, num_classes)
    return EvaluationResult(
        top1=top_k_accuracy(test_scores, test_y, k=1),
        top5=top_k_accuracy(test_scores, test_y, k=5),
        selected=float(k),
        validation_top1=score,
    )


@dataclass(frozen=True)
class ValidationSplit:
    """Sorted int64 indices of the train and validation parts of a split."""

    train: np.ndarray
    validation: np.ndarray


def split_validation(
    labels: np.ndarray, *, fraction: float, rng: int | np.random.Generator
) -> ValidationSplit:
    """Stratified split of indices ``0..N-1`` into train and validation parts.

    Parameters
    ----------
    labels : (N,) array
        Class of each sample.
    fraction : float in (0, 1)
        Share of each class in the validation part (at least one sample per class).
    rng : int or numpy.random.Generator
        Seed (the same integer gives the same split) or a Generator that is advanced.
    """
    if not 0.0 < fraction < 1.0:
        raise ArgumentValueError(f"validation fraction must be in (0, 1), got {fraction}")
    rng = as_generator(rng, name="split_validation")
    labels = np.asarray(labels)
    train, validation = [], []
    for label in np.unique(labels):
        members = rng.permutation(np.flatnonzero(labels == label))
        count = max(1, int(round(fraction * len(members))))
        validation.extend(members[:count].tolist())
        train.extend(members[count:].tolist())
    return ValidationSplit(
        np.sort(np.array(train, np.int64)), np.sort(np.array(validation, np.int64))
    )
