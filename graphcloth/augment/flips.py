"""Horizontal and vertical flips: mirror node positions about the image's axes."""

from __future__ import annotations

import numpy as np
from torch_geometric.data import Data

from graphcloth.augment.base import (
    GraphTransform,
    as_generator,
    normalised_positions,
    require_image_size,
    require_positions,
)


def flip_horizontal(positions: np.ndarray, width: int) -> np.ndarray:
    """Mirror (N, 2) pixel positions (x, y) about the image's vertical axis: ``x -> W - 1 - x``.

    This is the same mapping as ``cv2.flip(image, 1)`` applies to pixel columns.
    """
    if width <= 0:
        raise ValueError(f"image width must be positive, got {width}")
    flipped = np.array(positions, dtype=np.float64, copy=True)
    flipped[:, 0] = (width - 1) - flipped[:, 0]
    return flipped


def flip_vertical(positions: np.ndarray, height: int) -> np.ndarray:
    """Mirror (N, 2) pixel positions (x, y) about the image's horizontal axis: y -> H - 1 - y."""
    if height <= 0:
        raise ValueError(f"image height must be positive, got {height}")
    flipped = np.array(positions, dtype=np.float64, copy=True)
    flipped[:, 1] = (height - 1) - flipped[:, 1]
    return flipped


class _Flip(GraphTransform):
    axis = 0

    def __init__(self, p: float = 1.0, *, seed: int | np.random.Generator | None = None):
        if not 0.0 <= p <= 1.0:
            raise ValueError(f"flip probability p must be in [0, 1], got {p}")
        self.p = p
        # A flip that always (or never) happens draws nothing and needs no seed.
        self.generator = as_generator(seed, type(self).__name__) if 0.0 < p < 1.0 else None

    def _transform_graph(self, data: Data) -> Data:
        pos = require_positions(data)
        image_size = require_image_size(data)
        if self.p == 0.0 or (self.generator is not None and self.generator.random() >= self.p):
            return data
        extent = image_size[self.axis]
        mirrored = pos.clone()
        mirrored[:, self.axis] = (extent - 1) - pos[:, self.axis]
        data.pos = mirrored
        data.x = normalised_positions(mirrored, image_size)
        if data.get("edge_path") is not None:
            paths = []
            for path in data.edge_path:
                path = np.array(path, copy=True)
                path[:, self.axis] = (extent - 1) - path[:, self.axis]
                paths.append(path)
            data.edge_path = paths
        # Lengths are invariant under a mirror, so edge weights stay valid.
        return data

    def __repr__(self) -> str:
        return f"{type(self).__name__}(p={self.p})"


class HorizontalFlip(_Flip):
    """Mirror positions about the image's vertical axis (``x -> W - 1 - x``).

    Parameters
    ----------
    p : float
        Probability of flipping each graph. Default 1 (always: the flip is an involution).
    seed : int or numpy Generator, optional
        Required when ``0 < p < 1``.

    Updates ``pos``, ``x`` and ``edge_path``; edges and edge weights are unchanged.
    """

    axis = 0


class VerticalFlip(_Flip):
    """Mirror positions about the image's horizontal axis (``y -> H - 1 - y``).

    Parameters
    ----------
    p : float
        Probability of flipping each graph. Default 1.
    seed : int or numpy Generator, optional
        Required when ``0 < p < 1``.
    """

    axis = 1
