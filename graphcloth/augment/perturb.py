"""Node perturbation: skeleton leaves move within the distance to their parent, contour nodes
within the distance to the next node along the contour.

On float32 CPU tensors the whole call is one fused kernel call
(:mod:`graphcloth.augment.perturb_fused`: targets and leaf parents, draws, bounds, ``x``, edge
lengths, straight paths, and a flip that follows in a composition); other devices and float64
positions take the torch operations of :meth:`PerturbNodes.apply_then_flip`, the reference the
kernel is tested equal to, bit for bit.
"""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    BatchTransform,
    attrs,
    edge_lengths,
    gather_rows,
    graph_ids,
    graph_values,
    host_ptr,
    node_graph,
    node_rows,
    put,
    require_image_sizes,
    require_positions,
    require_structure_free,
    rounded_sqrt,
    set_edge_values,
    set_node_values,
)
from graphcloth.augment.edges import (
    PATH_SIZES,
    has_paths,
    paths_of,
    straighten_paths,
)
from graphcloth.augment.flips import _Flip, normalised_positions
from graphcloth.augment.fused import fused_for
from graphcloth.augment.perturb_fused import (
    KINDS,
    batch_inputs,
    fusable,
    perturb_fused,
    skeletons,
)
from graphcloth.augment.random import KeySource, Rng, node_draws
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


def _leaf_parents(
    edge_index: torch.Tensor, is_leaf: torch.Tensor, num_nodes: int
) -> tuple[torch.Tensor, torch.Tensor]:
    """Every node marked in ``is_leaf`` (N,) and its parent, its single neighbour: two (L,)
    tensors.

    Raises
    ------
    ValueError
        If a leaf does not have exactly one neighbour.
    """
    source, target = edge_index
    from_leaf = is_leaf.index_select(0, source) & (source != target)
    leaf, neighbour = source[from_leaf], target[from_leaf]
    counts = torch.bincount(leaf, minlength=num_nodes)
    if not torch.equal(counts, is_leaf.long()):
        # Not one edge out of every leaf: count distinct neighbours (repeated edges count once).
        pairs = torch.unique(leaf * num_nodes + neighbour)
        leaf, neighbour = pairs // num_nodes, pairs % num_nodes
        counts = torch.bincount(leaf, minlength=num_nodes)
        wrong = is_leaf & (counts != 1)
        if bool(wrong.any()):
            bad = int(torch.nonzero(wrong)[0])
            raise ArgumentValueError(
                f"leaf node {bad} has {int(counts[bad])} neighbours, expected 1"
            )
    return leaf, neighbour


