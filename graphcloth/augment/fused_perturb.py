"""The fused CPU kernel of a node perturbation, and of the flip after it in a composition.

:func:`perturb_kernel` is the whole of :class:`~graphcloth.augment.perturb.PerturbNodes` on
CPU tensors in one compiled call (see :mod:`graphcloth.augment.fused` for why there are two
paths, and :mod:`graphcloth.augment.perturb_fused` for the Python side that calls it); its
graph work, targets and straight paths, is :mod:`graphcloth.augment.fused_paths`'.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from graphcloth.augment.fused import (
    _GOLDEN,
    _SCALE,
    BAD_ID,
    BAD_SIZE,
    NO_FLIP,
    _coins,
    _mix64,
    _normalise,
    mirror_graphs,
)
from graphcloth.augment.fused_paths import (
    BAD_EDGE,
    PATH_ERRORS,
    perturb_targets,
    straighten_paths,
)


@njit(cache=True, error_model="numpy")
def perturb_kernel(
    pos,
    ptr,
    acting,
    skeleton,
    node_kind,
    edge_index,
    graph_ids,
    key,
    symmetric,
    sizes,
    x,
    old_lengths,
    points,
    path_sizes,
    flip_key,
    flip_p,
    flip_axis,
    mirror,
    want_mirror,
):
    """A whole node perturbation, and the flip after it in a composition, in one call.

    Parameters
    ----------
    pos : ndarray float32, shape (N, 2)
        Node positions (pixels).
    ptr, acting, skeleton, node_kind, edge_index
        As :func:`graphcloth.augment.fused_paths.perturb_targets` takes them.
    graph_ids : ndarray int64, shape (B,) or (0,)
        Id of every graph (empty: its index in the batch).
    key : int
        The perturbation's key (non-negative, :meth:`graphcloth.augment.random.KeySource.next_key`).
    symmetric : bool
        Draws in [-1, 1) or in [0, 1).
    sizes : ndarray int64, shape (B, 2)
        Image (width, height) of every graph (checked positive: :data:`BAD_SIZE`).
    x : ndarray float32, shape (N, 2) or (0, 2)
        The old ``x`` (none: shape (0, 2), and none comes back).
    old_lengths : ndarray float32, shape (E, 1) or (0, 1)
        The old ``edge_attr`` (kept for the edges without a moved end), or none.
    points, path_sizes : ndarray int64, shapes (P, 2), (E_u,)
        Edge paths, as :func:`graphcloth.augment.fused_paths.straighten_paths` takes them;
        without paths, ``path_sizes`` is empty and ``points`` (0, 2).
    flip_key : int
        :data:`NO_FLIP`; or a flip of ``flip_axis`` after the perturbation, of the graphs that
        act: all of them (-1) or those whose coin (``flip_key``, ``flip_p``) says so, as
        :func:`flip_kernel` flips.
    flip_p : float32
    flip_axis : int
    mirror, want_mirror
        The paths' mirror flags and whether to give new ones, as :func:`flip_kernel` takes
        them (``want_mirror`` where a flip follows and the graphs have paths).

    Returns
    -------
    tuple
        (``pos`` (N, 2), ``x`` float32 (N, 2) (or (0, 2)), ``edge_attr`` float32 (E, 1)),
        the path sizes (E_u,) (the input's where no path was made straight; the points never
        change), whether paths were made straight, the number of
        graphs flipped, the new mirror flags (as :func:`flip_kernel`'s), and an error (code,
        index, value: :data:`BAD_SIZE`, :data:`BAD_ID`, :func:`perturb_targets`'s codes,
        :data:`~graphcloth.augment.fused_paths.BAD_EDGE` for any edge, or a
        :func:`straighten_paths` code plus :data:`~graphcloth.augment.fused_paths.PATH_ERRORS`).

    Each number is made as :class:`~graphcloth.augment.perturb.PerturbNodes`'s torch path
    makes it, and the flip as :func:`flip_kernel`: a bound is the correctly rounded float32
    square root of its float32 square (as :func:`graphcloth.augment.base.rounded_sqrt`), the
    new coordinate ``draw * bound + v`` with two roundings for every node (a node that stays
    has bound 0), an edge's length the rounded square root of ``dx * dx + dy * dy`` of float32
    differences; edges without a moved end keep their old length, paths without a moved end
    their sizes; the others become straight, stored by their ends, their sizes negated
    (:mod:`graphcloth.augment.edges`). The square roots, the divisions of ``x`` and the
    draws each run as a loop of their own over contiguous arrays, which the compiler turns
    into vector instructions (one square root at a time was most of a contour's call).
    """
    num_graphs, num_nodes, num_edges = len(ptr) - 1, pos.shape[0], edge_index.shape[1]
    # Every row of out and new_x is written below (a copy first would be a second pass).
    # C-ordered (their rows are read as one flat run by _normalise).
    out = np.empty((num_nodes, 2), pos.dtype)
    new_x = np.empty((x.shape[0], 2), np.float32)
    lengths = np.empty((num_edges, 1), np.float32)
    new_mirror = np.zeros((num_graphs if want_mirror else 0, 2), np.bool_)
    nodes = (out, new_x, lengths)
    new_sizes = path_sizes
    indexed = graph_ids.shape[0] == 0
    error = np.zeros(3, np.int64)
    for graph in range(num_graphs):
        if sizes[graph, 0] <= 0 or sizes[graph, 1] <= 0 or (not indexed and graph_ids[graph] < 0):
            error[0] = BAD_SIZE if sizes[graph, 0] <= 0 or sizes[graph, 1] <= 0 else BAD_ID
            return nodes, new_sizes, False, 0, new_mirror, error
    moved, squares, error = perturb_targets(pos, ptr, acting, skeleton, node_kind, edge_index)
    if error[0]:
        return nodes, new_sizes, False, 0, new_mirror, error
    # The flip's coins first: where a graph flips, every x comes from the flipped positions
    # (flip_kernel's rule), so the perturbation's own x is not written at all.
    flips = np.zeros(num_graphs, np.bool_)
    flipped = 0
    if flip_key != NO_FLIP:
        flipped = _coins(acting, flip_key, flip_p, graph_ids, flips)
    if want_mirror:
        for graph in range(num_graphs):
            if mirror.shape[0] > 0:
                new_mirror[graph, 0], new_mirror[graph, 1] = mirror[graph, 0], mirror[graph, 1]
            new_mirror[graph, flip_axis] ^= flips[graph]
    # An acting contour's node moves within its distance to the next node of the ring (the
    # last node's, the first): its square here, a leaf's from perturb_targets, 0 elsewhere.
    _ring_squares(pos, ptr, acting, skeleton, squares)
    for i in range(num_nodes):
        squares[i] = np.sqrt(squares[i])
    _move(pos, ptr, graph_ids, key, symmetric, squares, out)
    stayed = num_nodes
    for i in range(num_nodes):
        stayed -= moved[i]
    want_x = x.shape[0] > 0
    if want_x and flipped == 0:
        # x = pos / size where a node moved; a node that stays keeps its x.
        _normalise(out, ptr, sizes, new_x)
        if stayed:
            for i in range(num_nodes):
                if not moved[i]:
                    new_x[i, 0], new_x[i, 1] = x[i, 0], x[i, 1]
    code, bad = _edge_lengths(out, ptr, edge_index, lengths)
    if code:
        error[0], error[1] = code, bad
        s, t = edge_index[0, bad], edge_index[1, bad]
        error[2] = max(s, t) if s >= 0 and t >= 0 else min(s, t)
        return nodes, new_sizes, False, 0, new_mirror, error
    if old_lengths.shape[0] > 0 and stayed:
        for e in range(num_edges):
            if not (moved[edge_index[0, e]] or moved[edge_index[1, e]]):
                lengths[e, 0] = old_lengths[e, 0]
    # (No paths: both empty. Points but no sizes is an error straighten_paths finds.)
    straightened = (path_sizes.shape[0] > 0 or points.shape[0] > 0) and stayed < num_nodes
    if straightened:
        new_sizes, code = straighten_paths(edge_index, moved, points, path_sizes)
        if code:
            error[0] = PATH_ERRORS + code
            return nodes, new_sizes, False, 0, new_mirror, error
    if flipped == 0:
        return nodes, new_sizes, straightened, 0, new_mirror, error
    # Into a new array: in place, the compiler cannot rule out overlap of its input and
    # output, and the loop stays scalar (some 12 us of 256 contours, where the copy is 2).
    mirrored = np.empty_like(out)
    mirror_graphs(out, ptr, sizes, flips, flip_axis, mirrored)
    if want_x:
        # A flip sets x = pos / size for every graph (flip_kernel).
        _normalise(mirrored, ptr, sizes, new_x)
    nodes = (mirrored, new_x, lengths)
    return nodes, new_sizes, straightened, flipped, new_mirror, error


@njit(cache=True, error_model="numpy")
def _ring_squares(pos, ptr, acting, skeleton, squares):
    """Write into ``squares`` (N,) the square of each acting contour node's distance to the
    next node of its ring (``dx * dx + dy * dy`` of float32 differences; the last node's
    next is its graph's first); other entries are left as they are."""
    num_graphs, num_nodes = len(ptr) - 1, pos.shape[0]
    every = True
    for graph in range(num_graphs):
        every &= not skeleton[graph] and (acting.shape[0] == 0 or acting[graph])
    flat = pos.reshape(-1)
    if every and num_nodes > 1:
        # Every graph a ring: one loop over the whole batch, then each graph's last node.
        _consecutive_squares(flat, 0, num_nodes - 1, squares)
    for graph in range(num_graphs):
        if skeleton[graph] or not (acting.shape[0] == 0 or acting[graph]):
            continue
        start, end = ptr[graph], ptr[graph + 1]
        if not every:
            _consecutive_squares(flat, start, end - 1, squares)
        dx = pos[start, 0] - pos[end - 1, 0]
        dy = pos[start, 1] - pos[end - 1, 1]
        squares[end - 1] = dx * dx + dy * dy


@njit(cache=True, error_model="numpy")
def _consecutive_squares(flat, start, stop, squares):
    """``squares[i]`` for i in [start, stop): the square of the distance from node i to node
    i + 1 of the flat positions ``flat`` (2N,) (``dx * dx + dy * dy`` of float32 differences).

    Flat unsigned indices: the loop has no wraparound test and no 2-D indexing, so it compiles
    to vector instructions (its (N, 2) form had stayed scalar, some 8 us of 256 contours).
    """
    one, two, three = np.uint64(1), np.uint64(2), np.uint64(3)
    for i in range(np.uint64(start), np.uint64(stop)):
        dx = flat[two * i + two] - flat[two * i]
        dy = flat[two * i + three] - flat[two * i + one]
        squares[i] = dx * dx + dy * dy


@njit(cache=True, error_model="numpy")
def _move(pos, ptr, graph_ids, key, symmetric, bounds, out):
    """Write into ``out`` (N, 2) every node's new position ``draw * bound + v`` per axis (the
    product rounded to float32 before the add, as the reference's), ``bounds`` (N,) the nodes'
    bounds (0 where a node stays) and the draws those of
    :func:`graphcloth.augment.random.node_draws` (empty ``graph_ids``: batch indices).

    Three loops that compile to vector instructions, where one loop over the nodes hashing,
    drawing and moving had stayed scalar (some 18 us of 256 contours, now some 5): node i's
    64-bit hash ``mix64(base + i * G)``, ``base`` its graph's state less its first node's
    ``i * G``; the bounds laid out per coordinate; then one pass over the 2N coordinates, the
    hashes read as 2N 32-bit halves (little-endian: a node's low half, axis 0, first).
    """
    num_nodes = pos.shape[0]
    indexed = graph_ids.shape[0] == 0
    key_hash = _mix64(np.uint64(key))
    hashes = np.empty(num_nodes, np.uint64)
    for graph in range(len(ptr) - 1):
        gid = graph if indexed else graph_ids[graph]
        base = _mix64(np.uint64(gid) * _GOLDEN + key_hash) - np.uint64(ptr[graph]) * _GOLDEN
        for i in range(np.uint64(ptr[graph]), np.uint64(ptr[graph + 1])):
            hashes[i] = _mix64(base + i * _GOLDEN)
    spread = np.empty(2 * num_nodes, bounds.dtype)
    one, two = np.uint64(1), np.uint64(2)
    for i in range(np.uint64(num_nodes)):
        spread[two * i] = bounds[i]
        spread[two * i + one] = bounds[i]
    flat, moved = pos.reshape(-1), out.reshape(-1)
    if symmetric:
        # A half read as a signed 32-bit word, its top 25 bits kept (as node_draws).
        signed = hashes.view(np.int32)
        for j in range(np.uint64(2 * num_nodes)):
            draw = np.float32(signed[j] >> np.int32(7)) * _SCALE
            moved[j] = draw * spread[j] + flat[j]
    else:
        unsigned = hashes.view(np.uint32)
        for j in range(np.uint64(2 * num_nodes)):
            draw = np.float32(unsigned[j] >> np.uint32(8)) * _SCALE
            moved[j] = draw * spread[j] + flat[j]


@njit(cache=True, error_model="numpy")
def _edge_lengths(out, ptr, edge_index, lengths):
    """Write every edge's length (the rounded square root of ``dx * dx + dy * dy`` of float32
    differences) into ``lengths`` (E, 1) of the nodes ``out`` (N, 2) of the graphs ``ptr``
    (B + 1,); return (0, 0), or (:data:`BAD_EDGE`, the first edge with an end outside the
    nodes)."""
    num_nodes, num_edges = out.shape[0], edge_index.shape[1]
    sources, targets = edge_index[0], edge_index[1]
    # A contour's layout checks its own ends (all in range where it holds).
    if _ring_lengths(out, ptr, sources, targets, lengths.reshape(-1)):
        return 0, 0
    # The ends checked first, by their smallest and largest (a loop without a branch, which
    # vectorises); the gathers then read unsigned indices, with no wraparound test.
    low, high = 0, 0
    for e in range(num_edges):
        low = min(low, min(sources[e], targets[e]))
        high = max(high, max(sources[e], targets[e]))
    if low < 0 or high >= num_nodes:
        for e in range(num_edges):
            s, t = sources[e], targets[e]
            if s < 0 or t < 0 or s >= num_nodes or t >= num_nodes:
                return BAD_EDGE, e
    # Each end's row gathered as one 64-bit word (both float32 coordinates), in loops of their
    # own; then the differences, squares and roots in one contiguous loop, which vectorises
    # (a loop of four float32 gathers per edge was some 26 us of 256 contours, this some 19).
    rows = out.reshape(-1).view(np.uint64)
    ends = np.empty((2, num_edges), np.uint64)
    for e in range(num_edges):
        ends[0, e] = rows[np.uint64(sources[e])]
    for e in range(num_edges):
        ends[1, e] = rows[np.uint64(targets[e])]
    first, second = ends[0].view(np.float32), ends[1].view(np.float32)
    flat, one, two = lengths.reshape(-1), np.uint64(1), np.uint64(2)
    for e in range(np.uint64(num_edges)):
        dx = first[two * e] - second[two * e]
        dy = first[two * e + one] - second[two * e + one]
        # Correctly rounded square roots, as numpy's and CUDA's.
        flat[e] = np.sqrt(dx * dx + dy * dy)
    return 0, 0


@njit(cache=True, error_model="numpy")
def _ring_lengths(out, ptr, sources, targets, flat):
    """Write into ``flat`` (E,) every edge's length, as :func:`_edge_lengths`, where the edges
    are laid out as a contour's (``contour_graph``'s, collated): node i's two edges at 2i and
    2i + 1, to i - 1 then i + 1, but at each graph's first and last node; return whether
    they are, with every end in range (if not, ``flat`` is left partly written).

    Such an edge's length is that of the pair (i - 1, i) or (i, i + 1), one root per node from
    one contiguous loop (``dx`` of an edge and of its reverse differ only by an exact
    negation: the same square), where a gather of both ends per directed edge was most of a
    contour's call (some 19 us of 256 contours; this, some 10). A graph's first and last
    node's edges are computed as they are.
    """
    num_nodes, num_edges = out.shape[0], sources.shape[0]
    if num_edges != 2 * num_nodes or num_nodes < 2 or ptr[0] != 0 or ptr[-1] != num_nodes:
        return False
    for graph in range(len(ptr) - 1):
        # Graphs in order: their nodes' edges then cover all edges, once.
        if ptr[graph + 1] < ptr[graph]:
            return False
    # Any difference from the layout, ORed: a loop without a branch and with unsigned
    # indices, which vectorises (with a test per edge it was some 24 us of 256 contours).
    bad, one, two = np.int64(0), np.uint64(1), np.uint64(2)
    for graph in range(len(ptr) - 1):
        start, stop = 2 * ptr[graph] + 2, 2 * ptr[graph + 1] - 2
        if stop <= start:
            continue
        for e in range(np.uint64(start), np.uint64(stop)):
            node = np.int64(e >> one)
            bad |= (sources[e] - node) | (targets[e] - node + 1 - 2 * np.int64(e & one))
    if bad:
        return False
    roots = np.empty(num_nodes, np.float32)
    _consecutive_squares(out.reshape(-1), 0, num_nodes - 1, roots)
    roots[num_nodes - 1] = 0.0
    for i in range(num_nodes):
        roots[i] = np.sqrt(roots[i])
    for i in range(one, np.uint64(num_nodes)):
        flat[two * i] = roots[i - one]
        flat[two * i + one] = roots[i]
    for graph in range(len(ptr) - 1):
        start, end = ptr[graph], ptr[graph + 1]
        if end == start:
            continue
        for e in (2 * start, 2 * start + 1, 2 * end - 2, 2 * end - 1):
            s, t = sources[e], targets[e]
            if s < 0 or t < 0 or s >= num_nodes or t >= num_nodes:
                return False
            dx = out[s, 0] - out[t, 0]
            dy = out[s, 1] - out[t, 1]
            flat[e] = np.sqrt(dx * dx + dy * dy)
    return True
