"""The study's experiments on the synthetic Rep-fashion analogue: representations and the
structure x feature augmentation grid."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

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
from graphcloth.trials import Trial, TrialRunner
from robots.checks import ArgumentValueError

#: Score columns of a table row (percent).
SCORE_COLUMNS = ("linear_top1", "linear_top5", "knn_top1", "knn_top5")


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


def _size_json(size: ExperimentSize) -> dict[str, Any]:
    return json.loads(json.dumps(asdict(size)))


def _size_from_json(document: dict[str, Any]) -> ExperimentSize:
    """Inverse of :func:`_size_json` (JSON lists back to the configs' tuples)."""
    views = document["mvgrl"]["views"]
    views = ViewSpec(**{**views, "features": tuple(views["features"])})
    simclr = document["simclr"]
    return ExperimentSize(
        per_category=document["per_category"],
        mvgrl=MVGRLConfig(**{**document["mvgrl"], "views": views}),
        simclr=SimCLRConfig(**{**simclr, "widths": tuple(simclr["widths"])}),
        validation_fraction=document["validation_fraction"],
    )


def _collection_and_splits(config: dict[str, Any], seed: int):
    size = _size_from_json(config["size"])
    collection = rep_fashion(
        config["root"], per_category=size.per_category, rng=seed, progress=False
    )
    splits = evaluation_splits(collection, fraction=size.validation_fraction, rng=seed)
    return size, collection, splits


def representation_trial(config: dict[str, Any], seed: int) -> dict[str, object]:
    """One row of the representations table as a trial (:class:`graphcloth.trials.Trial`).

    Parameters
    ----------
    config : dict
        ``root`` (dataset cache folder), ``size`` (an :class:`ExperimentSize` as JSON),
        ``representation``, ``method`` (``"simclr"`` or ``"mvgrl"``) and ``input`` (an image
        kind or a graph kind), as in :data:`REPRESENTATIONS`.
    seed : int
        Seeds the dataset, the splits and training, as ``rng`` of
        :func:`representations_experiment`.
    """
    size, collection, splits = _collection_and_splits(config, seed)
    if config["method"] == "simclr":
        scores = simclr_scores(
            collection, config["input"], size.simclr, splits, rng=seed, progress=False
        )
    else:
        mvgrl = replace(size.mvgrl, views=DEFAULT_VIEWS)
        scores = mvgrl_scores(collection, config["input"], mvgrl, splits, rng=seed, progress=False)
    method = "SimCLR" if config["method"] == "simclr" else "MVGRL"
    return _row(config["representation"], method, scores)


def augmentation_trial(config: dict[str, Any], seed: int) -> dict[str, object]:
    """One cell of the augmentation grid as a trial: ``config`` has ``root``, ``size``,
    ``graph_kind``, ``structure`` and ``feature`` (names of :data:`STRUCTURE_ROWS` and
    :data:`FEATURE_COLUMNS`); ``seed`` as in :func:`representation_trial`."""
    size, collection, splits = _collection_and_splits(config, seed)
    spec = ViewSpec(
        structure=STRUCTURE_ROWS[config["structure"]], features=FEATURE_COLUMNS[config["feature"]]
    )
    scores = mvgrl_scores(
        collection, config["graph_kind"], replace(size.mvgrl, views=spec), splits,
        rng=seed, progress=False,
    )  # fmt: skip
    row = _row(f"{config['structure']} x {config['feature']}", "MVGRL", scores)
    return {"structure": config["structure"], "feature": config["feature"], **row}


def _failed_row(**names: object) -> dict[str, object]:
    return {**names, **dict.fromkeys(SCORE_COLUMNS, "failed")}


def representations_experiment(
    root: str | Path,
    size: ExperimentSize,
    *,
    rng: int = 0,
    progress: bool = True,
    out: str | Path | None = None,
    runner: TrialRunner | None = None,
) -> list[dict[str, object]]:
    """The table of 5 representations: method, top-1 / top-5 for linear evaluation and k-NN.

    ``rng`` is an integer seed: it names the dataset cache and seeds the splits and training.
    The dataset is built (or read from its cache under ``root``) here, then each
    representation is a trial (:func:`representation_trial`) recorded under ``out/trials``
    and run by ``runner`` (default: in this process; on Ray the workers must see ``root``).
    A failed trial's row reads ``"failed"`` in its score columns.
    """
    rep_fashion(root, per_category=size.per_category, rng=rng, progress=progress)
    trials = [
        Trial(
            key=f"{method}-{kind}",
            seed=rng,
            config={
                "root": str(root),
                "size": _size_json(size),
                "representation": name,
                "method": method,
                "input": kind,
            },
        )  # fmt: skip
        for name, method, kind in REPRESENTATIONS
    ]
    run = (runner or TrialRunner(progress=progress)).run(representation_trial, trials, out)
    return [
        _failed_row(representation=r.config["representation"], method=r.config["method"])
        if r.failed
        else r.outcome
        for r in run.records
    ]


def augmentations_experiment(
    root: str | Path,
    graph_kind: str,
    size: ExperimentSize,
    *,
    rng: int = 0,
    progress: bool = True,
    structures: Sequence[str] | None = None,
    features: Sequence[str] | None = None,
    out: str | Path | None = None,
    runner: TrialRunner | None = None,
) -> list[dict[str, object]]:
    """The structure x feature grid of MVGRL linear-evaluation accuracies on one graph kind.

    Leaf diffusion needs leaves, so it is left out on contour graphs. ``structures`` and
    ``features`` select rows and columns by their names (all by default). ``rng`` is an
    integer seed, as for :func:`representations_experiment`; each cell is a trial
    (:func:`augmentation_trial`), ``out`` and ``runner`` as there.
    """
    if graph_kind not in tuple(GraphKind):
        raise ArgumentValueError(f"graph kind must be 'skeleton' or 'contour', got {graph_kind!r}")
    rows_wanted = list(structures or STRUCTURE_ROWS)
    columns_wanted = list(features or FEATURE_COLUMNS)
    for name in rows_wanted:
        if name not in STRUCTURE_ROWS:
            raise ArgumentValueError(
                f"unknown structure row {name!r}; choose from {list(STRUCTURE_ROWS)}"
            )
    for name in columns_wanted:
        if name not in FEATURE_COLUMNS:
            raise ArgumentValueError(
                f"unknown feature column {name!r}; choose from {list(FEATURE_COLUMNS)}"
            )
    if graph_kind == GraphKind.CONTOUR:
        rows_wanted = [name for name in rows_wanted if STRUCTURE_ROWS[name] != "leaf"]
    rep_fashion(root, per_category=size.per_category, rng=rng, progress=progress)
    trials = [
        Trial(
            key=f"{graph_kind}-{STRUCTURE_ROWS[structure]}-"
            + ("+".join(FEATURE_COLUMNS[feature]) or "none"),
            seed=rng,
            config={
                "root": str(root),
                "size": _size_json(size),
                "graph_kind": str(graph_kind),
                "structure": structure,
                "feature": feature,
            },
        )  # fmt: skip
        for structure in rows_wanted
        for feature in columns_wanted
    ]
    run = (runner or TrialRunner(progress=progress)).run(augmentation_trial, trials, out)
    return [
        _failed_row(
            r,
            structure=r.config["structure"],
            feature=r.config["feature"],
            representation=f"{r.config['structure']} x {r.config['feature']}",
            method="MVGRL",
        )  # fmt: skip
        if r.failed
        else r.outcome
        for r in run.records
    ]


def _row(name: str, method: str, scores: Scores) -> dict[str, object]:
    return {
        "representation": name,
        "method": method,
        "linear_top1": round(100 * scores.linear.top1, 1),
        "linear_top5": round(100 * scores.linear.top5, 1),
        "knn_top1": round(100 * scores.knn.top1, 1),
        "knn_top5": round(100 * scores.knn.top5, 1),
    }
