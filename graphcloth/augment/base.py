"""Shared base for graph transforms: validation, copy-on-call and per-graph batch handling."""

from __future__ import annotations

from abc import abstractmethod

import numpy as np
import torch
from torch_geometric.data import Batch, Data
from torch_geometric.transforms import BaseTransform


class GraphTransform(BaseTransform):
    """A transform applied to each graph on its own.

    Subclasses implement ``_transform_graph(data)`` for one graph. ``forward`` copies the input
    first (the caller's object is never modified) and, for a ``Batch``, transforms every graph
    separately and re-batches them, so that nodes of different graphs never mix.
    """

    def forward(self, data: Data) -> Data:
        if isinstance(data, Batch):
            graphs = [self._transform_graph(graph.clone()) for graph in data.to_data_list()]
            return Batch.from_data_list(graphs)
        if not isinstance(data, Data):
            raise TypeError(f"expected a torch_geometric Data or Batch, got {type(data).__name__}")
        return self._transform_graph(data.clone())

    @abstractmethod
    def _transform_graph(self, data: Data) -> Data:
        """Transform one graph in place (``data`` is already a private copy) and return it."""


def require_nodes(data: Data) -> int:
    """Number of nodes of ``data``, read from ``num_nodes`` and never from ``edge_index``.

    Raises
    ------
    ValueError
        If the graph has no explicit node count or no nodes.
    """
    if "num_nodes" not in data and data.get("pos") is None and data.get("x") is None:
        raise ValueError("graph has no num_nodes, pos or x: its node count is unknown")
    num_nodes = int(data.num_nodes)
    if num_nodes == 0:
        raise ValueError("graph is empty (0 nodes)")
    return num_nodes


def require_positions(data: Data) -> torch.Tensor:
    """Node positions ``data.pos`` (N, 2) in pixels, checked for shape and count."""
    pos = data.get("pos")
    if pos is None:
        raise ValueError("graph has no node positions (data.pos)")
    num_nodes = require_nodes(data)
    if pos.dim() != 2 or pos.shape[1] != 2 or pos.shape[0] != num_nodes:
        raise ValueError(f"data.pos must have shape ({num_nodes}, 2), got {tuple(pos.shape)}")
    return pos


def require_image_size(data: Data) -> tuple[int, int]:
    """Image (width, height) in pixels from ``data.image_size`` (1, 2)."""
    size = data.get("image_size")
    if size is None:
        raise ValueError("graph has no data.image_size: flips need the image's width and height")
    width, height = (int(v) for v in size.reshape(-1)[:2])
    if width <= 0 or height <= 0:
        raise ValueError(f"image size must be positive, got {width}x{height}")
    return width, height


def require_structure_free(data: Data, transform: str) -> None:
    """Refuse graphs whose edges were already replaced by a structure augmentation."""
    structure = data.get("structure")
    if structure is not None:
        raise ValueError(
            f"{transform} needs the garment's own edges, but this graph's edges come from "
            f"{structure!r}; apply it before the structure augmentation or on the other view"
        )


def normalised_positions(pos: torch.Tensor, image_size: tuple[int, int]) -> torch.Tensor:
    """Positions scaled to [0, 1] by the image width and height (the ``data.x`` convention)."""
    scale = torch.tensor(image_size, dtype=torch.float32)
    return (pos.to(torch.float32) / scale).to(torch.float32)


def as_generator(seed: int | np.random.Generator | None, transform: str) -> np.random.Generator:
    """A numpy Generator from a seed or an existing generator (required for random transforms)."""
    if seed is None:
        raise ValueError(f"{transform} is random: pass seed=<int> or a numpy Generator")
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(seed)
