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


def _mirrored_uniformly(
    data: Data, pos: torch.Tensor, axis: int, size: np.ndarray
) -> dict[str, torch.Tensor]:
    """New ``pos`` (and ``x``) of graphs that all flip in images of one (width, height)."""
    new_pos = pos.clone()
    column = new_pos.select(1, axis).neg_().add_(int(size[axis]) - 1)
    values = {"pos": new_pos}
    if data.get("x") is not None:
        # x is pos / image size, as graphs are built (the same float32 numbers).
        values["x"] = data.x.clone()
        values["x"].select(1, axis).copy_(column / int(size[axis]))
    return values


def _mirrored_by_graph(
    data: Data, pos: torch.Tensor, axis: int, flip: np.ndarray, sizes: np.ndarray
) -> dict[str, torch.Tensor]:
    """New ``pos`` (and ``x``) of graphs flipped where ``flip`` (B,), each in its own image
    (``sizes`` (B, 2))."""
    # Per graph, on the host (a small table): v -> sign * v + shift mirrors the flipped
    # axis (v -> W - 1 - v) of a flipped graph and keeps the rest; row 2 is the image size.
    # One gather gives every node its graph's (sign, shift, size), each a contiguous (N, 2).
    table = np.zeros((3, len(sizes), 2), np.float32)
    table[0] = 1.0
    table[0, :, axis] = np.where(flip, -1.0, 1.0)
    table[1, :, axis] = np.where(flip, sizes[:, axis] - 1, 0)
    table[2] = sizes
    batch, _ = node_graph(data)
    sign, shift, size = torch.from_numpy(table).to(pos.device, pos.dtype).index_select(1, batch)
    values = {"pos": torch.addcmul(shift, sign, pos)}
    if data.get("x") is not None:
        # x is pos / image size, as graphs are built (the same float32 numbers).
        values["x"] = values["pos"] / size
    return values


def _mirrored_points(data: Data, axis: int, last: np.ndarray) -> torch.Tensor:
    """``path_points`` (P, 2) of ``data`` with coordinate ``axis`` of graph b's points mirrored
    (``v -> last[b] - v``) where ``last[b] >= 0`` and kept where it is -1."""
    points = data[PATH_POINTS]
    mirrored = points.clone()
    column = mirrored.select(1, axis)
    if (last == last[0]).all():
        # Every graph flips about the same pixel (one image size, all flipped): no gather.
        if last[0] >= 0:
            column.neg_().add_(int(last[0]))
        return mirrored
    # Per point, its graph's last pixel, or -1 where the graph keeps its paths.
    point_last = per_point(data, torch.from_numpy(last).to(points))
    column.copy_(torch.where(point_last >= 0, point_last - column, column))
    return mirrored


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
        last = sizes[:, axis] - 1
        if flip.all() and (sizes == sizes[:1]).all():
            # Every graph flips in an image of one size: the mirror is one number, no gather.
            values = _mirrored_uniformly(data, pos, axis, sizes[0])
        else:
            values = _mirrored_by_graph(data, pos, axis, flip, sizes)
        set_node_values(data, values)
        if has_paths(data):
            data[PATH_POINTS] = _mirrored_points(data, axis, np.where(flip, last, -1))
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
    nodes); none when every graph flips in an image of one size (the mirror is then one
    number). The per-graph coins are drawn on the host.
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
