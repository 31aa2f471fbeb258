"""SimCLR baselines on RGB, masked RGB and binary garment images."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from graphcloth.learn.distributed import (
    data_parallel,
    gather_rows,
    shard,
    share_batch_norm,
    training_device,
    world,
)
from graphcloth.learn.image_augment import SimCLRAugment
from graphcloth.learn.loop import TrainedModel, epoch_generator, sample_generator, train_epochs
from graphcloth.learn.losses import nt_xent
from graphcloth.learn.resnet import SimCLRModel
from graphcloth.randomness import as_seed
from robots.checks import ArgumentValueError

INPUTS = ("rgb", "masked", "binary")


@dataclass(frozen=True)
class SimCLRConfig:
    """SimCLR training settings; images are resized to ``image_size`` before augmentation."""

    image_size: int = 64
    widths: tuple[int, ...] = (32, 64, 128)
    projection: int = 64
    epochs: int = 20
    batch_size: int = 64
    lr: float = 1e-3
    temperature: float = 0.5

    def as_dict(self) -> dict:
        return asdict(self)


def image_inputs(
    images: torch.Tensor, masks: torch.Tensor, kind: str, *, size: int
) -> torch.Tensor:
    """Float network inputs (S, C, size, size) in [0, 1] from uint8 images and bool masks.

    kind : "rgb" (C = 3), "masked" (RGB with the background zeroed, C = 3) or "binary" (C = 1).
    """
    if kind == "rgb":
        tensor = images.permute(0, 3, 1, 2).float() / 255.0
    elif kind == "masked":
        tensor = (images * masks.unsqueeze(-1)).permute(0, 3, 1, 2).float() / 255.0
    elif kind == "binary":
        tensor = masks.unsqueeze(1).float()
    else:
        raise ArgumentValueError(f"unknown image input {kind!r}; choose from {', '.join(INPUTS)}")
    if tensor.shape[-1] != size or tensor.shape[-2] != size:
        tensor = F.interpolate(tensor, size=(size, size), mode="bilinear", antialias=True)
    return tensor.clamp(0.0, 1.0)


def simclr_model(config: SimCLRConfig, *, in_channels: int, rng: int) -> SimCLRModel:
    """A SimCLR model with initial weights drawn from the integer seed ``rng``.

    The global torch generator is forked, so the caller's torch random state is unchanged.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(as_seed(rng, name="simclr_model"))
        return SimCLRModel(in_channels, config.widths, config.projection)


class TwoViews(nn.Module):
    """Both views through ``model`` in one call (DistributedDataParallel wants one forward
    per backward)."""

    def __init__(self, model: SimCLRModel) -> None:
        super().__init__()
        self.model = model

    def forward(
        self, first: torch.Tensor, second: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        return self.model(first), self.model(second)


def image_generator(rng: int, epoch: int, index: int) -> torch.Generator:
    """The torch generator of image ``index``'s two views in ``epoch``."""
    seed = int(sample_generator(rng, epoch, index).integers(2**62))
    return torch.Generator().manual_seed(seed)


def train_simclr(
    inputs: torch.Tensor,
    config: SimCLRConfig,
    *,
    rng: int,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
) -> TrainedModel:
    """Train a SimCLR model with NT-Xent on ``inputs`` (S, C, H, W) from :func:`image_inputs`.

    ``rng`` is an integer seed: the initial weights come from it, each epoch's batch order
    from (rng, epoch) and each image's augmentations from (rng, epoch, image index), so a run
    resumed from its checkpoint repeats the uninterrupted run and N processes train as one
    (batch norm statistics shared over processes; see :mod:`graphcloth.learn.distributed`).
    """
    if inputs.dim() != 4 or inputs.shape[0] < 2:
        raise ArgumentValueError(f"inputs must be (S >= 2, C, H, W), got {tuple(inputs.shape)}")
    model = simclr_model(config, in_channels=inputs.shape[1], rng=rng)
    if world()[1] > 1:
        share_batch_norm(model)
    device = training_device()
    model.to(device)
    network = data_parallel(TwoViews(model))
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    augment = SimCLRAugment(output_size=config.image_size)
    # "seed" is the key older checkpoints were recorded with: keep it, so they still resume.
    record = {**config.as_dict(), "seed": rng, "inputs": list(inputs.shape)}
    # The epoch count is left out so that a finished run can be resumed to train longer.
    record.pop("epochs")

    def plan(epoch: int):
        def batch_loss(indices: list[int]) -> torch.Tensor:
            local = shard(indices)
            generators = [image_generator(rng, epoch, index) for index in local]
            images = inputs[local]
            first = augment(images, rng=generators).to(device)
            second = augment(images, rng=generators).to(device)
            first, second = network(first, second)
            return nt_xent(gather_rows(first), gather_rows(second), temperature=config.temperature)

        return epoch_generator(rng, epoch).permutation(len(inputs)), batch_loss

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
        name="simclr",
    ).on_cpu()


@torch.no_grad()
def embed_images(model: SimCLRModel, inputs: torch.Tensor, *, batch_size: int = 256) -> np.ndarray:
    """Encoder features (S, D) of un-augmented inputs, in eval mode."""
    model.eval()
    chunks = [
        model.encoder(inputs[first : first + batch_size]).numpy()
        for first in range(0, len(inputs), batch_size)
    ]
    return np.concatenate(chunks)
