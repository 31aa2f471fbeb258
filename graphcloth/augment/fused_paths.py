"""Fused CPU kernels of a node perturbation's graph work: its targets and its straight paths.

:func:`perturb_targets` finds every node's target (a skeleton leaf's parent, a contour node's
next node) and the square of its bound; :func:`straighten_paths` makes straight the paths of
the edges with a moved end (stored by their ends, their sizes negated:
:mod:`graphcloth.augment.edges`) and keeps the others. Both run inside
:func:`graphcloth.augment.fused_perturb.perturb_kernel`'s one call. Each does in one compiled pass
what :func:`graphcloth.augment.perturb._targets` and ``_straighten_moved_paths`` (with
:func:`graphcloth.augment.edges.straighten_paths`) do with torch operations, number for number:
``tests/test_augment_fused.py`` checks both paths equal bit for bit (see
:mod:`graphcloth.augment.fused` for why there are two).

Errors come back as codes (a kernel does not build messages); the caller raises them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Error codes of :func:`perturb_targets` (0: none).
SHORT_CONTOUR, NO_LEAVES, BAD_EDGE, LEAF_NEIGHBOURS = 1, 2, 3, 4
#: Error codes of :func:`straighten_paths` (0: none).
PATH_COUNT, POINT_COUNT = 1, 2
#: What :func:`graphcloth.augment.fused_perturb.perturb_kernel` adds to a
#: :func:`straighten_paths` code (its codes then follow :func:`perturb_targets`'s).
PATH_ERRORS = 10


@njit(cache=True)
def perturb_targets(pos, ptr, acting, skeleton, node_kind, edge_index):
    """Which nodes move, and the square of each node's bound (its distance to its target).

    Parameters
    ----------
    pos, ptr : ndarray
        Node positions (N, 2) in pixels and the graphs' first nodes (B + 1,), as in
        :func:`graphcloth.augment.fused.flip_kernel`.
    acting : ndarray bool, shape (B,) or (0,)
        Graphs the perturbation moves (empty: all).
    skeleton : ndarray bool, shape (B,)
        Skeleton graphs (the others are contours).
    node_kind : ndarray int64, shape (N,) or (0,)
        Node kinds (0: a leaf); read only for the skeletons that act (the caller checks its
        length).
    edge_index : ndarray int64, shape (2, E)

    Returns
    -------
    moved : ndarray bool, shape (N,)
    squares : ndarray, pos's dtype, shape (N,)
        ``dx * dx + dy * dy`` of ``pos[parent] - pos[i]`` for a skeleton's leaf, its bound's
        square (see :func:`graphcloth.augment.fused_perturb.perturb_kernel` for its root); 0 for the
        other nodes. A contour node's target, its next node in its graph's ring (the last
        node's is the first), is read by :func:`~graphcloth.augment.fused_perturb.perturb_kernel` in
        its own pass over the nodes (a pass here to write the squares and one there to read
        them was a sixth of a contour perturbation).
    error : ndarray int64, shape (3,)
        Code (:data:`SHORT_CONTOUR`, :data:`NO_LEAVES`, :data:`BAD_EDGE`,
        :data:`LEAF_NEIGHBOURS`, or 0), then the graph (the edge, the first bad leaf) and the
        edge's end out of range (the leaf's number of distinct neighbours). Checks run in that
        order; the torch path's come in the same order (its indexing raises for a bad end).
        Edge ends are checked here only where a leaf is searched (else by ``perturb_kernel``).
    """
    num_nodes = pos.shape[0]
    moved = np.zeros(num_nodes, np.bool_)
    squares = np.zeros(num_nodes, pos.dtype)
    error = np.zeros(3, np.int64)
    every = acting.shape[0] == 0
    for graph in range(len(ptr) - 1):
        acts = every or acting[graph]
        if acts and not skeleton[graph] and ptr[graph + 1] - ptr[graph] < 2:
            error[0], error[1] = SHORT_CONTOUR, graph
            return moved, squares, error
    num_graphs = len(ptr) - 1
    is_leaf = np.zeros(num_nodes, np.bool_)
    skeletons = every
    for graph in range(num_graphs):
        skeletons &= skeleton[graph]
    if skeletons and num_graphs > 0:
        # Every graph an acting skeleton: the leaves marked in one pass over the nodes, each
        # graph's count read off a running count (a loop over each graph's few nodes ends
        # once per graph, a mispredicted branch: some 1.5 us of 256 skeletons).
        running = np.empty(num_nodes + 1, np.int64)
        running[0] = 0
        for i in range(num_nodes):
            is_leaf[i] = node_kind[i] == 0
            running[i + 1] = running[i] + is_leaf[i]
        for graph in range(num_graphs):
            if running[ptr[graph + 1]] - running[ptr[graph]] <= 0:
                error[0], error[1] = NO_LEAVES, graph
                return moved, squares, error
        _leaf_bounds(pos, edge_index, is_leaf, moved, squares, error)
        return moved, squares, error
    any_leaf = False
    for graph in range(num_graphs):
        start, end = ptr[graph], ptr[graph + 1]
        if not (every or acting[graph]):
            continue
        if not skeleton[graph]:
            moved[start:end] = True
            continue
        leaves = 0
        for i in range(start, end):
            is_leaf[i] = node_kind[i] == 0
            leaves += is_leaf[i]
        if leaves == 0:
            error[0], error[1] = NO_LEAVES, graph
            return moved, squares, error
        any_leaf = True
    if any_leaf:
        _leaf_bounds(pos, edge_index, is_leaf, moved, squares, error)
    return moved, squares, error


@njit(cache=True)
def _leaf_bounds(pos, edge_index, is_leaf, moved, squares, error):
    """:func:`perturb_targets`'s leaves: each leaf of the acting skeletons (``is_leaf`` (N,)
    bool) gets ``moved`` and the square of the distance to its parent, or ``error`` its
    code."""
    num_nodes = pos.shape[0]
    # The kernels index arrays by edge ends unchecked: an end outside the nodes is refused
    # before any is read (the first such edge; without leaves, perturb_kernel checks them in
    # its own pass over the edges). The smallest and largest end first, a loop without a
    # branch, which vectorises; the edges one by one only where one is out.
    sources, targets = edge_index[0], edge_index[1]
    low, high = 0, 0
    for e in range(edge_index.shape[1]):
        low = min(low, min(sources[e], targets[e]))
        high = max(high, max(sources[e], targets[e]))
    if low < 0 or high >= num_nodes:
        for e in range(edge_index.shape[1]):
            s, t = sources[e], targets[e]
            if s < 0 or t < 0 or s >= num_nodes or t >= num_nodes:
                error[0], error[1], error[2] = (
                    BAD_EDGE,
                    e,
                    max(s, t) if s >= 0 and t >= 0 else min(s, t),
                )
                return
    # A leaf's parent: its one neighbour (repeated edges count once; self-loops not at all).
    parent = np.full(num_nodes, -1, np.int64)
    conflict = np.zeros(num_nodes, np.bool_)
    for e in range(edge_index.shape[1]):
        s, t = np.uint64(sources[e]), np.uint64(targets[e])
        if is_leaf[s] and s != t:
            if parent[s] < 0:
                parent[s] = t
            elif parent[s] != t:
                conflict[s] = True
    for i in range(num_nodes):
        if is_leaf[i]:
            if conflict[i] or parent[i] < 0:
                error[0], error[1], error[2] = LEAF_NEIGHBOURS, i, _neighbours(edge_index, i)
                return
            moved[i] = True
            dx = pos[parent[i], 0] - pos[i, 0]
            dy = pos[parent[i], 1] - pos[i, 1]
            squares[i] = dx * dx + dy * dy


@njit(cache=True)
def _neighbours(edge_index, node):
    """Number of distinct neighbours of ``node`` (as a source, self-loops left out)."""
    seen = set()
    for e in range(edge_index.shape[1]):
        if edge_index[0, e] == node and edge_index[1, e] != node:
            seen.add(edge_index[1, e])
    return len(seen)


@njit(cache=True)
def straighten_paths(edge_index, moved, points, sizes):
    """The edge paths' new sizes, every path of an edge with a moved end made straight: stored
    by its ends, its size negated (``-|s|``) and its points left where they are, unread
    (:mod:`graphcloth.augment.edges`; nothing is copied or compacted).

    Parameters
    ----------
    edge_index : ndarray int64, shape (2, E)
        Edges; path k belongs to the k-th edge with ``source < target``.
    moved : ndarray bool, shape (N,)
    points : ndarray int64, shape (P, 2)
        The paths' pixels, one path after the other (each path's ``|s|`` points); only their
        count is read.
    sizes : ndarray int64, shape (E_u,)
        Points of every path (``<= 0``: a straight one).

    Returns
    -------
    sizes : ndarray int64, shape (E_u,)
    error : int
        :data:`PATH_COUNT` (not one path per undirected edge), :data:`POINT_COUNT` (sizes whose
        ``|s|`` do not add up to the points) or 0.

    As :func:`graphcloth.augment.edges.straighten_paths` of the paths whose edge has a moved
    end, number for number.
    """
    num_paths = len(sizes)
    # One pass over the edges: each path's new size, and the checks (paths per edge first).
    new_sizes = np.empty(num_paths, np.int64)
    k, total = 0, 0
    for e in range(edge_index.shape[1]):
        s, t = edge_index[0, e], edge_index[1, e]
        if s < t:
            if k < num_paths:
                size = abs(sizes[k])
                total += size
                new_sizes[k] = -size if moved[s] or moved[t] else sizes[k]
            k += 1
    if k != num_paths:
        return sizes, PATH_COUNT
    if total != points.shape[0]:
        return sizes, POINT_COUNT
    return new_sizes, 0
