"""Node perturbation: skeleton leaves move within the distance to their parent, contour nodes
within the distance to the next node along the contour."""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    BatchTransform,
    edge_lengths,
    every_graph,
    graph_ids,
    graph_values,
    node_graph,
    require_image_sizes,
    require_positions,
    require_structure_free,
    set_edge_values,
    set_node_values,
)
from graphcloth.augment.edges import (
    gather_paths,
    has_paths,
    path_counts,
    paths_of,
    set_paths,
    straight_paths,
)
from graphcloth.augment.flips import normalised_positions
from graphcloth.augment.random import KeySource, Rng, counter_draws, graph_states
from robots.checks import ArgumentValueError

#: ``node_kind`` code of a leaf (:class:`graphcloth.graphs.attributes.NodeKind`).
LEAF = 0


def bounded_offsets(
    bounds: np.ndarray, *, rng: np.random.Generator, symmetric: bool = True
) -> np.ndarray:
    """Random offsets (N, 2): per axis, magnitude uniform in ``[0, bounds[i]]``.

    With ``symmetric`` the sign of each axis is drawn uniformly too (offset in
    ``[-d, d]``); without it the offset lies in ``[0, d]`` exactly as in the study's wording.
    """
    bounds = np.asarray(bounds, dtype=np.float64)
    if np.any(bounds < 0) or not np.all(np.isfinite(bounds)):
        raise ArgumentValueError("perturbation bounds must be finite and non-negative")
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
        raise ArgumentValueError(
            f"leaf node {leaves[bad]} has {counts[bad]} neighbours, expected 1"
        )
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
        raise ArgumentValueError("graph has no leaf nodes to perturb")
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
        raise ArgumentValueError(
            f"a contour needs at least 2 nodes to perturb, got {len(positions)}"
        )
    bounds = np.linalg.norm(np.roll(positions, -1, axis=0) - positions, axis=1)
    return positions + bounded_offsets(bounds, rng=rng, symmetric=symmetric)


def _leaf_parents(edge_index: torch.Tensor, is_leaf: torch.Tensor, num_nodes: int) -> torch.Tensor:
    """Parent (N,) of every node marked in ``is_leaf`` (-1 elsewhere): its single neighbour.

    Raises
    ------
    ValueError
        If a leaf does not have exactly one neighbour.
    """
    source, target = edge_index
    from_leaf = is_leaf[source] & (source != target)
    pairs = torch.unique(source[from_leaf] * num_nodes + target[from_leaf])
    leaf, neighbour = pairs // num_nodes, pairs % num_nodes
    counts = torch.bincount(leaf, minlength=num_nodes)
    wrong = is_leaf & (counts != 1)
    if bool(wrong.any()):
        bad = int(torch.nonzero(wrong)[0])
        raise ArgumentValueError(f"leaf node {bad} has {int(counts[bad])} neighbours, expected 1")
    parents = torch.full((num_nodes,), -1, dtype=torch.long, device=edge_index.device)
    parents[leaf] = neighbour
    return parents


