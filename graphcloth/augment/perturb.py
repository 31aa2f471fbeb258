"""Node perturbation: skeleton leaves move within the distance to their parent, contour nodes
within the distance to the next node along the contour."""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    GraphTransform,
    as_generator,
    normalised_positions,
    require_image_size,
    require_nodes,
    require_positions,
    require_structure_free,
)
from graphcloth.augment.edges import edge_lengths, straight_path, undirected_pairs
from graphcloth.augment.leaves import LEAF


def bounded_offsets(
    bounds: np.ndarray, *, rng: np.random.Generator, symmetric: bool = True
) -> np.ndarray:
    """Random offsets (N, 2): per axis, magnitude uniform in ``[0, bounds[i]]``.

    With ``symmetric`` the sign of each axis is drawn uniformly too (offset in
    ``[-d, d]``); without it the offset lies in ``[0, d]`` exactly as in the study's wording.
    """
    bounds = np.asarray(bounds, dtype=np.float64)
    if np.any(bounds < 0) or not np.all(np.isfinite(bounds)):
        raise ValueError("perturbation bounds must be finite and non-negative")
    magnitude = rng.uniform(0.0, 1.0, size=(len(bounds), 2)) * bounds[:, None]
    if not symmetric:
        return magnitude
    sign = np.where(rng.random(size=(len(bounds), 2)) < 0.5, -1.0, 1.0)
    return magnitude * sign


def leaf_parents(edge_index: np.ndarray, leaves: np.ndarray) -> np.ndarray:
    """The single neighbour of each leaf node (a leaf's parent).

    Raises
    ------
    ValueError
        If a leaf does not have exactly one neighbour.
    """
    edge_index = np.asarray(edge_index).reshape(2, -1)
    leaves = np.asarray(leaves, dtype=np.int64)
    source, target = edge_index[:, edge_index[0] != edge_index[1]]
    from_leaf = np.isin(source, leaves)
    pairs = np.unique(np.stack([source[from_leaf], target[from_leaf]]), axis=1)
    counts = np.bincount(np.searchsorted(leaves, pairs[0]), minlength=len(leaves))
    if np.any(counts != 1):
        bad = int(np.flatnonzero(counts != 1)[0])
        raise ValueError(f"leaf node {leaves[bad]} has {counts[bad]} neighbours, expected 1")
    return pairs[1]


def perturb_leaves(
    positions: np.ndarray,
    leaves: np.ndarray,
    parents: np.ndarray,
    *,
    rng: np.random.Generator,
    symmetric: bool = True,
) -> np.ndarray:
    """Move each leaf by a per-axis offset bounded by its distance to its parent (pixels).

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Node positions (x, y) in pixels.
    leaves, parents : ndarray int, shape (L,)
        Leaf ids and the id of each leaf's parent.
    rng : numpy Generator
    symmetric : bool
        Offsets in ``[-d, d]`` per axis (default) or in ``[0, d]``.

    Returns
    -------
    ndarray, shape (N, 2)
        New positions; non-leaf nodes are unchanged.
    """
    positions = np.asarray(positions, dtype=np.float64)
    if len(leaves) == 0:
        raise ValueError("graph has no leaf nodes to perturb")
    bounds = np.linalg.norm(positions[leaves] - positions[parents], axis=1)
    moved = positions.copy()
    moved[leaves] += bounded_offsets(bounds, rng=rng, symmetric=symmetric)
    return moved


def perturb_contour(
    positions: np.ndarray, *, rng: np.random.Generator, symmetric: bool = True
) -> np.ndarray:
    """Move every contour node by a per-axis offset bounded by its distance to the next node.

    The next node of node ``i`` is node ``(i + 1) mod N`` (the contour ring's order).
    """
    positions = np.asarray(positions, dtype=np.float64)
    if len(positions) < 2:
        raise ValueError(f"a contour needs at least 2 nodes to perturb, got {len(positions)}")
    bounds = np.linalg.norm(np.roll(positions, -1, axis=0) - positions, axis=1)
    return positions + bounded_offsets(bounds, rng=rng, symmetric=symmetric)


class PerturbNodes(GraphTransform):
    """Random node perturbation for skeleton and contour graphs (``data.graph_kind``).

    - skeleton: each leaf (``node_kind == 0``) moves by an offset whose magnitude per axis is
      uniform in ``[0, d(leaf, parent)]``; other nodes stay. The moved edges become straight
      segments: their ``edge_path`` and ``edge_weight`` (length, px) are recomputed.
    - contour: every node moves by at most ``d(i, i + 1)`` per axis; all edge weights are
      recomputed as lengths.

    ``x`` (normalised positions) is recomputed in both cases. Positions are not clamped to the
    image: a node near the border may leave it.

    Parameters
    ----------
    seed : int or numpy Generator
        Source of randomness (required).
    symmetric : bool
        Draw each axis' sign uniformly (offsets in ``[-d, d]``, default) or keep offsets in
        ``[0, d]``.
    """

    def __init__(self, *, seed: int | np.random.Generator, symmetric: bool = True) -> None:
        self.generator = as_generator(seed, "PerturbNodes")
        self.symmetric = symmetric

    def _transform_graph(self, data: Data) -> Data:
        require_nodes(data)
        pos = require_positions(data)
        require_structure_free(data, "PerturbNodes")
        image_size = require_image_size(data)
        kind = data.get("graph_kind")
        points = pos.numpy().astype(np.float64)
        if kind == "skeleton":
            if data.get("node_kind") is None:
                raise ValueError("skeleton perturbation needs data.node_kind to find the leaves")
            leaves = torch.nonzero(data.node_kind == LEAF).flatten().numpy()
            if len(leaves) == 0:
                raise ValueError("skeleton graph has no leaf nodes (node_kind 0) to perturb")
            parents = leaf_parents(data.edge_index.numpy(), leaves)
            moved = perturb_leaves(
                points, leaves, parents, rng=self.generator, symmetric=self.symmetric
            )
            self._update_skeleton_edges(data, torch.from_numpy(moved).float(), set(leaves.tolist()))
        elif kind == "contour":
            moved = perturb_contour(points, rng=self.generator, symmetric=self.symmetric)
            data.pos = torch.from_numpy(moved).float()
            data.edge_weight = edge_lengths(data.pos, data.edge_index)
        else:
            raise ValueError(f"data.graph_kind must be 'skeleton' or 'contour', got {kind!r}")
        data.x = normalised_positions(data.pos, image_size)
        return data

    @staticmethod
    def _update_skeleton_edges(data: Data, moved: torch.Tensor, leaves: set[int]) -> None:
        data.pos = moved
        touched = torch.isin(data.edge_index, torch.tensor(sorted(leaves))).any(dim=0)
        weight = data.get("edge_weight")
        if weight is None:
            data.edge_weight = edge_lengths(moved, data.edge_index)
        else:
            weight = weight.clone()
            weight[touched] = edge_lengths(moved, data.edge_index[:, touched])
            data.edge_weight = weight
        if data.get("edge_path") is not None:
            points = moved.numpy()
            pairs = undirected_pairs(data.edge_index)
            data.edge_path = [
                straight_path(points[u], points[v]) if (u in leaves or v in leaves) else path
                for (u, v), path in zip(pairs, data.edge_path, strict=True)
            ]

    def __repr__(self) -> str:
        return f"{type(self).__name__}(symmetric={self.symmetric})"
