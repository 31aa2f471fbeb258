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
from graphcloth.augment.edges import PATH_POINTS, has_paths, per_point
from graphcloth.augment.random import KeySource, Rng, uniform_draws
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


def _with_column(values: torch.Tensor, axis: int, column: torch.Tensor) -> torch.Tensor:
    """A copy of ``values`` (N, 2) whose column ``axis`` is ``column`` (N,)."""
    out = values.clone()
    out[:, axis] = column
    return out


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
        sizes = require_image_sizes(data).cpu().numpy()
        flip = np.ones(len(sizes), bool) if where is None else where.cpu().numpy()
        if self.keys is not None:
            flip = flip & (uniform_draws(self.keys.next_key(), graph_ids(data)) < self.p)
        elif self.p == 0.0:
            return data
        axis = self.axis
        # Per graph, on the host (a small table): v -> sign * v + shift mirrors the flipped
        # axis (v -> W - 1 - v) of a flipped graph and keeps the rest; row 2 is the image size.
        # One gather gives every node its graph's (sign, shift, size), each a contiguous (N, 2).
        last = sizes[:, axis] - 1
        table = np.zeros((3, len(sizes), 2), np.float32)
        table[0] = 1.0
        table[0, :, axis] = np.where(flip, -1.0, 1.0)
        table[1, :, axis] = np.where(flip, last, 0)
        table[2] = sizes
        batch, _ = node_graph(data)
        sign, shift, size = torch.from_numpy(table).to(pos.device, pos.dtype).index_select(1, batch)
        values = {"pos": torch.addcmul(shift, sign, pos)}
        if data.get("x") is not None:
            # x is pos / image size, as graphs are built (the same float32 numbers).
            values["x"] = values["pos"] / size
        set_node_values(data, values)
        if has_paths(data):
            # Per point, its graph's last pixel, or -1 where the graph keeps its paths.
            points = data[PATH_POINTS]
            last = torch.from_numpy(np.where(flip, last, -1)).to(points)
            point_last = per_point(data, last)
            column = points[:, axis]
            mirrored = torch.where(point_last >= 0, point_last - column, column)
            data[PATH_POINTS] = _with_column(points, axis, mirrored)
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

    Changes ``pos`` and the edge paths ``path_points`` (if present) of the flipped graphs, and
    sets ``x`` (if present) to ``pos`` divided by the image size (the graphs' convention,
    which leaves the x of a graph that is not flipped as it was built). Nothing else changes:
    the set of attributes is the input's.

    Cost: one gather of a per-graph table for the nodes and, with paths, one per path point
    (a skeleton graph has some 40 path pixels per node, so its paths cost more than its
    nodes); the per-graph coins are drawn on the host.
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

    Changes ``pos``, ``x`` and ``path_points`` as :class:`HorizontalFlip` does.
    """

    axis = 1
