"""Leaf diffusion: edges between every pair of leaf nodes of a skeleton graph."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    OWN_EDGES,
    BatchTransform,
    edge_lengths,
    every_graph,
    graph_values,
    node_graph,
    require_graphs,
    require_positions,
    require_structure_free,
    set_edges,
    set_graph_values,
)
from graphcloth.augment.edges import (
    gather_paths,
    has_paths,
    mirror_flags,
    paths_of,
    set_mirror,
    set_paths,
    straight_path,
    straight_paths,
    unmirrored_points,
)
from graphcloth.augment.perturb import LEAF
from robots.checks import ArgumentValueError


def leaf_pairs(leaves: np.ndarray) -> np.ndarray:
    """All unordered pairs (P, 2) of the given leaf node ids, ``i < j``.

    Raises
    ------
    ValueError
        If there are fewer than two leaves (no pair to connect).
    """
    leaves = np.unique(np.asarray(leaves, dtype=np.int64))
    if len(leaves) < 2:
        raise ArgumentValueError(
            f"leaf diffusion needs at least 2 leaf nodes, the graph has {len(leaves)}"
        )
    return np.array(list(itertools.combinations(leaves.tolist(), 2)), dtype=np.int64)


def add_leaf_edges(graph: nx.Graph) -> nx.Graph:
    """Copy of a networkx skeleton graph with an edge between every two leaves.

    Leaves are the nodes of kind ``"leaf"`` (see :mod:`graphcloth.graphs.attributes`). Each new
    edge gets ``length`` (Euclidean, pixels) and ``path`` (straight pixel line from the lower
    node id to the higher one), as :class:`LeafDiffusion` does on a PyG ``Data``.
    """
    if graph.number_of_nodes() == 0:
        raise ArgumentValueError("graph is empty (0 nodes)")
    leaves = [node for node, kind in graph.nodes(data="kind") if kind == "leaf"]
    pairs = leaf_pairs(np.array(leaves, dtype=np.int64))
    result = graph.copy()
    for u, v in pairs.tolist():
        if result.has_edge(u, v):
            continue
        start = np.asarray(result.nodes[u]["pos"], np.float64)
        end = np.asarray(result.nodes[v]["pos"], np.float64)
        result.add_edge(
            u,
            v,
            length=float(np.float32(np.linalg.norm(end - start))),
            path=straight_path(start, end).tolist(),
        )
    return result


class LeafDiffusion(BatchTransform):
    """Add an edge between every pair of leaf nodes (``node_kind == 0``) of a skeleton graph.

    New edges are added in both directions; edges stay sorted by (source, target). Output
    attributes, the same for every graph of a batch:

    - ``edge_attr``: length in pixels, float32 (E, 1): kept for the old edges (computed where
      the input had none), the Euclidean length for the new ones;
    - ``edge_weight``: 1 on every edge (the propagation weight of the unweighted adjacency), so
      that leaf-diffused and diffused graphs carry the same attributes; graphs a
      ``RandomChoice`` leaves alone keep theirs or get 1;
    - ``path_points`` / ``path_sizes`` (if the input has them): old paths kept, a straight
      pixel path for each new edge, in the new edge order; the points are the image's
      pixels (a ``path_mirror`` of the input, :mod:`graphcloth.augment.edges`, is applied to
      the old points and comes out all False); an old straight path stored by its ends (size
      ``<= 0``) comes out with size 0, its unread points dropped
      (:func:`~graphcloth.augment.edges.gather_paths`);
    - ``structure``: ``"leaf_diffusion"`` (``"none"`` for graphs left alone that had none).

    Other edge-level attributes are dropped. On a ``Batch`` the leaf pairs of all graphs are
    found at once (leaves padded per graph), and their paths gathered in one operation.

    Raises
    ------
    ValueError
        For an empty graph, missing positions or node kinds, fewer than two leaves in a graph,
        or a graph whose edges already come from a structure augmentation.
    """

    name = "leaf_diffusion"

    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        where = every_graph(data, where)
        num_graphs = require_graphs(data)
        pos = require_positions(data)
        require_structure_free(data, where, "LeafDiffusion")
        if data.get("node_kind") is None:
            raise ArgumentValueError("leaf diffusion needs data.node_kind to find the leaves")
        batch, ptr = node_graph(data)
        device = pos.device
        total = int(ptr[-1])
        old = data.edge_index
        # Edges are keyed as u * total + v below: an index outside the graph would decode to
        # another (or a missing) node.
        if old is None or old.dim() != 2 or old.shape[0] != 2:
            raise ArgumentValueError("leaf diffusion needs data.edge_index of shape (2, E)")
        if old.numel() and (int(old.min()) < 0 or int(old.max()) >= total):
            outside = int(old.max()) if int(old.max()) >= total else int(old.min())
            raise ArgumentValueError(
                f"data.edge_index refers to node {outside}, outside the graph's {total} nodes"
            )
        if data.node_kind.shape != (total,):
            raise ArgumentValueError(
                f"data.node_kind must hold one kind per node ({total}), got shape "
                f"{tuple(data.node_kind.shape)}"
            )
        is_leaf = (data.node_kind == LEAF) & where[batch]
        leaves = torch.nonzero(is_leaf).flatten()
        leaf_graph = batch[leaves]
        counts = torch.bincount(leaf_graph, minlength=num_graphs)
        short = where & (counts < 2)
        if bool(short.any()):
            bad = int(torch.nonzero(short)[0])
            raise ArgumentValueError(
                f"leaf diffusion needs at least 2 leaf nodes, graph {bad} has {int(counts[bad])}"
            )
        # Leaves of each graph in a padded (B, L) table, then every pair i < j of a row.
        width = int(counts.max()) if len(leaves) else 0
        starts = torch.cumsum(counts, 0) - counts
        table = torch.full((num_graphs, max(width, 1)), -1, dtype=torch.long, device=device)
        table[leaf_graph, torch.arange(len(leaves), device=device) - starts[leaf_graph]] = leaves
        i, j = torch.triu_indices(width, width, offset=1, device=device)
        u, v = table[:, i].flatten(), table[:, j].flatten()
        valid = (u >= 0) & (v >= 0)
        u, v = u[valid], v[valid]
        old_key = old[0] * total + old[1]
        candidate = torch.cat([u * total + v, v * total + u])
        new_key = candidate[~torch.isin(candidate, old_key)]
        keys, order = torch.sort(torch.cat([old_key, new_key]))
        edge_index = torch.stack([keys // total, keys % total])
        is_new = order >= len(old_key)
        old_lengths = data.get("edge_attr")
        if old_lengths is None:
            old_lengths = edge_lengths(pos, old)
        lengths = edge_lengths(pos, edge_index)
        from_old = order[~is_new]
        lengths[~is_new] = old_lengths[from_old]
        old_weight = data.get("edge_weight")
        weight = torch.ones(edge_index.shape[1], dtype=torch.float32, device=device)
        if old_weight is not None:
            left_alone = ~where[batch[edge_index[0]]]
            weight[left_alone] = old_weight[order[left_alone]].to(torch.float32)
        paths = _leaf_paths(data, pos, old, edge_index, order) if has_paths(data) else None
        edge_counts = torch.bincount(batch[edge_index[0]], minlength=num_graphs)
        set_edges(data, edge_index, edge_counts, {"edge_weight": weight, "edge_attr": lengths})
        if paths is not None:
            set_paths(data, *paths)
            mirror = mirror_flags(data)
            if mirror is not None:
                set_mirror(data, torch.zeros_like(mirror))
        structures = graph_values(data, "structure")
        set_graph_values(
            data,
            "structure",
            [
                self.name if act else (old_name or OWN_EDGES)
                for act, old_name in zip(where.tolist(), structures, strict=True)
            ],
        )
        return data

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


def _leaf_paths(
    data: Data, pos: torch.Tensor, old: torch.Tensor, edge_index: torch.Tensor, order: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Paths of the new edges (one per undirected edge u < v, in edge order): the old edge's
    path, or a straight path for an added edge. ``order[e]`` is the old edge that new edge ``e``
    was (``>= E_old`` for an added edge). Returns the points, the sizes and the paths per
    graph."""
    old_upper = old[0] < old[1]
    points, sizes = paths_of(data, int(old_upper.sum()))
    # The new paths are drawn in the image as it is: the old ones first unmirrored too.
    points = unmirrored_points(data, points)
    path_of_old = torch.cumsum(old_upper.long(), 0) - 1
    upper = edge_index[0] < edge_index[1]
    source = order[upper]
    ends = edge_index[:, upper]
    new = source >= old.shape[1]
    fresh_points, fresh_sizes = straight_paths(pos[ends[0, new]], pos[ends[1, new]])
    # Old paths keep their index; added edges' paths come after them, in edge order.
    pick = torch.where(
        new,
        len(sizes) + torch.cumsum(new.long(), 0) - 1,
        path_of_old[source.clamp(max=old.shape[1] - 1)],
    )
    joined, joined_sizes = gather_paths(
        torch.cat([points, fresh_points]), torch.cat([sizes, fresh_sizes]), pick
    )
    batch, ptr = node_graph(data)
    counts = torch.bincount(batch[ends[0]], minlength=len(ptr) - 1)
    return joined, joined_sizes, counts
