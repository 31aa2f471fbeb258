"""Tiny rings at a skeleton's branch ends, read as the leaves they stand for.

Thinning can close a branch's last few pixels into a ring of two or three nodes (a cuff's
corner a pixel wide, a pinhole in the mask near a limb's end). A fold plan then finds no
leaf at that limb's end and picks another leaf in its place (a corner folded under, a
neck corner). :func:`without_end_rings` turns each such ring back into the branch's end:
the ring node farthest from where the ring meets the rest of the skeleton becomes a leaf,
the ring's other nodes go. Rings through the body (a hole joined on two sides) stay.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from robots.checks import check_number

__all__ = ["without_end_rings"]

# A ring is a branch's end when its perimeter is at most this share of the square root of
# the garment's area (the rings thinning leaves are a few pixels round; tuned on long sleeve
# tops with a corner under, seeds 0-99).
_RING = 0.1


def _perimeter(graph: nx.Graph, cycle: list[int]) -> float:
    """Length (pixels) round ``cycle`` along the graph's edges."""
    return float(
        sum(graph.edges[a, b]["length"] for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True))
    )


def _end_ring(graph: nx.Graph, longest: float) -> tuple[int, int, list[int]] | None:
    """One ring of perimeter at most ``longest`` that meets the rest of the graph at a
    single node: (that node, the ring node farthest from it, the ring's other nodes)."""
    for cycle in nx.cycle_basis(graph):
        if _perimeter(graph, cycle) > longest:
            continue
        ring = set(cycle)
        joins = [n for n in cycle if any(m not in ring for m in graph.neighbors(n))]
        if len(joins) != 1:
            continue
        join = joins[0]
        at = np.asarray(graph.nodes[join]["pos"], np.float64)
        rest = [n for n in cycle if n != join]
        end = max(rest, key=lambda n: float(np.linalg.norm(np.asarray(graph.nodes[n]["pos"]) - at)))
        return join, end, [n for n in rest if n != end]
    return None


def without_end_rings(skeleton: nx.Graph, size: float, *, ring: float = _RING) -> nx.Graph:
    """A copy of ``skeleton`` with each tiny ring at a branch's end made that branch's leaf.

    Parameters
    ----------
    skeleton : networkx.Graph
        Skeleton graph (nodes ``0..N-1`` with ``pos`` and ``kind``; edges with ``length``
        and ``path``).
    size : float
        Square root of the garment's area (pixels), positive.
    ring : float
        Longest perimeter of a ring read as a branch's end, share of ``size``, positive.

    Returns
    -------
    networkx.Graph
        Nodes renumbered ``0..M-1`` in their old order (the same graph, copied, when there
        is no such ring).
    """
    size = check_number(size, "size", minimum=0.0, low_open=True)
    ring = check_number(ring, "ring", minimum=0.0, low_open=True)
    graph = skeleton.copy()
    changed = False
    while (found := _end_ring(graph, ring * size)) is not None:
        join, end, dropped = found
        graph.remove_nodes_from(dropped)
        if not graph.has_edge(join, end):
            a = np.asarray(graph.nodes[join]["pos"], np.float64)
            b = np.asarray(graph.nodes[end]["pos"], np.float64)
            graph.add_edge(
                join,
                end,
                path=np.rint(np.vstack([a, b])).astype(int).tolist(),
                length=float(np.linalg.norm(b - a)),
            )
        if graph.degree[end] == 1:
            graph.nodes[end]["kind"] = "leaf"
        if graph.degree[join] == 2:
            graph.nodes[join]["kind"] = "inner"
        changed = True
    if not changed:
        return graph
    return nx.convert_node_labels_to_integers(graph, ordering="sorted")
