"""SimCLR baselines on RGB, masked RGB and binary garment images."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from graphcloth.learn.image_augment import SimCLRAugment
from graphcloth.learn.loop import TrainedModel, epoch_generator, train_epochs
from graphcloth.learn.losses import nt_xent
from graphcloth.learn.resnet import SimCLRModel
from graphcloth.randomness import as_seed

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
        raise ValueError(f"unknown image input {kind!r}; choose from {', '.join(INPUTS)}")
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

    ``rng`` is an integer seed: the initial weights come from it, and the batch order and
    augmentations of each epoch depend only on (rng, epoch), so a run resumed from its
    checkpoint repeats the uninterrupted run.
    """
    if inputs.dim() != 4 or inputs.shape[0] < 2:
        raise ValueError(f"inputs must be (S >= 2, C, H, W), got {tuple(inputs.shape)}")
    model = simclr_model(config, in_channels=inputs.shape[1], rng=rng)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    augment = SimCLRAugment(output_size=config.image_size)
    # "seed" is the key older checkpoints were recorded with: keep it, so they still resume.
    record = {**config.as_dict(), "seed": rng, "inputs": list(inputs.shape)}
    # The epoch count is left out so that a finished run can be resumed to train longer.
    record.pop("epochs")

    def plan(epoch: int):
        epoch_rng = epoch_generator(rng, epoch)
        generator = torch.Generator().manual_seed(int(epoch_rng.integers(2**62)))

        def batch_loss(indices: list[int]) -> torch.Tensor:
            images = inputs[indices]
            first = model(augment(images, rng=generator))
            second = model(augment(images, rng=generator))
            return nt_xent(first, second, temperature=config.temperature)

        return epoch_rng.permutation(len(inputs)), batch_loss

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
    )


@torch.no_grad()
def embed_images(model: SimCLRModel, inputs: torch.Tensor, *, batch_size: int = 256) -> np.ndarray:
    """Encoder features (S, D) of un-augmented inputs, in eval mode."""
    model.eval()
    chunks = [
        model.encoder(inputs[first : first + batch_size]).numpy()
        for first in range(0, len(inputs), batch_size)
    ]
    return np.concatenate(chunks)
