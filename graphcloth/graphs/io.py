"""JSON form of garment graphs; loading gives back a graph equal to the one saved.

The form::

    {"kind": "skeleton" | "contour", "image_size": [W, H], "category": str | null,
     "nodes": [{"id": int, "pos": [x, y], "kind": str}, ...],
     "edges": [{"source": int, "target": int, "length": float, "path": [[x, y], ...]}, ...]}

The document's keys are the graph's attribute names (:mod:`planners.task.schema`); ``path``
appears on skeleton edges only; ``source`` is the lower node id.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import networkx as nx

from graphcloth.graphs.attributes import GraphError
from planners.task.schema import CATEGORY, IMAGE_SIZE, KIND, LENGTH, PATH, POS

__all__ = ["graph_from_json", "graph_to_json", "load_graph", "save_graph"]


def graph_to_json(graph: nx.Graph) -> dict[str, Any]:
    """The JSON-ready dictionary of a garment graph."""
    width, height = graph.graph[IMAGE_SIZE]
    nodes = [
        {"id": int(n), POS: [float(c) for c in data[POS]], KIND: data[KIND]}
        for n, data in sorted(graph.nodes(data=True))
    ]
    edges = []
    for u, v, data in sorted(graph.edges(data=True), key=lambda e: (min(e[:2]), max(e[:2]))):
        edge = {"source": int(min(u, v)), "target": int(max(u, v)), LENGTH: float(data[LENGTH])}
        if PATH in data:
            edge[PATH] = [[int(x), int(y)] for x, y in data[PATH]]
        edges.append(edge)
    return {
        KIND: graph.graph[KIND],
        IMAGE_SIZE: [int(width), int(height)],
        CATEGORY: graph.graph.get(CATEGORY),
        "nodes": nodes,
        "edges": edges,
    }


def graph_from_json(document: dict[str, Any]) -> nx.Graph:
    """Build a garment graph from its JSON dictionary (see the module docstring)."""
    try:
        graph = nx.Graph(
            **{
                KIND: document[KIND],
                IMAGE_SIZE: tuple(int(v) for v in document[IMAGE_SIZE]),
                CATEGORY: document.get(CATEGORY),
            }
        )
        for node in document["nodes"]:
            graph.add_node(
                int(node["id"]), **{POS: tuple(float(c) for c in node[POS]), KIND: node[KIND]}
            )
        for edge in document["edges"]:
            attributes: dict[str, Any] = {LENGTH: float(edge[LENGTH])}
            if PATH in edge:
                attributes[PATH] = [[int(x), int(y)] for x, y in edge[PATH]]
            graph.add_edge(int(edge["source"]), int(edge["target"]), **attributes)
    except (KeyError, TypeError, ValueError) as error:
        raise GraphError(f"not a garment graph document: {error!r}") from error
    if sorted(graph.nodes) != list(range(graph.number_of_nodes())):
        raise GraphError("graph document node ids must be 0..N-1")
    return graph


def save_graph(graph: nx.Graph, path: str | Path) -> None:
    """Write a garment graph as JSON to ``path``."""
    Path(path).write_text(json.dumps(graph_to_json(graph), indent=1))


def load_graph(path: str | Path) -> nx.Graph:
    """Read a garment graph written by :func:`save_graph`."""
    try:
        document = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise GraphError(f"cannot read a graph from {path}: {error}") from error
    return graph_from_json(document)
