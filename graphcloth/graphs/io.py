"""JSON form of garment graphs; loading gives back a graph equal to the one saved.

The form::

    {"kind": "skeleton" | "contour", "image_size": [W, H], "category": str | null,
     "nodes": [{"id": int, "pos": [x, y], "kind": str}, ...],
     "edges": [{"source": int, "target": int, "length": float, "path": [[x, y], ...]}, ...]}

The document's keys are the graph's attribute names (:mod:`planners.task.schema`); ``path``
appears on skeleton edges only; ``source`` is the lower node id. The form's JSON Schema is
``planners/task/graph.schema.json`` (in the installed package); loading checks it.
"""

from __future__ import annotations

import json
from numbers import Real
from pathlib import Path
from typing import Any

import networkx as nx

from graphcloth.graphs.attributes import GraphError
from planners.task.documents import check_document, check_inside, load_schema, read_json
from planners.task.schema import (
    CATEGORY,
    IMAGE_SIZE,
    KIND,
    LENGTH,
    PATH,
    POS,
    GraphKind,
    NodeKind,
)
from robots.checks import ArgumentTypeError

__all__ = [
    "GRAPH_SCHEMA",
    "check_graph",
    "graph_from_json",
    "graph_to_json",
    "load_graph",
    "save_graph",
]

#: The JSON Schema of the form, a file of :mod:`planners.task`.
GRAPH_SCHEMA = "graph.schema.json"


def graph_to_json(graph: nx.Graph) -> dict[str, Any]:
    """The JSON-ready dictionary of a garment graph.

    Raises
    ------
    TypeError
        ``graph`` is not a networkx graph.
    GraphError
        It lacks ``image_size`` or ``kind``, or a node lacks ``pos`` or ``kind``.
    """
    if not isinstance(graph, nx.Graph):
        raise ArgumentTypeError(f"graph must be a networkx.Graph, got {type(graph).__name__}")
    try:
        return _to_json(graph)
    except (KeyError, TypeError, ValueError) as error:
        raise GraphError(f"not a garment graph (see planners.task.schema): {error!r}") from error


def _to_json(graph: nx.Graph) -> dict[str, Any]:
    width, height = graph.graph[IMAGE_SIZE]
    nodes = [
        {"id": int(n), POS: [_number(c, f"node {n} {POS}") for c in data[POS]], KIND: data[KIND]}
        for n, data in sorted(graph.nodes(data=True))
    ]
    edges = []
    for u, v, data in sorted(graph.edges(data=True), key=lambda e: (min(e[:2]), max(e[:2]))):
        edge = {
            "source": int(min(u, v)),
            "target": int(max(u, v)),
            LENGTH: _number(data[LENGTH], f"edge ({u}, {v}) {LENGTH}"),
        }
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


def _number(value: Any, field: str) -> float:
    """A number of the graph as a float; strings and bools are not numbers here."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise GraphError(f"{field} must be a number, got {value!r}")
    return float(value)


def graph_from_json(document: Any, *, where: str = "graph document") -> nx.Graph:
    """Build a garment graph from its JSON dictionary (see the module docstring).

    The document is checked against ``planners/task/graph.schema.json`` and the rules its
    description lists (ids ``0..N-1``, edges between existing distinct nodes, positions in
    the image, node kinds matching the graph kind).

    Raises
    ------
    GraphError
        The first offending field, by its path in the document (``where`` names the document).
    """
    check_document(document, load_schema(GRAPH_SCHEMA), error=GraphError, where=where)
    width, height = (int(v) for v in document[IMAGE_SIZE])
    kind = document[KIND]

    def inside(xy: Any, field: str) -> None:
        check_inside(xy, (width, height), field, error=GraphError)

    graph = nx.Graph(**{KIND: kind, IMAGE_SIZE: (width, height), CATEGORY: document.get(CATEGORY)})
    for index, node in enumerate(document["nodes"]):
        field = f"{where}.nodes[{index}]"
        node_id = int(node["id"])
        if node_id in graph:
            raise GraphError(f"{field}.id = {node_id} appears twice")
        inside(node[POS], f"{field}.{POS}")
        if (node[KIND] == NodeKind.CONTOUR) != (kind == GraphKind.CONTOUR):
            raise GraphError(f"{field}.{KIND} = {node[KIND]!r} in a {kind} graph")
        graph.add_node(node_id, **{POS: tuple(float(c) for c in node[POS]), KIND: node[KIND]})
    n = graph.number_of_nodes()
    if sorted(graph.nodes) != list(range(n)):
        raise GraphError(f"{where}: node ids must be 0..N-1 (N = {n})")
    for index, edge in enumerate(document["edges"]):
        field = f"{where}.edges[{index}]"
        u, v = int(edge["source"]), int(edge["target"])
        for end, name in ((u, "source"), (v, "target")):
            if end not in graph:
                raise GraphError(f"{field}.{name} = {end} is not a node")
        if u == v:
            raise GraphError(f"{field} joins node {u} to itself")
        if graph.has_edge(u, v):
            raise GraphError(f"{field} joins nodes {u} and {v} a second time")
        attributes: dict[str, Any] = {LENGTH: float(edge[LENGTH])}
        if PATH in edge:
            if kind != GraphKind.SKELETON:
                raise GraphError(f"{field}.{PATH}: only skeleton edges have a path")
            for k, xy in enumerate(edge[PATH]):
                inside(xy, f"{field}.{PATH}[{k}]")
            attributes[PATH] = [[int(x), int(y)] for x, y in edge[PATH]]
        graph.add_edge(u, v, **attributes)
    return graph


def check_graph(graph: nx.Graph, name: str = "graph") -> nx.Graph:
    """``graph`` after checking that it follows the graph schema, as a loaded file must.

    Raises
    ------
    TypeError
        ``graph`` is not a networkx graph.
    GraphError
        The first offending attribute, named as in the JSON form (``graph.nodes[3].pos``).
    """
    graph_from_json(graph_to_json(graph), where=name)
    return graph


def save_graph(graph: nx.Graph, path: str | Path) -> None:
    """Write a garment graph as standard JSON (no ``NaN``) to ``path``.

    Raises
    ------
    GraphError
        The graph does not follow the schema (what it writes would not load back).
    OSError
        The file cannot be written.
    """
    document = graph_to_json(graph)
    graph_from_json(document, where="graph")  # what is written must load back
    Path(path).write_text(json.dumps(document, indent=1, allow_nan=False))


def load_graph(path: str | Path) -> nx.Graph:
    """Read a garment graph written by :func:`save_graph`.

    Raises
    ------
    GraphError
        The file cannot be read, is not JSON, or does not follow
        ``planners/task/graph.schema.json``; the message names the path and the field.
    """
    document = read_json(path, what="a graph", error=GraphError)
    return graph_from_json(document, where=str(path))
