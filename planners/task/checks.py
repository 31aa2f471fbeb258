"""Checks of the graphs and values the task planners take, with messages naming the argument.

A garment graph given to a planner must follow :mod:`planners.task.schema`: a
:class:`networkx.Graph` with nodes ``0..N-1``, each with a finite (x, y) ``pos``; a graph
``image_size`` of two positive integers. Numbers are checked by :mod:`robots.checks`.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

import networkx as nx

from planners.task.plan import PlanError
from planners.task.schema import IMAGE_SIZE, KIND, POS, GraphKind, NodeKind
from robots.checks import ArgumentTypeError, ArgumentValueError

__all__ = ["check_category_name", "check_graph", "check_image_size"]

_NODE_KINDS = tuple(kind.value for kind in NodeKind)
_GRAPH_KINDS = tuple(kind.value for kind in GraphKind)


def check_category_name(category: Any, name: str = "category") -> str | None:
    """``category`` if it is a non-empty string or ``None``; ``TypeError`` / ``ValueError``
    otherwise."""
    if category is not None and not isinstance(category, str):
        raise ArgumentTypeError(f"{name} must be a category name (str) or None, got {category!r}")
    if category == "":
        raise ArgumentValueError(f"{name} must be a category name or None, got the empty string")
    return category


def check_image_size(value: Any, name: str = "image_size") -> tuple[int, int]:
    """``(width, height)`` as two positive ints.

    Raises
    ------
    TypeError
        Not a pair of integers.
    ValueError
        A size below 1.
    """
    if isinstance(value, str | bytes) or not hasattr(value, "__len__") or len(value) != 2:
        raise ArgumentTypeError(f"{name} must be (width, height) in pixels, got {value!r}")
    if not all(isinstance(v, Integral) and not isinstance(v, bool) for v in value):
        raise ArgumentTypeError(f"{name} must be two integers (width, height), got {value!r}")
    width, height = int(value[0]), int(value[1])
    if width < 1 or height < 1:
        raise ArgumentValueError(f"{name} must be at least 1 x 1 pixels, got {width} x {height}")
    return width, height


def check_graph(graph: Any, name: str, *, kind: GraphKind | None = None) -> nx.Graph:
    """``graph`` after checking it is a garment graph a planner can read.

    Parameters
    ----------
    graph
        The argument.
    name
        Its name, for the messages.
    kind
        The graph kind it must be, if the planner needs one (``kind`` graph attribute; a graph
        without the attribute is accepted).

    Raises
    ------
    TypeError
        Not a :class:`networkx.Graph`.
    PlanError
        Empty, nodes not ``0..N-1``, a node without a finite (x, y) ``pos``, an unknown node
        kind, no ``image_size``, or the wrong graph kind.
    """
    if not isinstance(graph, nx.Graph) or graph.is_directed() or graph.is_multigraph():
        raise ArgumentTypeError(
            f"{name} must be an undirected networkx.Graph, got {type(graph).__name__}"
        )
    n = graph.number_of_nodes()
    if n == 0:
        raise PlanError(f"{name} has no node")
    if set(graph.nodes) != set(range(n)):
        raise PlanError(f"{name}: nodes must be numbered 0..N-1 (N = {n})")
    if IMAGE_SIZE not in graph.graph:
        raise PlanError(f"{name} has no '{IMAGE_SIZE}' graph attribute (width, height)")
    try:
        check_image_size(graph.graph[IMAGE_SIZE], f"{name}.graph['{IMAGE_SIZE}']")
    except (TypeError, ValueError) as error:
        raise PlanError(str(error)) from error
    graph_kind = graph.graph.get(KIND)
    if kind is not None and graph_kind is not None and graph_kind != kind:
        raise PlanError(f"{name} must be a {kind.value} graph, got a {graph_kind!r} graph")
    for node, data in graph.nodes(data=True):
        pos = data.get(POS)
        if (
            isinstance(pos, str | bytes)
            or not hasattr(pos, "__len__")
            or len(pos) != 2
            or not all(isinstance(c, Real) and math.isfinite(c) for c in pos)
        ):
            raise PlanError(f"{name}: node {node} needs a finite (x, y) '{POS}', got {pos!r}")
        node_kind = data.get(KIND)
        if node_kind is not None and node_kind not in _NODE_KINDS:
            raise PlanError(f"{name}: node {node} has unknown kind {node_kind!r}")
    return graph
