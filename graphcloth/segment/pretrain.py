"""Self-supervised pretraining of the patch encoder on pile images (masked image modelling).

SimMIM (Xie et al., 2022): half of the 16-pixel patches of a random crop are replaced by a
learnt mask token after the patch embedding; a linear layer on the encoder's output patch
features predicts each masked patch's (normalised) pixels, with an L1 loss on the masked
patches only. To fill a masked patch the encoder must carry its neighbours' colour and texture
and the garment's extent, which is what the pseudo-labels cluster. It trains stably in a few
hundred steps on 2 CPU cores, where DINO's self-distillation (tried first) collapsed to a
uniform output at that length. Crops are geometric (scale, flip) with a mild brightness change;
colour is what tells fabrics apart in a pile, so there is no colour jitter.

Training runs on the loop MVGRL and SimCLR share (:func:`graphcloth.learn.loop.train_epochs`):
each sample's crop and mask are drawn from (seed, epoch, sample index) only, a checkpoint is
written after every epoch and resumed exactly, and in a process group
(:mod:`graphcloth.learn.distributed`, ``graphcloth train encoder --nproc N``) every process
crops and encodes its share of each global batch; the loss, a mean over the masked pixels of
the whole global batch, and its gradient are then the single process's.

The encoder is saved as safetensors with its :class:`~graphcloth.segment.encoder.VitConfig` in
the file's metadata (:func:`save_encoder`, :func:`load_encoder`); the mask token and the pixel
head are training-only and are not saved.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from graphcloth.learn.distributed import (
    data_parallel,
    mean_over_processes,
    shard,
    training_device,
)
from graphcloth.learn.loop import sample_generator, train_epochs
from robots.checks import ArgumentValueError, as_seed, check_integer, check_number

from .encoder import VIT_QUICK, PatchEncoder, VitConfig, load_dino_checkpoint, normalise_images


@dataclass(frozen=True)
class PretrainConfig:
    """Pretraining schedule.

    Attributes
    ----------
    epochs : int, passes (each image gives one crop per pass)
    batch_size : int, samples per global batch (at least 2)
    crop : int, crop side in pixels (a multiple of 16)
    min_scale : float in (0, 1], smallest crop side as a share of the image's shorter side
    mask_ratio : float in (0, 1), share of patches masked
    lr : float, AdamW learning rate
    """

    epochs: int = 40
    batch_size: int = 32
    crop: int = 128
    min_scale: float = 0.5
    mask_ratio: float = 0.5
    lr: float = 1e-3

    def __post_init__(self) -> None:
        check_integer(self.epochs, "epochs", minimum=1)
        # The shared training loop skips a batch of one sample (contrastive losses need two).
        check_integer(self.batch_size, "batch_size", minimum=2)
        check_integer(self.crop, "crop", minimum=16)
        if self.crop % 16:
            raise ArgumentValueError(f"crop must be a multiple of 16 pixels, got {self.crop}")
        check_number(self.min_scale, "min_scale", minimum=0.0, maximum=1.0, low_open=True)
        check_number(
            self.mask_ratio, "mask_ratio", minimum=0.0, maximum=1.0, low_open=True, high_open=True
        )
        check_number(self.lr, "lr", minimum=0.0, low_open=True)


class MaskedImageModel(nn.Module):
    """Encoder + mask token + linear pixel head (SimMIM)."""

    def __init__(self, encoder: PatchEncoder) -> None:
        super().__init__()
        self.encoder = encoder
        dim, p = encoder.config.embed_dim, encoder.config.patch_size
        self.mask_token = nn.Parameter(torch.zeros(1, dim, 1, 1))
        self.head = nn.Conv2d(dim, 3 * p * p, 1)
        self.unfold = nn.PixelShuffle(p)

    def forward(
        self, images: torch.Tensor, mask: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """L1 error summed over the masked patches' pixels and channels, and their count.

        ``images`` (B, 3, H, W) normalised, ``mask`` (B, h, w) bool, True = masked. The sum and
        the count (float scalars) add up over the shards of a batch.
        """
        x = self.encoder.embed(images)
        m = mask[:, None].to(x.dtype)
        x = x * (1 - m) + self.mask_token * m
        _, patches = self.encoder.forward_embedded(x)
        prediction = self.unfold(self.head(patches))
        p = self.encoder.config.patch_size
        pixel_mask = mask.repeat_interleave(p, 1).repeat_interleave(p, 2)[:, None]
        error = (prediction - images).abs() * pixel_mask
        return error.sum(), pixel_mask.sum().to(error.dtype) * 3


def random_crop(image: np.ndarray, config: PretrainConfig, rng: np.random.Generator) -> np.ndarray:
    """One random square crop (crop, crop, 3) uint8 of ``image``: side a uniform share in
    [``min_scale``, 1] of the shorter side, resized to ``config.crop``, mirrored with
    probability 1/2, brightness scaled by a uniform factor in [0.9, 1.1]."""
    import cv2

    h, w = image.shape[:2]
    side = int(rng.uniform(config.min_scale, 1.0) * min(h, w))
    y, x = rng.integers(0, h - side + 1), rng.integers(0, w - side + 1)
    crop = cv2.resize(
        image[y : y + side, x : x + side], (config.crop, config.crop), interpolation=cv2.INTER_AREA
    )
    if rng.random() < 0.5:
        crop = crop[:, ::-1]
    return np.clip(crop * rng.uniform(0.9, 1.1), 0, 255).astype(np.uint8)


def masked_samples(
    images: list[np.ndarray],
    indices: list[int],
    config: PretrainConfig,
    *,
    side: int,
    rng: int,
    epoch: int,
) -> tuple[torch.Tensor, torch.Tensor]:
    """The crops (B, 3, crop, crop), normalised, and patch masks (B, side, side) of samples
    ``indices`` of an epoch: sample i's image, crop and mask come from (rng, epoch, i) only."""
    crops, masks = [], []
    for index in indices:
        draw = sample_generator(rng, epoch, index)
        crops.append(random_crop(images[draw.integers(len(images))], config, draw))
        masks.append(draw.random((side, side)) < config.mask_ratio)
    return normalise_images(torch.from_numpy(np.stack(crops))), torch.from_numpy(np.stack(masks))


