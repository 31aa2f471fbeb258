"""The contrastive training loop shared by MVGRL and SimCLR: seeded epochs, checkpoints, resume.

Each epoch's batch order and augmentations come from a generator that depends only on
(seed, epoch), and a checkpoint is written after every epoch, so that a run resumed from its
checkpoint repeats the uninterrupted run exactly.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from graphcloth.learn.checkpoints import load_checkpoint, save_checkpoint
from graphcloth.randomness import as_seed

__all__ = ["EpochPlan", "TrainedModel", "epoch_generator", "train_epochs"]

#: Per epoch: the sample order, and the loss of a batch of sample indices.
EpochPlan = Callable[[int], tuple[Sequence[int], Callable[[list[int]], torch.Tensor]]]


@dataclass
class TrainedModel:
    """A trained model and its mean training loss per epoch."""

    model: torch.nn.Module
    losses: list[float]


def epoch_generator(rng: int, epoch: int) -> np.random.Generator:
    """Generator of one epoch; it depends only on (rng, epoch), so a resumed run repeats it.

    ``rng`` is the run's integer seed: a Generator has no state to restart an epoch from.
    """
    return np.random.default_rng([as_seed(rng, name="epoch_generator"), epoch])


def train_epochs(
    model: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    plan: EpochPlan,
    *,
    epochs: int,
    batch_size: int,
    record: dict[str, Any],
    checkpoint: str | Path | None,
    resume: bool,
    progress: bool,
    name: str,
) -> TrainedModel:
    """Train ``model`` for ``epochs`` epochs of mini-batches of ``batch_size`` samples.

    ``plan(epoch)`` gives the epoch's sample order and a function from a batch of indices to
    its loss. ``record`` describes the run (configuration and data); a checkpoint is resumed
    only if it was written for the same record. Batches of one sample are skipped: a lone
    sample has no negatives to contrast with.
    """
    start, losses = 0, []
    if checkpoint is not None and resume and Path(checkpoint).exists():
        resumed = load_checkpoint(checkpoint, model=model, optimizer=optimizer, config=record)
        start, losses = resumed.epoch, resumed.losses
    bar = tqdm(range(start, epochs), desc=name, disable=not progress)
    for epoch in bar:
        order, batch_loss = plan(epoch)
        model.train()
        total, count = 0.0, 0
        for first in range(0, len(order), batch_size):
            indices = [int(i) for i in order[first : first + batch_size]]
            if len(indices) < 2:
                continue
            loss = batch_loss(indices)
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
