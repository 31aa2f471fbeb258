"""Leaf diffusion: edges between every pair of leaf nodes of a skeleton graph."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    GraphTransform,
    require_nodes,
    require_positions,
    require_structure_free,
)
from graphcloth.augment.edges import (
    coalesce_edges,
    edge_lengths,
    straight_path,
    undirected_pairs,
)

LEAF = 0


def leaf_pairs(leaves: np.ndarray) -> np.ndarray:
    """All unordered pairs (P, 2) of the given leaf node ids, ``i < j``.

    Raises
    ------
    ValueError
        If there are fewer than two leaves (no pair to connect).
    """
    leaves = np.unique(np.asarray(leaves, dtype=np.int64))
    if len(leaves) < 2:
        raise ValueError(f"leaf diffusion needs at least 2 leaf nodes, the graph has {len(leaves)}")
    return np.array(list(itertools.combinations(leaves.tolist(), 2)), dtype=np.int64)


def add_leaf_edges(graph: nx.Graph) -> nx.Graph:
    """Copy of a networkx skeleton graph with an edge between every two leaves.

    Leaves are the nodes of kind ``"leaf"`` (see :mod:`graphcloth.graphs.attributes`). Each new
    edge gets ``length`` (Euclidean, pixels) and ``path`` (straight pixel line from the lower
    node id to the higher one), as :class:`LeafDiffusion` does on a PyG ``Data``.
    """
    if graph.number_of_nodes() == 0:
        raise ValueError("graph is empty (0 nodes)")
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


class LeafDiffusion(GraphTransform):
    """Add an edge between every pair of leaf nodes (``node_kind == 0``) of a skeleton graph.

    New edges are added in both directions with their Euclidean length (pixels) as weight and a
    straight pixel path in ``edge_path``; existing edges keep their weights and paths. Edges stay
    sorted and ``edge_path`` follows the new edge order; ``data.structure`` is set to
    ``"leaf_diffusion"``.

    Raises
    ------
    ValueError
        For an empty graph, missing positions or node kinds, or fewer than two leaves.
    """

    def _transform_graph(self, data: Data) -> Data:
        num_nodes = require_nodes(data)
        pos = require_positions(data)
        require_structure_free(data, "LeafDiffusion")
        if data.get("node_kind") is None:
            raise ValueError("leaf diffusion needs data.node_kind to find the leaves")
        leaves = torch.nonzero(data.node_kind == LEAF).flatten().numpy()
        pairs = leaf_pairs(leaves)
        old_pairs = undirected_pairs(data.edge_index)
        known = set(old_pairs)
        new_pairs = np.array([p for p in pairs.tolist() if tuple(p) not in known], np.int64)
        old_paths = {}
        if data.get("edge_path") is not None:
            old_paths = dict(zip(old_pairs, data.edge_path, strict=True))
        edge_index, edge_weight = data.edge_index, data.get("edge_weight")
        if edge_weight is None:
            edge_weight = edge_lengths(pos, edge_index)
        if len(new_pairs):
            new_edges = torch.from_numpy(np.concatenate([new_pairs.T, new_pairs.T[::-1]], axis=1))
            edge_index = torch.cat([edge_index, new_edges], dim=1)
            edge_weight = torch.cat([edge_weight, edge_lengths(pos, new_edges)])
        data.edge_index, data.edge_weight = coalesce_edges(edge_index, edge_weight)
        if "edge_path" in data:
            points = pos.numpy()
            data.edge_path = [
                old_paths[pair]
                if pair in old_paths
                else straight_path(points[pair[0]], points[pair[1]])
                for pair in undirected_pairs(data.edge_index)
            ]
        data.num_nodes = num_nodes
        data.structure = "leaf_diffusion"
        return data
