"""The study's experiments on the synthetic Rep-fashion analogue: representations and the
structure x feature augmentation grid."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from graphcloth.datasets.collection import GarmentCollection
from graphcloth.datasets.synthetic_rep_fashion import rep_fashion
from graphcloth.graphs import GraphKind
from graphcloth.learn.evaluation import (
    EvaluationResult,
    knn_evaluation,
    linear_evaluation,
    split_validation,
)
from graphcloth.learn.mvgrl_training import MVGRLConfig, embed_graphs, graph_views, train_mvgrl
from graphcloth.learn.simclr_training import SimCLRConfig, embed_images, image_inputs, train_simclr
from graphcloth.learn.views import ViewSpec


@dataclass(frozen=True)
class ExperimentSize:
    """Dataset and training sizes of an experiment run."""

    per_category: int
    mvgrl: MVGRLConfig
    simclr: SimCLRConfig
    validation_fraction: float = 0.2


QUICK = ExperimentSize(
    per_category=30,
    mvgrl=MVGRLConfig(epochs=15, batch_size=32),
    simclr=SimCLRConfig(image_size=48, widths=(16, 32, 64), epochs=8, batch_size=64),
)
FULL = ExperimentSize(
    per_category=200,
    mvgrl=MVGRLConfig(epochs=60, batch_size=64, hidden=128, num_layers=4),
    simclr=SimCLRConfig(image_size=96, epochs=60, batch_size=128),
)

# The study's best view assignment: diffusion on one view, perturbation + flips on the other.
DEFAULT_VIEWS = ViewSpec(structure="ppr", features=("perturb", "hflip"))

STRUCTURE_ROWS = {"None": "none", "Diffusion": "ppr", "Leaf diffusion": "leaf"}
FEATURE_COLUMNS = {
    "None": (),
    "Perturb": ("perturb",),
    "H flip": ("hflip",),
    "V flip": ("vflip",),
    "Perturb + H flip": ("perturb", "hflip"),
    "Perturb + V flip": ("perturb", "vflip"),
    "H flip + V flip": ("hflip", "vflip"),
    "Perturb + H + V flip": ("perturb", "hflip", "vflip"),
}


@dataclass(frozen=True)
class Scores:
    """Linear-evaluation and k-NN test accuracies of one representation."""

    linear: EvaluationResult
    knn: EvaluationResult


@dataclass(frozen=True)
class Splits:
    """Sample indices of the train, validation (taken from train) and test splits."""

    train: np.ndarray
    validation: np.ndarray
    test: np.ndarray
    labels: np.ndarray


def evaluation_splits(
    collection: GarmentCollection, *, fraction: float, rng: int | np.random.Generator
) -> Splits:
    """Train / validation / test indices; validation is a stratified part of the train split.

    ``rng`` (a seed or a Generator) draws the validation part.
    """
    labels = collection.labels.numpy()
    train = collection.train_index.numpy()
    inner = split_validation(labels[train], fraction=fraction, rng=rng)
    return Splits(
        train[inner.train], train[inner.validation], collection.test_index.numpy(), labels
    )


def score_embeddings(embeddings: np.ndarray, splits: Splits) -> Scores:
    """Linear evaluation and k-NN of embeddings (S, D) on the given splits."""

    def part(index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return embeddings[index], splits.labels[index]

    parts = (part(splits.train), part(splits.validation), part(splits.test))
    return Scores(linear=linear_evaluation(*parts), knn=knn_evaluation(*parts))


def mvgrl_scores(
    collection: GarmentCollection,
    graph_kind: str,
    config: MVGRLConfig,
    splits: Splits,
    *,
    rng: int,
    progress: bool,
) -> Scores:
    """Train MVGRL on all graphs of the collection (no labels used) and score its embeddings.

    ``rng`` is the integer seed of the training run (see :func:`train_mvgrl`).
    """
    views = graph_views(collection.graphs(graph_kind), config, progress=progress)
    trained = train_mvgrl(views, config, rng=rng, progress=progress)
    return score_embeddings(embed_graphs(trained.model, views), splits)


def simclr_scores(
    collection: GarmentCollection,
    input_kind: str,
    config: SimCLRConfig,
    splits: Splits,
    *,
    rng: int,
    progress: bool,
) -> Scores:
    """Train SimCLR on all images of the collection (no labels used) and score its features.

    ``rng`` is the integer seed of the training run (see :func:`train_simclr`).
    """
    inputs = image_inputs(collection.images, collection.masks, input_kind, size=config.image_size)
    trained = train_simclr(inputs, config, rng=rng, progress=progress)
    return score_embeddings(embed_images(trained.model, inputs), splits)


REPRESENTATIONS = (
    ("Masked RGB", "simclr", "masked"),
    ("Binary", "simclr", "binary"),
    ("Raw RGB", "simclr", "rgb"),
    ("Skeleton graph", "mvgrl", "skeleton"),
    ("Contour graph", "mvgrl", "contour"),
)


def representations_experiment(
    root: str | Path, size: ExperimentSize, *, rng: int = 0, progress: bool = True
) -> list[dict[str, object]]:
    """The table of 5 representations: method, top-1 / top-5 for linear evaluation and k-NN.

    ``rng`` is an integer seed: it names the dataset cache and seeds the splits and training.
    """
    collection = rep_fashion(root, per_category=size.per_category, rng=rng, progress=progress)
    splits = evaluation_splits(collection, fraction=size.validation_fraction, rng=rng)
    mvgrl_config = replace(size.mvgrl, views=DEFAULT_VIEWS)
    rows = []
    for name, method, kind in REPRESENTATIONS:
        if method == "simclr":
            scores = simclr_scores(
                collection, kind, size.simclr, splits, rng=rng, progress=progress
            )
        else:
            scores = mvgrl_scores(
                collection, kind, mvgrl_config, splits, rng=rng, progress=progress
            )
        rows.append(_row(name, "SimCLR" if method == "simclr" else "MVGRL", scores))
    return rows


def augmentations_experiment(
    root: str | Path,
    graph_kind: str,
    size: ExperimentSize,
    *,
    rng: int = 0,
    progress: bool = True,
    structures: Sequence[str] | None = None,
    features: Sequence[str] | None = None,
) -> list[dict[str, object]]:
    """The structure x feature grid of MVGRL linear-evaluation accuracies on one graph kind.

    Leaf diffusion needs leaves, so it is left out on contour graphs. ``structures`` and
    ``features`` select rows and columns by their names (all by default). ``rng`` is an
    integer seed, as for :func:`representations_experiment`.
    """
    if graph_kind not in tuple(GraphKind):
        raise ValueError(f"graph kind must be 'skeleton' or 'contour', got {graph_kind!r}")
    rows_wanted = list(structures or STRUCTURE_ROWS)
    columns_wanted = list(features or FEATURE_COLUMNS)
    for name in rows_wanted:
        if name not in STRUCTURE_ROWS:
            raise ValueError(f"unknown structure row {name!r}; choose from {list(STRUCTURE_ROWS)}")
    for name in columns_wanted:
        if name not in FEATURE_COLUMNS:
            raise ValueError(
                f"unknown feature column {name!r}; choose from {list(FEATURE_COLUMNS)}"
            )
    if graph_kind == GraphKind.CONTOUR:
        rows_wanted = [name for name in rows_wanted if STRUCTURE_ROWS[name] != "leaf"]
    collection = rep_fashion(root, per_category=size.per_category, rng=rng, progress=progress)
    splits = evaluation_splits(collection, fraction=size.validation_fraction, rng=rng)
    rows = []
    for structure_name in rows_wanted:
        for feature_name in columns_wanted:
            spec = ViewSpec(
                structure=STRUCTURE_ROWS[structure_name], features=FEATURE_COLUMNS[feature_name]
            )
            config = replace(size.mvgrl, views=spec)
            scores = mvgrl_scores(
                collection, graph_kind, config, splits, rng=rng, progress=progress
            )
            row = _row(f"{structure_name} x {feature_name}", "MVGRL", scores)
            rows.append({"structure": structure_name, "feature": feature_name, **row})
    return rows


def _row(name: str, method: str, scores: Scores) -> dict[str, object]:
    return {
        "representation": name,
        "method": method,
        "linear_top1": round(100 * scores.linear.top1, 1),
        "linear_top5": round(100 * scores.linear.top5, 1),
        "knn_top1": round(100 * scores.knn.top1, 1),
        "knn_top5": round(100 * scores.knn.top5, 1),
    }
