"""CNN + upsampling decoder: patch features and the image in, per-pixel class logits out."""

from __future__ import annotations

import torch
from torch import nn


def _conv(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.GroupNorm(4, cout), nn.ReLU())


class Decoder(nn.Module):
    """Upsample (B, D, H/16, W/16) patch features 16x to (B, C, H, W) logits.

    Bilinear upsampling to 1/4 resolution, where a small convolution of the image (average
    pooled to 1/4) joins, so that area edges follow the image's edges rather than the 16-pixel
    patch grid; three 3x3 convolutions there, and the logits upsampled bilinearly to full
    resolution (a stage at 1/2 resolution cost 4 times as much on 2 CPU cores for edges 2
    pixels sharper).

    Parameters
    ----------
    feature_dim : int, D
    classes : int, C
    width : int, channels after the 1x1 reduction of the features (default 64)
    """

    def __init__(self, feature_dim: int, classes: int, *, width: int = 64) -> None:
        super().__init__()
        self.classes = classes
        self.reduce = nn.Sequential(nn.Conv2d(feature_dim, width, 1), nn.ReLU())
        self.image_quarter = _conv(3, 16)
        self.stage = nn.Sequential(
            _conv(width + 16, width // 2), _conv(width // 2, width // 2), _conv(width // 2, 16)
        )
        self.out = nn.Conv2d(16, classes, 1)

    def forward(self, features: torch.Tensor, images: torch.Tensor) -> torch.Tensor:
        size = images.shape[2:]
        quarter = nn.functional.avg_pool2d(images, 4)
        x = nn.functional.interpolate(
            self.reduce(features), size=quarter.shape[2:], mode="bilinear"
        )
        x = self.stage(torch.cat([x, self.image_quarter(quarter)], dim=1))
        return nn.functional.interpolate(self.out(x), size=size, mode="bilinear")

    def __repr__(self) -> str:
        return f"Decoder(classes={self.classes})"
