"""What every garment graph carries, and small helpers shared by the graph builders.

Node attributes: ``pos`` — (x, y) in pixels; ``kind`` — a :class:`NodeKind` value.
Edge attributes: ``length`` — pixels; skeleton edges also carry ``path``, the (x, y) pixels
of the branch from the lower node id to the higher one.
Graph attributes: ``kind`` (``"skeleton"`` or ``"contour"``), ``image_size`` (W, H) and
``category`` (a garment category name or ``None``).

Positions and lengths are quantised to 1/256 pixel. The quantum is far below any image
precision, and such numbers are exact in float32, so graphs survive the float32 tensors of
PyTorch Geometric and JSON unchanged.
"""

from __future__ import annotations

from enum import StrEnum

import networkx as nx
import numpy as np

__all__ = [
    "GraphError",
    "NodeKind",
    "QUANTUM",
    "leaves",
    "node_positions",
    "path_length",
    "quantize",
    "relabel_by_position",
]

QUANTUM = 1.0 / 256.0


class GraphError(ValueError):
    """A mask or graph that cannot give (or is not) a valid garment graph."""


class NodeKind(StrEnum):
    """Kinds of graph node. Their integer codes (order here) are used in PyG tensors."""

    LEAF = "leaf"
    JUNCTION = "junction"
    INNER = "inner"
    CONTOUR = "contour"

    @property
    def code(self) -> int:
        return list(NodeKind).index(self)


def quantize(value: np.ndarray | float) -> np.ndarray | float:
    """Round to the nearest multiple of :data:`QUANTUM` (pixels), as float64."""
    rounded = np.round(np.asarray(value, np.float64) / QUANTUM) * QUANTUM
    return float(rounded) if np.ndim(rounded) == 0 else rounded


def path_length(path: np.ndarray) -> float:
    """Length in pixels of a polyline given as an ``(K, 2)`` array of points."""
    path = np.asarray(path, np.float64)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def node_positions(graph: nx.Graph) -> np.ndarray:
    """``(N, 2)`` float64 array of node positions (x, y), in node order ``0..N-1``."""
    return np.array([graph.nodes[n]["pos"] for n in range(graph.number_of_nodes())], np.float64)


def leaves(graph: nx.Graph) -> list[int]:
    """Node ids of kind ``leaf``, ascending."""
    return [n for n, kind in graph.nodes(data="kind") if kind == NodeKind.LEAF.value]


def relabel_by_position(graph: nx.Graph) -> nx.Graph:
    """Renumber nodes ``0..N-1`` by (y, x) and store edge paths as int pixel lists, low id first.

    A deterministic numbering makes graphs from the same mask identical and plans readable.
    """
    order = sorted(graph.nodes, key=lambda n: (graph.nodes[n]["pos"][1], graph.nodes[n]["pos"][0]))
    mapping = {old: new for new, old in enumerate(order)}
    result = nx.Graph()
    result.graph.update(graph.graph)
    for old in order:
        result.add_node(mapping[old], **graph.nodes[old])
    for u, v, data in graph.edges(data=True):
        a, b = mapping[u], mapping[v]
        attributes = dict(data)
        if "path" in attributes:
            path = np.asarray(attributes["path"], np.float64)
            start = np.asarray(graph.nodes[u]["pos"])
            if np.sum((path[0] - start) ** 2) > np.sum((path[-1] - start) ** 2):
                path = path[::-1]
            if a > b:
                path = path[::-1]
            attributes["path"] = np.rint(path).astype(int).tolist()
        if a > b:
            a, b = b, a
        result.add_edge(a, b, **attributes)
    return result