class PerturbNodes(BatchTransform):
    """Random node perturbation for skeleton and contour graphs (``data.graph_kind``).

    - skeleton: each leaf (``node_kind == 0``) moves by an offset whose magnitude per axis is
      uniform in ``[0, d(leaf, parent)]``; other nodes stay. The moved edges become straight
      segments: their paths (``path_points``, ``path_sizes``) are stored by their ends, their
      sizes negated and their points left in ``path_points`` unread, so nothing is copied or
      compacted (:mod:`graphcloth.augment.edges`, whose
      :func:`~graphcloth.augment.edges.draw_paths` gives every path's pixels).
    - contour: every node moves by at most ``d(i, i + 1)`` per axis, ``i + 1`` being the next
      node of its own graph's ring (node ``N - 1``'s next is node 0).

    Works on a ``Data`` or a whole ``Batch`` at once (one hash per node gives its two axes'
    draws, by :func:`graphcloth.augment.random.node_draws`'s rule, so a graph moves the same
    alone or in a batch). On float32 CPU tensors the whole call, and a flip that follows it in
    a :class:`~graphcloth.augment.compose.Compose`, is one call of
    :func:`graphcloth.augment.fused_perturb.perturb_kernel`; bounds and lengths are correctly
    rounded square roots on every path (:func:`graphcloth.augment.base.rounded_sqrt`).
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
        Offsets per axis uniform in ``[-d, d)`` (default; the sign is uniform) or in
        ``[0, d)``.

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
        return self.apply_then_flip(data, where, None)

    def apply_then_flip(self, data: Data, where: torch.Tensor | None, flip: _Flip | None) -> Data:
        """This perturbation of the graphs ``where`` (None: all) of ``data``, then ``flip``'s
        ``_apply`` (a :class:`HorizontalFlip` or :class:`VerticalFlip`, or None), as
        :class:`~graphcloth.augment.compose.Compose` applies the two one after the other; on
        float32 CPU tensors both in one kernel call (the same numbers, the same keys drawn in
        the same order)."""
        stored = attrs(data)
        inputs = batch_inputs(data, stored)
        if inputs is None:
            pos = require_positions(data)
            sizes = require_image_sizes(data)
            require_structure_free(data, where, "PerturbNodes")
            kinds = graph_values(data, "graph_kind")
            skeleton = skeletons(kinds)
            if skeleton is None:
                bad = next(kind for kind in kinds if kind not in KINDS)
                raise ArgumentValueError(
                    f"data.graph_kind must be 'skeleton' or 'contour', got {bad!r}"
                )
            if fused_for(pos) and fusable(stored, pos):
                inputs = (pos, host_ptr(data), sizes, graph_ids(data), skeleton)
        key = self.keys.next_key()
        if inputs is not None:
            # The flip's key after this one's, as when it is applied after.
            perturb_fused(
                data,
                stored,
                inputs,
                where,
                key,
                self.symmetric,
                None if flip is None else flip.kernel_flip(),
            )
            return data
        ptr = host_ptr(data)
        targets, moved = _targets(data, pos, ptr, skeleton, where)
        # Node i may move by |pos[t] - pos[i]| per axis, t its target (itself where it stays,
        # which bounds it to 0). (d * d) @ ones(2, 2) puts d_x^2 + d_y^2 in both columns: a
        # full (N, 2) operand for the draws (multiplying by 1 is exact, as in edge_lengths).
        step = gather_rows(pos, targets) - pos
        step.mul_(step)
        bounds = rounded_sqrt(step @ torch.ones(2, 2, dtype=pos.dtype, device=pos.device))
        draws = node_draws(key, graph_ids(data), ptr, symmetric=self.symmetric)
        new_pos = torch.from_numpy(draws).to(pos.device, pos.dtype).mul_(bounds).add_(pos)
        values = {"pos": new_pos}
        x = stored.get("x")
        if x is not None:
            node_sizes = node_rows(sizes.astype(np.float32), data, pos.device)
            normalised = normalised_positions(new_pos, node_sizes)
            values["x"] = (
                normalised if moved is None else torch.where(moved[:, None], normalised, x)
            )
        set_node_values(data, values)
        edge_index = stored["edge_index"]
        lengths = edge_lengths(new_pos, edge_index)
        old = stored.get("edge_attr")
        if old is not None and moved is not None:
            touched = moved.index_select(0, edge_index[0]) | moved.index_select(0, edge_index[1])
            lengths = torch.where(touched[:, None], lengths, old)
        set_edge_values(data, {"edge_attr": lengths})
        if has_paths(data):
            _straighten_moved_paths(data, moved)
        return data if flip is None else flip._apply(data, where)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(symmetric={self.symmetric})"


def _targets(
    data: Data, pos: torch.Tensor, ptr: np.ndarray, skeleton: np.ndarray, where: torch.Tensor | None
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """Each node's target (N,) (its parent for a leaf, the next node of its ring for a
    contour node, itself where it stays) and which nodes move (N,) bool, None for all
    (``skeleton`` (B,) bool: the skeleton graphs)."""
    num_nodes = len(pos)
    device = pos.device
    acting = np.ones(len(skeleton), bool) if where is None else where.cpu().numpy()
    counts = np.diff(ptr)
    contour = acting & ~skeleton
    if contour.any() and (counts[contour] < 2).any():
        raise ArgumentValueError("a contour needs at least 2 nodes to perturb")
    # The next node along each graph's own ring: i + 1, or its graph's first node; made on
    # the host (a function of ptr only).
    targets = np.arange(1, num_nodes + 1)
    targets[ptr[1:] - 1] = ptr[:-1]
    if contour.all():
        return torch.from_numpy(targets).to(device), None
    node_contour = np.repeat(contour, counts)
    targets = np.where(node_contour, targets, np.arange(num_nodes))
    targets = torch.from_numpy(targets).to(device)
    moved = torch.from_numpy(node_contour).to(device)
    leafy = acting & skeleton
    if leafy.any():
        node_kind = attrs(data).get("node_kind")
        if node_kind is None:
            raise ArgumentValueError(
                "skeleton perturbation needs data.node_kind to find the leaves"
            )
        is_leaf = node_kind == LEAF
        if not leafy.all():
            is_leaf &= torch.from_numpy(np.repeat(leafy, counts)).to(device)
        batch, _ = node_graph(data)
        leaves_per_graph = torch.bincount(batch[is_leaf], minlength=len(skeleton)).cpu().numpy()
        if (leaves_per_graph[leafy] == 0).any():
            raise ArgumentValueError("skeleton graph has no leaf nodes (node_kind 0) to perturb")
        leaf, parent = _leaf_parents(attrs(data)["edge_index"], is_leaf, num_nodes)
        targets[leaf] = parent
        moved |= is_leaf
    return targets, moved


def _straighten_moved_paths(data: Data, moved: torch.Tensor | None) -> None:
    """Make straight, stored by their ends (:func:`graphcloth.augment.edges.straighten_paths`),
    the paths of the edges of ``data`` with a moved end (``moved`` (N,), None: all nodes).

    Only ``path_sizes`` changes: every graph keeps its paths and its points, so a batch's
    slices stay as they are."""
    if moved is not None and not bool(moved.any()):
        return
    source, target = attrs(data)["edge_index"]
    upper = source < target
    points, sizes = paths_of(data, int(upper.sum()))
    if moved is None:
        straight = torch.ones(len(sizes), dtype=torch.bool, device=sizes.device)
    else:
        straight = moved.index_select(0, source[upper]) | moved.index_select(0, target[upper])
    _, sizes = straighten_paths(points, sizes, straight)
    put(data, {PATH_SIZES: sizes})
