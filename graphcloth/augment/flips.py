"""Horizontal and vertical flips of node positions about each graph's own image."""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    BatchTransform,
    graph_ids,
    node_graph,
    require_image_sizes,
    require_positions,
    set_node_values,
)
from graphcloth.augment.edges import map_edge_paths
from graphcloth.augment.random import KeySource, Rng, uniform
from robots.checks import ArgumentValueError


def flip_horizontal(positions: np.ndarray, width: int) -> np.ndarray:
    """Mirror (N, 2) pixel positions (x, y) about the image's vertical axis: ``x -> W - 1 - x``.

    This is the same mapping as ``cv2.flip(image, 1)`` applies to pixel columns.
    """
    if width <= 0:
        raise ArgumentValueError(f"image width must be positive, got {width}")
    flipped = np.array(positions, dtype=np.float64, copy=True)
    flipped[:, 0] = (width - 1) - flipped[:, 0]
    return flipped


def flip_vertical(positions: np.ndarray, height: int) -> np.ndarray:
    """Mirror (N, 2) pixel positions (x, y) about the image's horizontal axis: y -> H - 1 - y."""
    if height <= 0:
        raise ArgumentValueError(f"image height must be positive, got {height}")
    flipped = np.array(positions, dtype=np.float64, copy=True)
    flipped[:, 1] = (height - 1) - flipped[:, 1]
    return flipped


def normalised_positions(pos: torch.Tensor, sizes: torch.Tensor) -> torch.Tensor:
    """Positions (N, 2) divided by their graph's image (width, height) ``sizes`` (N, 2)."""
    return pos.to(torch.float32) / sizes.to(torch.float32)


class _Flip(BatchTransform):
    axis = 0

    def __init__(self, p: float = 1.0, *, rng: Rng | None = None) -> None:
        if not 0.0 <= p <= 1.0:
            raise ArgumentValueError(f"flip probability p must be in [0, 1], got {p}")
        self.p = p
        # A flip that always (or never) happens draws nothing and needs no rng.
        self.keys = KeySource(rng, type(self).__name__) if 0.0 < p < 1.0 else None

    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        pos = require_positions(data)
        sizes = require_image_sizes(data)
        if self.keys is not None:
            coin = uniform(self.keys.next_key(), graph_ids(data), device="cpu") < self.p
            where = coin if where is None else where.cpu() & coin
        elif self.p == 0.0:
            where = torch.zeros(len(sizes), dtype=torch.bool)
        batch, _ = node_graph(data)
        axis = self.axis
        flip = np.ones(len(sizes), bool) if where is None else where.cpu().numpy()
        size = sizes.cpu().numpy().astype(np.float64)
        # Per graph, on the host: pos -> pos * sign + shift mirrors the flipped axis
        # (v -> extent - 1 - v); (B, 2) rows keep the node tensors contiguous.
        table = np.zeros((2, len(sizes), 2))
        table[0] = 1.0
        table[0, :, axis] = 1.0 - 2.0 * flip
        table[1, :, axis] = flip * (size[:, axis] - 1)
        sign, shift = torch.from_numpy(table).to(pos.device, pos.dtype)
        mirrored = torch.addcmul(shift.index_select(0, batch), pos, sign.index_select(0, batch))
        x = data.get("x")
        if x is not None:
            # x is pos / image size, as graphs are built (the same float32 numbers).
            x = mirrored / sizes.to(mirrored.dtype).index_select(0, batch)
        values = {"pos": mirrored}
        if x is not None:
            values["x"] = x
        set_node_values(data, values)
        if data.get("edge_path") is not None:
            extents = (sizes[:, axis] - 1).tolist()

            def mirror(points: np.ndarray, graph: np.ndarray) -> np.ndarray:
                out = points.copy()
                out[:, axis] = np.asarray(extents, dtype=points.dtype)[graph] - points[:, axis]
                return out

            chosen = np.ones(len(extents), bool) if where is None else where.cpu().numpy()
            data.edge_path = map_edge_paths(data, chosen, mirror)
        # Lengths (edge_attr) and propagation weights (edge_weight) are invariant under a mirror.
        return data

    def __repr__(self) -> str:
        return f"{type(self).__name__}(p={self.p})"


class HorizontalFlip(_Flip):
    """Mirror positions about each graph's image's vertical axis (``x -> W - 1 - x``).

    Works on a ``Data`` or a whole ``Batch`` at once: every graph uses its own
    ``image_size`` and its own draw.

    Parameters
    ----------
    p : float
        Probability in [0, 1] of flipping each graph. Default 1 (always: the flip is an
        involution).
    rng : int, numpy Generator or torch Generator, optional
        Required when ``0 < p < 1``; draws follow :mod:`graphcloth.augment.random`'s rule.

    Changes ``pos`` and ``edge_path`` (if present) of the flipped graphs, and sets ``x`` (if
    present) to ``pos`` divided by the image size (the graphs' convention, which leaves the x
    of a graph that is not flipped as it was built). Nothing else changes: the set of
    attributes is the input's.
    """

    axis = 0


class VerticalFlip(_Flip):
    """Mirror positions about each graph's image's horizontal axis (``y -> H - 1 - y``).

    Parameters
    ----------
    p : float
        Probability in [0, 1] of flipping each graph. Default 1.
    rng : int, numpy Generator or torch Generator, optional
        Required when ``0 < p < 1``.

    Changes ``pos``, ``x`` and ``edge_path`` as :class:`HorizontalFlip` does.
    """

    axis = 1
