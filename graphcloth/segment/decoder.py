"""CNN + upsampling decoder: patch features and the image in, per-pixel class logits out."""

from __future__ import annotations

import torch
from torch import nn


def _conv(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1), nn.BatchNorm2d(cout), nn.ReLU())


class Decoder(nn.Module):
    """Upsample (B, D, H/16, W/16) patch features 16x to (B, C, H, W) logits.

    Two x4 bilinear upsampling stages, each followed by 3x3 convolutions; at 1/4 and full
    resolution a small convolution of the image joins in, so that area edges follow the
    image's edges rather than the 16-pixel patch grid.

    Parameters
    ----------
    feature_dim : int, D
    classes : int, C
    width : int, channels after the first stage (default 64)
    """

    def __init__(self, feature_dim: int, classes: int, *, width: int = 64) -> None:
        super().__init__()
        self.classes = classes
        self.reduce = nn.Sequential(nn.Conv2d(feature_dim, width, 1), nn.ReLU())
        self.image_quarter = _conv(3, 16)
        self.stage1 = nn.Sequential(_conv(width + 16, width // 2), _conv(width // 2, width // 2))
        self.image_full = _conv(3, 8)
        self.stage2 = _conv(width // 2 + 8, 16)
        self.out = nn.Conv2d(16, classes, 1)

    def forward(self, features: torch.Tensor, images: torch.Tensor) -> torch.Tensor:
        size = images.shape[2:]
        quarter = (size[0] // 4, size[1] // 4)
        x = nn.functional.interpolate(self.reduce(features), size=quarter, mode="bilinear")
        small = nn.functional.avg_pool2d(images, 4)
        x = self.stage1(torch.cat([x, self.image_quarter(small)], dim=1))
        x = nn.functional.interpolate(x, size=size, mode="bilinear")
        x = self.stage2(torch.cat([x, self.image_full(images)], dim=1))
        return self.out(x)

    def __repr__(self) -> str:
        return f"Decoder(classes={self.classes})"
