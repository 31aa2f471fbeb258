"""MVGRL training loop: seeded, with a progress bar, checkpoints and resume."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.learn.distributed import data_parallel, gather_rows, shard, training_device
from graphcloth.learn.loop import TrainedModel, epoch_generator, sample_generator, train_epochs
from graphcloth.learn.losses import symmetric_local_global_jsd
from graphcloth.learn.mvgrl import MVGRL
from graphcloth.learn.views import TwoViewGraphs, ViewSpec, feature_transform
from graphcloth.randomness import as_seed
from robots.checks import ArgumentValueError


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


def mvgrl_model(config: MVGRLConfig, *, in_features: int, rng: int) -> MVGRL:
    """An MVGRL model with initial weights drawn from the integer seed ``rng``.

    The global torch generator is forked, so the caller's torch random state is unchanged.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(as_seed(rng, name="mvgrl_model"))
        return MVGRL(in_features, config.hidden, config.num_layers)


def train_mvgrl(
    views: TwoViewGraphs,
    config: MVGRLConfig,
    *,
    rng: int,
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
    rng : int
        Seed of the initial weights, batch order and feature augmentations. An integer (not a
        Generator): each epoch's order draws from ``(rng, epoch)`` and each graph's feature
        augmentation from ``(rng, epoch, graph index)``, so that a resumed run repeats the
        epochs of the uninterrupted one and N processes train as one (see
        :mod:`graphcloth.learn.distributed`; in a process group, call it on every process).
    checkpoint : path, optional
        Written after every epoch; with ``resume``, training continues from it if it exists.
    progress : bool
        Show a progress bar over epochs with the current loss.
    """
    if views.spec != config.views:
        raise ArgumentValueError(
            f"views were built for {views.spec}, but the config asks {config.views}"
        )
    if len(views) < 2:
        raise ArgumentValueError("MVGRL needs at least 2 graphs (negatives come from other graphs)")
    in_features = int(views.features[0].shape[1])
    device = training_device()
    model = mvgrl_model(config, in_features=in_features, rng=rng).to(device)
    network = data_parallel(model)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    # "seed" is the key older checkpoints were recorded with: keep it, so they still resume.
    record = {**config.as_dict(), "seed": rng, "in_features": in_features, "graphs": len(views)}
    # The epoch count is left out so that a finished run can be resumed to train longer.
    record.pop("epochs")
    sizes = torch.tensor([len(x) for x in views.features])

    def plan(epoch: int):
        def feature_of(index: int):
            return feature_transform(
                config.views.features,
                rng=sample_generator(rng, epoch, index),
                flip_probability=config.flip_probability,
            )

        def batch_loss(indices: list[int]) -> torch.Tensor:
            # This process's shard is encoded here; the loss is the whole batch's.
            local = views.batch(shard(indices), feature_of=feature_of).to(device)
            out = network(local)
            graph_of_node = torch.arange(len(indices)).repeat_interleave(sizes[indices])
            return symmetric_local_global_jsd(
                gather_rows(out.nodes_a),
                gather_rows(out.graphs_a),
                gather_rows(out.nodes_b),
                gather_rows(out.graphs_b),
                graph_of_node.to(device),
            )

        return epoch_generator(rng, epoch).permutation(len(views)), batch_loss

    return train_epochs(
        model,
        optimizer,
        plan,
        epochs=config.epochs,
        batch_size=config.batch_size,
        record=record,
        checkpoint=checkpoint,
        resume=resume,
        progress=progress,
        name="mvgrl",
    ).on_cpu()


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
