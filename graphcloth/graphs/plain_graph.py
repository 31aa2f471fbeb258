"""A skeleton graph under construction, in plain dicts, turned into networkx once at the end.

:func:`graphcloth.graphs.skeleton_graph` prunes spurs, merges junctions and cuts inner
nodes on a graph that changes hundreds of times per mask; networkx's views, checks and
cache clearing cost more than the work itself there. :class:`PlainGraph` keeps networkx's
own layout -- a dict of node attributes and a dict of neighbour dicts sharing one attribute
dict per edge, all in insertion order -- so that iterating nodes, edges and neighbours gives
what the same calls on a :class:`networkx.Graph` give, in the same order, and
:meth:`PlainGraph.to_networkx` builds the graph the old code built.
"""

from __future__ import annotations

from collections.abc import Iterator

import networkx as nx
import numpy as np

from planners.task.schema import PATH, POS

__all__ = ["PlainGraph"]


class PlainGraph:
    """An undirected graph in networkx's layout (see the module docstring).

    Attributes
    ----------
    nodes : dict
        Node id -> attribute dict, in insertion order.
    adj : dict
        Node id -> {neighbour id -> the edge's attribute dict}, in insertion order.
    """

    __slots__ = ("adj", "nodes")

    def __init__(self) -> None:
        self.nodes: dict[int, dict] = {}
        self.adj: dict[int, dict[int, dict]] = {}

    def add_node(self, node: int, attributes: dict) -> None:
        """``networkx.Graph.add_node(node, **attributes)``."""
        if node not in self.nodes:
            self.adj[node] = {}
            self.nodes[node] = dict(attributes)
        else:
            self.nodes[node].update(attributes)

    def add_edge(self, u: int, v: int, attributes: dict) -> None:
        """``networkx.Graph.add_edge(u, v, **attributes)``."""
        for node in (u, v):
            if node not in self.nodes:
                self.adj[node] = {}
                self.nodes[node] = {}
        data = self.adj[u].get(v, {})
        data.update(attributes)
        self.adj[u][v] = data
        self.adj[v][u] = data

    def remove_node(self, node: int) -> None:
        """``networkx.Graph.remove_node(node)``."""
        neighbours = list(self.adj[node])
        del self.nodes[node]
        for other in neighbours:
            del self.adj[other][node]
        del self.adj[node]

    def remove_edge(self, u: int, v: int) -> None:
        """``networkx.Graph.remove_edge(u, v)``."""
        del self.adj[u][v]
        if u != v:
            del self.adj[v][u]

    def degree(self, node: int) -> int:
        """``networkx.Graph.degree[node]`` (a self-loop counts twice)."""
        neighbours = self.adj[node]
        return len(neighbours) + (node in neighbours)

    def edges(self) -> Iterator[tuple[int, int, dict]]:
        """``networkx.Graph.edges(data=True)``: each edge once, from the first node met."""
        seen = set()
        for node, neighbours in self.adj.items():
            for other, data in neighbours.items():
                if other not in seen:
                    yield node, other, data
            seen.add(node)

    def to_networkx(self, graph_attributes: dict) -> nx.Graph:
        """The graph renumbered ``0..N-1`` by (y, x) of ``pos``, each edge's ``path`` an int
        pixel list from the lower id (node, edge and neighbour orders as networkx keeps them
        when the renumbered nodes and edges are added in that order), with
        ``graph_attributes`` as its graph attributes."""
        nodes = self.nodes
        order = sorted(nodes, key=lambda n: (nodes[n][POS][1], nodes[n][POS][0]))
        mapping = {old: new for new, old in enumerate(order)}
        # networkx's own dicts, filled as add_nodes_from and add_edges_from fill them (fresh
        # attribute dicts, one shared by both directions of an edge), without their checks.
        node_dicts = {mapping[old]: dict(nodes[old]) for old in order}
        adj: dict[int, dict[int, dict]] = {new: {} for new in node_dicts}
        edges = [(u, v, mapping[u], mapping[v], data) for u, v, data in self.edges()]
        with_path = [
            (data[PATH], nodes[u][POS], a > b) for u, _, a, b, data in edges if PATH in data
        ]
        paths = iter(_paths_from_lower(with_path))
        for _, _, a, b, data in edges:
            attributes = dict(data)
            if PATH in attributes:
                attributes[PATH] = next(paths)
            if a > b:
                a, b = b, a
            datadict = adj[a].get(b, {})
            datadict.update(attributes)
            adj[a][b] = datadict
            adj[b][a] = datadict
        result = nx.Graph()
        result.graph.update(graph_attributes)
        result._node = node_dicts
        result._adj = adj
        return result


def _paths_from_lower(edges: list[tuple[np.ndarray, tuple[float, float], bool]]) -> list[list]:
    """``path_from_lower(path, start, swap)`` (:mod:`graphcloth.graphs.attributes`) for each
    ``(path, start, swap)`` of ``edges``: the same rounding and end test, one numpy pass for
    all paths."""
    if not edges:
        return []
    paths = [np.asarray(path, np.float64) for path, _, _ in edges]
    joined = np.concatenate(paths)
    points = np.rint(joined).astype(int).tolist()
    bounds = np.cumsum([0] + [len(path) for path in paths]).tolist()
    firsts = joined[bounds[:-1]].tolist()
    lasts = joined[[b - 1 for b in bounds[1:]]].tolist()
    result = []
    for k, (_, (x, y), swap) in enumerate(edges):
        (ax, ay), (bx, by) = firsts[k], lasts[k]
        ax, ay, bx, by = ax - x, ay - y, bx - x, by - y
        rows = points[bounds[k] : bounds[k + 1]]
        # Run from the end nearer the start, then backwards when the new ids swap.
        result.append(rows[::-1] if (ax * ax + ay * ay > bx * bx + by * by) != swap else rows)
    return result