class PerturbNodes(BatchTransform):
    """Random node perturbation for skeleton and contour graphs (``data.graph_kind``).

    - skeleton: each leaf (``node_kind == 0``) moves by an offset whose magnitude per axis is
      uniform in ``[0, d(leaf, parent)]``; other nodes stay. The moved edges become straight
      segments: their paths (``path_points``, ``path_sizes``) are redrawn.
    - contour: every node moves by at most ``d(i, i + 1)`` per axis, ``i + 1`` being the next
      node of its own graph's ring (node ``N - 1``'s next is node 0).

    Works on a ``Data`` or a whole ``Batch`` at once (one draw per node and axis, through
    :mod:`graphcloth.augment.random`'s rule, so a graph moves the same alone or in a batch).
    ``edge_attr`` (lengths, px, (E, 1)) of every edge with a moved end is recomputed (a graph
    without ``edge_attr`` gets it for all edges); ``x`` (normalised positions), if present, is
    recomputed. ``edge_weight`` (a propagation weight) is kept. The set of attributes is the
    input's, plus ``edge_attr``. Positions are not clamped to the image: a node near the border
    may leave it.

    Parameters
    ----------
    rng : int, numpy Generator or torch Generator
        Source of randomness (required).
    symmetric : bool
        Draw each axis' sign uniformly (offsets in ``[-d, d]``, default) or keep offsets in
        ``[0, d]``.

    Raises
    ------
    ValueError
        For a graph whose edges come from a structure augmentation, an unknown ``graph_kind``,
        a skeleton without leaves or a leaf without exactly one neighbour.
    """

    def __init__(self, *, rng: Rng, symmetric: bool = True) -> None:
        self.keys = KeySource(rng, "PerturbNodes")
        self.symmetric = symmetric

    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        where = every_graph(data, where)
        pos = require_positions(data)
        sizes = require_image_sizes(data)
        require_structure_free(data, where, "PerturbNodes")
        key = self.keys.next_key()
        kinds = graph_values(data, "graph_kind")
        for kind in set(kinds):
            if kind not in ("skeleton", "contour"):
                raise ArgumentValueError(
                    f"data.graph_kind must be 'skeleton' or 'contour', got {kind!r}"
                )
        device = pos.device
        batch, ptr = node_graph(data)
        num_nodes = pos.shape[0]
        skeleton = torch.tensor([kind == "skeleton" for kind in kinds], device=device)
        acting = where.index_select(0, batch)
        node_skeleton = skeleton.index_select(0, batch)
        edge_index = data.edge_index
        targets = torch.zeros(num_nodes, dtype=torch.long, device=device)
        moved = torch.zeros(num_nodes, dtype=torch.bool, device=device)
        if bool((where & skeleton).any()):
            if data.get("node_kind") is None:
                raise ArgumentValueError(
                    "skeleton perturbation needs data.node_kind to find the leaves"
                )
            is_leaf = (data.node_kind == LEAF) & node_skeleton & acting
            leaf_count = torch.zeros(len(skeleton), dtype=torch.long, device=device)
            leaf_count.index_add_(0, batch, is_leaf.long())
            if bool((where & skeleton & (leaf_count == 0)).any()):
                raise ArgumentValueError(
                    "skeleton graph has no leaf nodes (node_kind 0) to perturb"
                )
            parents = _leaf_parents(edge_index, is_leaf, num_nodes)
            targets = torch.where(is_leaf, parents, targets)
            moved |= is_leaf
        contour = acting & ~node_skeleton
        if bool(contour.any()):
            sizes_per_graph = ptr[1:] - ptr[:-1]
            if bool((where & ~skeleton & (sizes_per_graph < 2)).any()):
                raise ArgumentValueError("a contour needs at least 2 nodes to perturb")
            # The next node along each graph's own ring: i + 1, or its graph's first node.
            following = torch.arange(1, num_nodes + 1, device=device)
            following[ptr[1:] - 1] = ptr[:-1]
            targets = torch.where(contour, following, targets)
            moved |= contour
        step = (pos.index_select(0, targets) - pos).to(torch.float32)
        bounds = torch.hypot(step[:, 0], step[:, 1]) * moved
        # Node i's draw for axis a has counter 2 * (i - its graph's first node) + a; with
        # ``symmetric`` the draw's first bit is the sign and the rest the magnitude. The draws
        # are made on the host, where numpy's per-call cost is lower.
        host_batch = batch.cpu().numpy()
        local = np.arange(num_nodes) - ptr.cpu().numpy()[host_batch]
        counter = local[:, None] * 2 + np.arange(2)
        states = graph_states(key, graph_ids(data))[host_batch]
        draws = counter_draws(states[:, None], counter)
        if self.symmetric:
            doubled = draws * 2
            magnitude = doubled - np.floor(doubled)
            draws = np.where(draws < 0.5, -magnitude, magnitude)
        offsets = torch.from_numpy(draws).to(device) * bounds[:, None]
        new_pos = pos + offsets.to(pos.dtype)
        values = {"pos": new_pos}
        if data.get("x") is not None:
            node_sizes = sizes.index_select(0, batch)
            values["x"] = torch.where(
                moved[:, None], normalised_positions(new_pos, node_sizes), data.x
            )
        set_node_values(data, values)
        source, target = edge_index
        touched = moved.index_select(0, source) | moved.index_select(0, target)
        lengths = data.get("edge_attr")
        if lengths is None:
            lengths = edge_lengths(new_pos, edge_index)
        else:
            lengths = torch.where(touched[:, None], edge_lengths(new_pos, edge_index), lengths)
        set_edge_values(data, {"edge_attr": lengths})
        if has_paths(data) and bool(moved.any()):
            _redraw_moved_paths(data, new_pos, moved)
        return data

    def __repr__(self) -> str:
        return f"{type(self).__name__}(symmetric={self.symmetric})"


def _redraw_moved_paths(data: Data, pos: torch.Tensor, moved: torch.Tensor) -> None:
    """Redraw straight the paths of the edges of ``data`` that have a moved end."""
    source, target = data.edge_index
    upper = source < target
    u, v = source[upper], target[upper]
    points, sizes = paths_of(data, len(u))
    redrawn = torch.nonzero(moved.index_select(0, u) | moved.index_select(0, v)).flatten()
    fresh_points, fresh_sizes = straight_paths(pos[u[redrawn]], pos[v[redrawn]])
    # Path e is its own (index e) or, redrawn, its fresh one (indices after the old paths).
    pick = torch.arange(len(sizes), device=sizes.device)
    pick[redrawn] = len(sizes) + torch.arange(len(redrawn), device=sizes.device)
    joined, joined_sizes = gather_paths(
        torch.cat([points, fresh_points]), torch.cat([sizes, fresh_sizes]), pick
    )
    set_paths(data, joined, joined_sizes, path_counts(data))
