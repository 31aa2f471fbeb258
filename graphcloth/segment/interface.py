"""The one interface of every segmentation method: its result type and its protocol."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from robots.checks import ArgumentValueError


@dataclass(frozen=True, eq=False)
class Segmentation:
    """Cloth areas found in one image.

    Attributes
    ----------
    labels : (H, W) int32
        0 = not cloth or not sure; ``k`` in 1..K = cloth area ``k``.
    confidence : (K,) float64 in [0, 1]
        ``confidence[k - 1]`` is area ``k``'s confidence (the method's mean certainty over the
        area's pixels; 1 for methods without a notion of certainty).
    method : str
        Name of the method that produced it.
    """

    labels: np.ndarray
    confidence: np.ndarray
    method: str

    @property
    def n_areas(self) -> int:
        """Number of cloth areas K."""
        return int(len(self.confidence))

    def mask(self, area: int) -> np.ndarray:
        """Bool (H, W) mask of area ``area`` (1..K)."""
        if not 1 <= area <= self.n_areas:
            raise ArgumentValueError(f"area must be in 1..{self.n_areas}, got {area}")
        return self.labels == area


class Segmenter(Protocol):
    """A segmentation method: ``segment(rgb, depth=None) -> Segmentation``."""

    name: str

    def segment(self, rgb: np.ndarray, depth: np.ndarray | None = None) -> Segmentation:
        """Segment an (H, W, 3) uint8 RGB image (depth: (H, W) float32 metres, optional)."""
        ...


def check_rgb(rgb: np.ndarray) -> np.ndarray:
    """Validate an (H, W, 3) uint8 RGB image of at least 32 x 32 pixels."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ArgumentValueError(
            f"rgb must be an (H, W, 3) uint8 image, got {rgb.dtype} {rgb.shape}"
        )
    if min(rgb.shape[:2]) < 32:
        raise ArgumentValueError(f"rgb must be at least 32 x 32 pixels, got {rgb.shape[:2]}")
    return rgb


def relabel_areas(
    areas: np.ndarray, scores: np.ndarray, *, min_area: int, method: str, split: bool = True
) -> Segmentation:
    """Keep the connected areas of at least ``min_area`` pixels, numbered 1..K by size.

    Parameters
    ----------
    areas : (H, W) int
        0 = background, other values = candidate areas (need not be connected: each connected
        part, 8-connectivity, becomes its own area).
    scores : (H, W) float in [0, 1]
        Per-pixel certainty; an area's confidence is its mean.
    min_area : int
        Smaller parts are set to 0, pixels.
    method : str
    split : bool, each connected part is an area (True) or each value is one (False: areas
        whose parts belong together, e.g. joined fragments across an edge zone)
    """
    from skimage.measure import label

    if split:
        parts = label(areas, background=0, connectivity=2)
    else:
        parts = np.unique(areas, return_inverse=True)[1].reshape(np.shape(areas))
        if not (np.asarray(areas) == 0).any():
            parts = parts + 1  # no background: value 0 of the inverse is a real area
    sizes = np.bincount(parts.ravel())
    sizes[0] = 0
    keep = np.flatnonzero(sizes >= min_area)
    keep = keep[np.argsort(-sizes[keep], kind="stable")]
    lookup = np.zeros(len(sizes), dtype=np.int32)
    lookup[keep] = np.arange(1, len(keep) + 1, dtype=np.int32)
    labels = lookup[parts]
    sums = np.bincount(labels.ravel(), weights=scores.ravel(), minlength=len(keep) + 1)
    confidence = sums[1:] / np.maximum(sizes[keep], 1)
    return Segmentation(labels=labels, confidence=confidence.astype(np.float64), method=method)
