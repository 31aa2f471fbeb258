"""JSON form of garment graphs; loading gives back a graph equal to the one saved.

The form::

    {"kind": "skeleton" | "contour", "image_size": [W, H], "category": str | null,
     "nodes": [{"id": int, "pos": [x, y], "kind": str}, ...],
     "edges": [{"source": int, "target": int, "length": float, "path": [[x, y], ...]}, ...]}

``path`` appears on skeleton edges only; ``source`` is the lower node id.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import networkx as nx

from graphcloth.graphs.attributes import GraphError

__all__ = ["graph_from_json", "graph_to_json", "load_graph", "save_graph"]


def graph_to_json(graph: nx.Graph) -> dict[str, Any]:
    """The JSON-ready dictionary of a garment graph."""
    width, height = graph.graph["image_size"]
    nodes = [
        {"id": int(n), "pos": [float(c) for c in data["pos"]], "kind": data["kind"]}
        for n, data in sorted(graph.nodes(data=True))
    ]
    edges = []
    for u, v, data in sorted(graph.edges(data=True), key=lambda e: (min(e[:2]), max(e[:2]))):
        edge = {"source": int(min(u, v)), "target": int(max(u, v)), "length": float(data["length"])}
        if "path" in data:
            edge["path"] = [[int(x), int(y)] for x, y in data["path"]]
        edges.append(edge)
    return {
        "kind": graph.graph["kind"],
        "image_size": [int(width), int(height)],
        "category": graph.graph.get("category"),
        "nodes": nodes,
        "edges": edges,
    }


def graph_from_json(document: dict[str, Any]) -> nx.Graph:
    """Build a garment graph from its JSON dictionary (see the module docstring)."""
    try:
        graph = nx.Graph(
            kind=document["kind"],
            image_size=tuple(int(v) for v in document["image_size"]),
            category=document.get("category"),
        )
        for node in document["nodes"]:
            graph.add_node(
                int(node["id"]), pos=tuple(float(c) for c in node["pos"]), kind=node["kind"]
            )
        for edge in document["edges"]:
            attributes: dict[str, Any] = {"length": float(edge["length"])}
            if "path" in edge:
                attributes["path"] = [[int(x), int(y)] for x, y in edge["path"]]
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
