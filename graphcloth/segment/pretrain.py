"""Self-supervised pretraining of the patch encoder on pile images (masked image modelling).

SimMIM (Xie et al., 2022): half of the 16-pixel patches of a random crop are replaced by a
learnt mask token after the patch embedding; a linear layer on the encoder's output patch
features predicts each masked patch's (normalised) pixels, with an L1 loss on the masked
patches only. To fill a masked patch the encoder must carry its neighbours' colour and texture
and the garment's extent, which is what the pseudo-labels cluster. It trains stably in a few
hundred steps on 2 CPU cores, where DINO's self-distillation (tried first) collapsed to a
uniform output at that length. Crops are geometric (scale, flip) with a mild brightness change;
colour is what tells fabrics apart in a pile, so there is no colour jitter.

The encoder is saved as safetensors with its :class:`~graphcloth.segment.encoder.VitConfig` in
the file's metadata (:func:`save_encoder`, :func:`load_encoder`); the mask token and the pixel
head are training-only and are not saved.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from robots.checks import ArgumentValueError, as_generator, check_integer, check_number

from .encoder import VIT_QUICK, PatchEncoder, VitConfig, load_dino_checkpoint, normalise_images


@dataclass(frozen=True)
class PretrainConfig:
    """Pretraining schedule.

    Attributes
    ----------
    epochs : int, passes (each image gives one crop per pass)
    batch_size : int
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
        check_integer(self.batch_size, "batch_size", minimum=1)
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

    def loss(self, images: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """L1 error on the masked patches; ``mask`` (B, h, w) bool, True = masked."""
        x = self.encoder.embed(images)
        m = mask[:, None].to(x.dtype)
        x = x * (1 - m) + self.mask_token * m
        _, patches = self.encoder.forward_embedded(x)
        prediction = self.unfold(self.head(patches))
        p = self.encoder.config.patch_size
        pixel_mask = mask.repeat_interleave(p, 1).repeat_interleave(p, 2)[:, None]
        error = (prediction - images).abs() * pixel_mask
        return error.sum() / (pixel_mask.sum() * 3).clamp(min=1)


def random_crops(
    images: list[np.ndarray], n: int, config: PretrainConfig, rng: np.random.Generator
) -> torch.Tensor:
    """``n`` random square crops of random images, resized to ``config.crop``, normalised."""
    import cv2

    rng = as_generator(rng, name="random_crops")

    crops = np.empty((n, config.crop, config.crop, 3), dtype=np.uint8)
    for k in range(n):
        image = images[rng.integers(len(images))]
        h, w = image.shape[:2]
        side = int(rng.uniform(config.min_scale, 1.0) * min(h, w))
        y, x = rng.integers(0, h - side + 1), rng.integers(0, w - side + 1)
        crop = cv2.resize(
            image[y : y + side, x : x + side],
            (config.crop, config.crop),
            interpolation=cv2.INTER_AREA,
        )
        if rng.random() < 0.5:
            crop = crop[:, ::-1]
        crops[k] = np.clip(crop * rng.uniform(0.9, 1.1), 0, 255)
    return normalise_images(torch.from_numpy(crops))


def pretrain_encoder(
    images: list[np.ndarray],
    *,
    encoder_config: VitConfig = VIT_QUICK,
    config: PretrainConfig = PretrainConfig(),
    rng: int | np.random.Generator = 0,
    progress: bool = False,
) -> tuple[PatchEncoder, list[float]]:
    """Pretrain a :class:`PatchEncoder` by masked image modelling on ``images``.

    Parameters
    ----------
    images : list of (H, W, 3) uint8 RGB pile images (training split only)
    encoder_config : VitConfig
    config : PretrainConfig
    rng : seed or numpy Generator (crops, masks; torch's initialisation is seeded from it)
    progress : show a tqdm bar

    Returns
    -------
    (the encoder, the mean loss per epoch)
    """
    from tqdm import tqdm

    if not images:
        raise ArgumentValueError("pretrain_encoder needs at least one image")
    if config.crop % encoder_config.patch_size:
        raise ArgumentValueError(
            f"crop {config.crop} must be a multiple of {encoder_config.patch_size}"
        )
    if not 0.0 < config.mask_ratio < 1.0:
        raise ArgumentValueError(f"mask_ratio must be in (0, 1), got {config.mask_ratio}")
    rng = as_generator(rng, name="pretrain_encoder")
    torch.manual_seed(int(rng.integers(2**31)))
    model = MaskedImageModel(PatchEncoder(encoder_config))
    optimiser = torch.optim.AdamW(model.parameters(), lr=config.lr, weight_decay=0.05)
    side = config.crop // encoder_config.patch_size
    steps = max(len(images) // config.batch_size, 1)
    losses = []
    model.train()
    for _ in tqdm(range(config.epochs), desc="encoder", disable=not progress):
        total = 0.0
        for _ in range(steps):
            crops = random_crops(images, config.batch_size, config, rng)
            mask = torch.from_numpy(rng.random((config.batch_size, side, side)) < config.mask_ratio)
            loss = model.loss(crops, mask)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach())
        losses.append(total / steps)
    model.eval()
    return model.encoder, losses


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
