"""MVGRL training loop: seeded, with a progress bar, checkpoints and resume."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch_geometric.data import Data
from tqdm import tqdm

from graphcloth.learn.checkpoints import load_checkpoint, save_checkpoint
from graphcloth.learn.mvgrl import MVGRL
from graphcloth.learn.views import TwoViewGraphs, ViewSpec, feature_transform


@dataclass(frozen=True)
class MVGRLConfig:
    """MVGRL training settings (widths, optimisation, views)."""

    hidden: int = 64
    num_layers: int = 3
    epochs: int = 20
    batch_size: int = 64
    lr: float = 1e-3
    top_k: int = 16
    flip_probability: float = 0.5
    views: ViewSpec = field(default_factory=ViewSpec)

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass
class TrainedModel:
    """A trained model and its mean training loss per epoch."""

    model: torch.nn.Module
    losses: list[float]


def epoch_generator(seed: int, epoch: int) -> np.random.Generator:
    """Generator of one epoch; it depends only on (seed, epoch), so a resumed run repeats it."""
    return np.random.default_rng([seed, epoch])


def mvgrl_model(config: MVGRLConfig, *, in_features: int, seed: int) -> MVGRL:
    """An MVGRL model with seeded initial weights."""
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        return MVGRL(in_features, config.hidden, config.num_layers)


def train_mvgrl(
    views: TwoViewGraphs,
    config: MVGRLConfig,
    *,
    seed: int,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
) -> TrainedModel:
    """Train MVGRL on pre-computed view pairs.

    Parameters
    ----------
    views : TwoViewGraphs
        Built with ``config.views`` (its structure views are computed once, before training).
    config : MVGRLConfig
    seed : int
        Fixes the initial weights, batch order and feature augmentations.
    checkpoint : path, optional
        Written after every epoch; with ``resume``, training continues from it if it exists.
    progress : bool
        Show a progress bar over epochs with the current loss.
    """
    if views.spec != config.views:
        raise ValueError(f"views were built for {views.spec}, but the config asks {config.views}")
    if len(views) < 2:
        raise ValueError("MVGRL needs at least 2 graphs (negatives come from other graphs)")
    in_features = int(views.features[0].shape[1])
    model = mvgrl_model(config, in_features=in_features, seed=seed)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    record = {**config.as_dict(), "seed": seed, "in_features": in_features, "graphs": len(views)}
    # The epoch count is left out so that a finished run can be resumed to train longer.
    record.pop("epochs")
    start, losses = 0, []
    if checkpoint is not None and resume and Path(checkpoint).exists():
        start, losses = load_checkpoint(checkpoint, model=model, optimizer=optimizer, config=record)
    bar = tqdm(range(start, config.epochs), desc="mvgrl", disable=not progress)
    for epoch in bar:
        rng = epoch_generator(seed, epoch)
        feature = feature_transform(
            config.views.features, rng=rng, flip_probability=config.flip_probability
        )
        order = rng.permutation(len(views))
        model.train()
        total, count = 0.0, 0
        for start_index in range(0, len(order), config.batch_size):
            indices = order[start_index : start_index + config.batch_size]
            if len(indices) < 2:  # a lone sample has no negatives to contrast with
                continue
            batch = views.batch(indices.tolist(), feature=feature)
            loss = model.loss(batch)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(indices)
            count += len(indices)
        losses.append(total / count)
        bar.set_postfix(loss=f"{losses[-1]:.4f}")
        if checkpoint is not None:
            save_checkpoint(
                checkpoint,
                model=model,
                optimizer=optimizer,
                epoch=epoch + 1,
                losses=losses,
                config=record,
            )
    return TrainedModel(model=model, losses=losses)


@torch.no_grad()
def embed_graphs(model: MVGRL, views: TwoViewGraphs, *, batch_size: int = 256) -> np.ndarray:
    """Graph embeddings (S, hidden) of every graph, without feature augmentation."""
    model.eval()
    chunks = []
    for start in range(0, len(views), batch_size):
        indices = list(range(start, min(start + batch_size, len(views))))
        chunks.append(model.embed(views.batch(indices)).numpy())
    return np.concatenate(chunks)


def graph_views(graphs: Sequence[Data], config: MVGRLConfig, *, progress: bool) -> TwoViewGraphs:
    """The view pairs of ``graphs`` for ``config`` (structure views computed here, once)."""
    return TwoViewGraphs(graphs, config.views, top_k=config.top_k, progress=progress)
