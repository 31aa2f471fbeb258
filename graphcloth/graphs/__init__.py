"""Garment graphs: skeleton graphs (for folding) and contour graphs (for flattening).

Graphs are :class:`networkx.Graph` objects (see :mod:`graphcloth.graphs.attributes` for the
attributes they carry); they convert to and from PyTorch Geometric ``Data`` and JSON.
``to_pyg`` / ``from_pyg`` import torch only when called, so importing this package stays fast.
"""

from graphcloth.graphs.attributes import GraphError, GraphKind, NodeKind, leaves, node_positions
from graphcloth.graphs.contour import contour_graph
from graphcloth.graphs.io import check_graph, graph_from_json, graph_to_json, load_graph, save_graph
from graphcloth.graphs.region import single_garment
from graphcloth.graphs.skeleton import skeleton_graph

__all__ = [
    "GraphError",
    "GraphKind",
    "NodeKind",
    "check_graph",
    "contour_graph",
    "from_pyg",
    "graph_from_json",
    "graph_to_json",
    "leaves",
    "load_graph",
    "node_positions",
    "save_graph",
    "single_garment",
    "skeleton_graph",
    "to_pyg",
]


def __getattr__(name: str):
    if name in ("to_pyg", "from_pyg"):
        from graphcloth.graphs import pyg

        return getattr(pyg, name)
    raise AttributeError(f"module 'graphcloth.graphs' has no attribute {name!r}")
