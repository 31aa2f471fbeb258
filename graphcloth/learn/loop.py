"""The contrastive training loop shared by MVGRL and SimCLR: seeded epochs, checkpoints, resume.

Each epoch's batch order comes from a generator that depends only on (seed, epoch), each
sample's augmentations from one that depends only on (seed, epoch, sample index), and a
checkpoint is written after every epoch, so that a run resumed from its checkpoint repeats
the uninterrupted run exactly. In a process group (:mod:`graphcloth.learn.distributed`) every
process runs the same loop over the same global batches; rank 0 alone shows progress and
writes the checkpoints.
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
from graphcloth.learn.distributed import check_batches, is_main_process
from graphcloth.randomness import as_seed

__all__ = ["EpochPlan", "TrainedModel", "epoch_generator", "sample_generator", "train_epochs"]

#: Per epoch: the sample order, and the loss of a batch of sample indices.
EpochPlan = Callable[[int], tuple[Sequence[int], Callable[[list[int]], torch.Tensor]]]


@dataclass
class TrainedModel:
    """A trained model and its mean training loss per epoch."""

    model: torch.nn.Module
    losses: list[float]

    def on_cpu(self) -> TrainedModel:
        """The same, with the model moved to the CPU (where embedding and saving happen)."""
        return TrainedModel(model=self.model.cpu(), losses=self.losses)


def epoch_generator(rng: int, epoch: int) -> np.random.Generator:
    """Generator of one epoch; it depends only on (rng, epoch), so a resumed run repeats it.

    ``rng`` is the run's integer seed: a Generator has no state to restart an epoch from.
    """
    return np.random.default_rng([as_seed(rng, name="epoch_generator"), epoch])


def sample_generator(rng: int, epoch: int, index: int) -> np.random.Generator:
    """Generator of one sample's augmentations in one epoch, from (rng, epoch, index) only.

    A sample's views are then the same whichever batch, shard or process it lands in.
    """
    return np.random.default_rng([as_seed(rng, name="sample_generator"), epoch, index, 1])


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
    sample has no negatives to contrast with. In a process group, ``model`` is the plain
    module (its DistributedDataParallel wrapper is the plan's business), every batch must
    give each process a sample (see :func:`~graphcloth.learn.distributed.check_batches`),
    and the returned losses are the global batches' on every process.
    """
    main = is_main_process()
    start, losses = 0, []
    if checkpoint is not None and resume and Path(checkpoint).exists():
        resumed = load_checkpoint(checkpoint, model=model, optimizer=optimizer, config=record)
        start, losses = resumed.epoch, resumed.losses
    bar = tqdm(range(start, epochs), desc=name, disable=not (progress and main))
    for epoch in bar:
        order, batch_loss = plan(epoch)
        check_batches(len(order), batch_size)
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
        if checkpoint is not None and main:
            save_checkpoint(
                checkpoint,
                model=model,
                optimizer=optimizer,
                epoch=epoch + 1,
                losses=losses,
                config=record,
            )
    return TrainedModel(model=model, losses=losses)
