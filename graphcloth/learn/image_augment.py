"""SimCLR image augmentations on batches of float images (B, C, H, W) in [0, 1], seeded.

Random resized crop, colour jitter, horizontal flip and random grayscale, drawn per image from
an explicit ``torch.Generator``, or from one generator per image (a sequence of them), so that
an image's augmentation does not depend on the batch or process it is in. Binary (1-channel)
inputs get the crop and a brightness / contrast jitter only: flips and grayscale are not used
on them, as in the study.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import torch
import torch.nn.functional as F

from robots.checks import ArgumentValueError

LUMA = torch.tensor([0.299, 0.587, 0.114])

#: One generator for the whole batch, or one per image.
Generators = torch.Generator | Sequence[torch.Generator]


@dataclass(frozen=True)
class SimCLRAugment:
    """Augmentation settings (torchvision-style defaults for SimCLR on small images).

    output_size : side of the square output crop, pixels.
    scale : range of the crop area as a share of the image area.
    ratio : range of the crop aspect ratio (width / height).
    jitter : colour-jitter strengths (brightness, contrast, saturation, hue), applied with
        probability ``jitter_p``; hue is a shift in turns, at most 0.5.
    flip_p, grayscale_p : probabilities of a horizontal flip and of grayscale (RGB only).
    """

    output_size: int = 64
    scale: tuple[float, float] = (0.2, 1.0)
    ratio: tuple[float, float] = (3 / 4, 4 / 3)
    jitter: tuple[float, float, float, float] = (0.4, 0.4, 0.4, 0.1)
    jitter_p: float = 0.8
    flip_p: float = 0.5
    grayscale_p: float = 0.2

    def __call__(self, images: torch.Tensor, *, rng: Generators) -> torch.Tensor:
        """Augment a batch; every random draw comes from the torch Generator ``rng``, or image
        ``i``'s from ``rng[i]`` when ``rng`` is a sequence of one generator per image."""
        if images.dim() != 4 or images.shape[1] not in (1, 3):
            raise ArgumentValueError(f"images must be (B, 1 or 3, H, W), got {tuple(images.shape)}")
        out = random_resized_crop(
            images, self.output_size, scale=self.scale, ratio=self.ratio, rng=rng
        )
        out = colour_jitter(out, self.jitter, p=self.jitter_p, rng=rng)
        if images.shape[1] == 3:
            out = random_horizontal_flip(out, p=self.flip_p, rng=rng)
            out = random_grayscale(out, p=self.grayscale_p, rng=rng)
        return out


def _rand(size: int, rng: Generators) -> torch.Tensor:
    """``size`` uniform draws in [0, 1): from ``rng``, or one from each of its generators."""
    if isinstance(rng, torch.Generator):
        return torch.rand(size, generator=rng)
    if len(rng) != size:
        raise ArgumentValueError(f"{len(rng)} generators for a batch of {size} images")
    return torch.cat([torch.rand(1, generator=generator) for generator in rng])


def _uniform(low: float, high: float, size: int, rng: Generators) -> torch.Tensor:
    return low + (high - low) * _rand(size, rng)


def random_resized_crop(
    images: torch.Tensor,
    size: int,
    *,
    scale: tuple[float, float],
    ratio: tuple[float, float],
    rng: Generators,
) -> torch.Tensor:
    """Crop a random box of each image (area share in ``scale``, aspect in ``ratio``), resized
    to ``size`` x ``size`` with bilinear sampling."""
    batch = images.shape[0]
    area = _uniform(scale[0], scale[1], batch, rng)
    log_ratio = _uniform(math.log(ratio[0]), math.log(ratio[1]), batch, rng)
    aspect = torch.exp(log_ratio)
    width = torch.sqrt(area * aspect).clamp(max=1.0)
    height = torch.sqrt(area / aspect).clamp(max=1.0)
    centre_x = (1.0 - width) * _rand(batch, rng) + width / 2
    centre_y = (1.0 - height) * _rand(batch, rng) + height / 2
    theta = torch.zeros(batch, 2, 3)
    theta[:, 0, 0] = width
    theta[:, 1, 1] = height
    theta[:, 0, 2] = 2 * centre_x - 1
    theta[:, 1, 2] = 2 * centre_y - 1
    grid = F.affine_grid(theta, [batch, images.shape[1], size, size], align_corners=False)
    return F.grid_sample(images, grid, mode="bilinear", align_corners=False)


def colour_jitter(
    images: torch.Tensor,
    strengths: tuple[float, float, float, float],
    *,
    p: float,
    rng: Generators,
) -> torch.Tensor:
    """Random brightness, contrast, saturation and hue changes (the last two on RGB only)."""
    batch, channels = images.shape[:2]
    brightness, contrast, saturation, hue = strengths
    apply = (_rand(batch, rng) < p).float().view(-1, 1, 1, 1)
    factor = _uniform(1 - brightness, 1 + brightness, batch, rng).view(-1, 1, 1, 1)
    out = images * factor
    factor = _uniform(1 - contrast, 1 + contrast, batch, rng).view(-1, 1, 1, 1)
    mean = _gray(out).mean(dim=(1, 2, 3), keepdim=True)
    out = (out - mean) * factor + mean
    if channels == 3:
        factor = _uniform(1 - saturation, 1 + saturation, batch, rng).view(-1, 1, 1, 1)
        gray = _gray(out)
        out = (out - gray) * factor + gray
        out = _rotate_hue(out, _uniform(-hue, hue, batch, rng))
    out = out.clamp(0.0, 1.0)
    return apply * out + (1 - apply) * images


def _gray(images: torch.Tensor) -> torch.Tensor:
    if images.shape[1] == 1:
        return images
    return (images * LUMA.view(1, 3, 1, 1)).sum(dim=1, keepdim=True)


def _rotate_hue(images: torch.Tensor, turns: torch.Tensor) -> torch.Tensor:
    """Hue shift as a rotation of the chroma plane in YIQ space by ``turns`` of a full turn."""
    to_yiq = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
    from_yiq = torch.linalg.inv(to_yiq)
    angle = 2 * math.pi * turns
    cos, sin = torch.cos(angle), torch.sin(angle)
    rotation = torch.zeros(len(turns), 3, 3)
    rotation[:, 0, 0] = 1.0
    rotation[:, 1, 1], rotation[:, 1, 2] = cos, -sin
    rotation[:, 2, 1], rotation[:, 2, 2] = sin, cos
    matrix = from_yiq @ rotation @ to_yiq
    return torch.einsum("bij,bjhw->bihw", matrix, images)


def random_horizontal_flip(images: torch.Tensor, *, p: float, rng: Generators) -> torch.Tensor:
    """Mirror each image left-right with probability ``p``."""
    flip = _rand(images.shape[0], rng) < p
    out = images.clone()
    out[flip] = images[flip].flip(-1)
    return out


def random_grayscale(images: torch.Tensor, *, p: float, rng: Generators) -> torch.Tensor:
    """Replace each RGB image by its luma (3 equal channels) with probability ``p``."""
    gray = (_rand(images.shape[0], rng) < p).view(-1, 1, 1, 1)
    return torch.where(gray, _gray(images).expand_as(images), images)
