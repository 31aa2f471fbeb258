"""Pile scenes: RGB, depth, per-item visible masks and categories, and their loader."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class PileScene:
    """One image of a pile of garments on a table.

    Attributes
    ----------
    rgb : (H, W, 3) uint8
    depth : (H, W) float32, metres from the camera
    instances : (H, W) int32
        0 = no item (table, basket), ``i`` in 1..N = item ``i`` is the visible (top) surface.
    categories : tuple of str, length N
        ``categories[i - 1]`` is item ``i``'s category.
    name : str
        Where it came from (file stem or synthetic seed).
    """

    rgb: np.ndarray
    depth: np.ndarray
    instances: np.ndarray
    categories: tuple[str, ...]
    name: str

    def __post_init__(self) -> None:
        shape = self.rgb.shape[:2]
        if self.rgb.ndim != 3 or self.rgb.dtype != np.uint8:
            raise ValueError(f"rgb must be (H, W, 3) uint8, got {self.rgb.dtype} {self.rgb.shape}")
        if self.depth.shape != shape or self.instances.shape != shape:
            raise ValueError(
                f"depth {self.depth.shape} and instances {self.instances.shape} must match rgb "
                f"{shape}"
            )
        if self.instances.max(initial=0) > len(self.categories):
            raise ValueError(
                f"instances has label {self.instances.max()} but only {len(self.categories)} "
                "categories"
            )