def pretrain_encoder(
    images: list[np.ndarray],
    *,
    encoder_config: VitConfig = VIT_QUICK,
    config: PretrainConfig = PretrainConfig(),
    rng: int | np.random.Generator = 0,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    progress: bool = False,
) -> tuple[PatchEncoder, list[float]]:
    """Pretrain a :class:`PatchEncoder` by masked image modelling on ``images``.

    An epoch is ``max(len(images) // batch_size, 1)`` batches of ``batch_size`` samples; a
    sample is a random crop of a random image and a random patch mask, drawn from (seed,
    epoch, sample index) only. In a process group (:mod:`graphcloth.learn.distributed`) call
    it on every process with the same arguments: each crops and encodes its share of every
    batch, and the losses are the global batches' (those of one process at the same seed, up
    to float summation order).

    Parameters
    ----------
    images : list of (H, W, 3) uint8 RGB pile images (training split only)
    encoder_config : VitConfig
    config : PretrainConfig
    rng : int seed, or a numpy Generator (one draw of it is the run's seed); the seed also
        gives torch's initialisation (the caller's torch random state is left as it was)
    checkpoint : path, optional; written after every epoch (by rank 0 in a process group);
        with ``resume`` training continues from it if it exists (written with the same
        images count, configs and seed; the epoch count may be larger)
    progress : show a tqdm bar

    Returns
    -------
    (the encoder, on the CPU, in eval mode; the mean loss per epoch)
    """
    if not images:
        raise ArgumentValueError("pretrain_encoder needs at least one image")
    if config.crop % encoder_config.patch_size:
        raise ArgumentValueError(
            f"crop {config.crop} must be a multiple of {encoder_config.patch_size}"
        )
    if not 0.0 < config.mask_ratio < 1.0:
        raise ArgumentValueError(f"mask_ratio must be in (0, 1), got {config.mask_ratio}")
    seed = (
        int(rng.integers(2**63))
        if isinstance(rng, np.random.Generator)
        else as_seed(rng, name="pretrain_encoder")
    )
    device = training_device()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        model = MaskedImageModel(PatchEncoder(encoder_config)).to(device)
    network = data_parallel(model)
    optimiser = torch.optim.AdamW(model.parameters(), lr=config.lr, weight_decay=0.05)
    side = config.crop // encoder_config.patch_size
    samples = max(len(images) // config.batch_size, 1) * config.batch_size
    record = {
        **asdict(config),
        "vit": encoder_config.to_dict(),
        "seed": seed,
        "images": len(images),
    }
    # The epoch count is left out so that a finished run can be resumed to train longer.
    record.pop("epochs")

    def plan(epoch: int):
        def batch_loss(indices: list[int]) -> torch.Tensor:
            # This process's shard is cropped and encoded here; the loss is the whole batch's.
            crops, masks = masked_samples(
                images, shard(indices), config, side=side, rng=seed, epoch=epoch
            )
            return mean_over_processes(*network(crops.to(device), masks.to(device)))

        return range(samples), batch_loss

    trained = train_epochs(
        model,
        optimiser,
        plan,
        epochs=config.epochs,
        batch_size=config.batch_size,
        record=record,
        checkpoint=checkpoint,
        resume=resume,
        progress=progress,
        name="encoder",
    )
    model.eval()
    return model.encoder.cpu(), trained.losses


def save_encoder(path: str | Path, encoder: PatchEncoder, *, losses: list[float]) -> None:
    """Encoder weights as safetensors, its config and training losses in the metadata."""
    from safetensors.torch import save_file

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tensors = {n: t.detach().contiguous() for n, t in encoder.state_dict().items()}
    metadata = {"vit_config": json.dumps(encoder.config.to_dict()), "losses": json.dumps(losses)}
    save_file(tensors, str(path), metadata=metadata)


def load_encoder(path: str | Path) -> PatchEncoder:
    """An encoder saved by :func:`save_encoder`, or any DINO / timm ViT checkpoint file."""
    from safetensors import safe_open
    from safetensors.torch import load_file

    path = Path(path)
    if path.suffix == ".safetensors" and path.is_file():
        with safe_open(str(path), framework="pt") as handle:
            metadata = handle.metadata() or {}
        if "vit_config" in metadata:
            encoder = PatchEncoder(VitConfig(**json.loads(metadata["vit_config"])))
            encoder.load_state_dict(load_file(str(path)))
            return encoder
    return load_dino_checkpoint(path)
