"""Fused CPU kernels of the feature augmentations: one compiled pass per call.

Why two paths. On a batch of 64 graphs a flip or a perturbation does little arithmetic; written
with torch operations its cost is the interpreter's (some 120-170 Python-level calls per flip,
300-500 per perturbation, against 57 for PyG's ``RandomFlip``). On CPU tensors the transforms
therefore hand numpy views of their tensors (``Tensor.numpy()``, no copy) and small per-graph
tables to one numba kernel of this module, which writes every output in one pass (a flip draws
its coins there too; a perturbation's graph work is in :mod:`graphcloth.augment.fused_paths`).
The torch code stays the path for every other device (CUDA) and is the reference: the tests
check that both paths give bit-for-bit equal results on random batches (each kernel does the
reference's operations in the reference's order and dtype, with no fused multiply-add: numba
does not contract ``a * b + c`` unless asked to).

The CPU kernels are used for CPU tensors that do not require gradients, unless the
environment variable ``GRAPHCLOTH_FUSED`` is ``0`` when this module is imported (then
:data:`ENABLED` is False and every device takes the torch path). Kernels compile on their
first call (a few seconds) and are cached next to this module (``cache=True``), so later
processes load them.
"""

from __future__ import annotations

import os

import numpy as np
import torch
from numba import njit

#: Whether CPU tensors take the fused kernels (``GRAPHCLOTH_FUSED=0`` turns them off).
ENABLED = os.environ.get("GRAPHCLOTH_FUSED", "1") != "0"


def fused_for(tensor: torch.Tensor) -> bool:
    """Whether a transform of ``tensor`` takes the fused CPU kernels."""
    return ENABLED and tensor.device.type == "cpu" and not tensor.requires_grad


_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_FACTOR_1, _FACTOR_2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_LOW_HALF = np.uint64(0xFFFFFFFF)
_SCALE = np.float32(1.0 / (1 << 24))


@njit(cache=True)
def _mix64(x):
    """SplitMix64's finaliser of one uint64 (as :func:`graphcloth.augment.random.mix64`)."""
    x = (x ^ (x >> np.uint64(30))) * _FACTOR_1
    x = (x ^ (x >> np.uint64(27))) * _FACTOR_2
    return x ^ (x >> np.uint64(31))


@njit(cache=True)
def _half_draw(half, symmetric):
    """The draw of one 32-bit half (an int64 in [0, 2**32)) of a node's hash: its top 25 bits
    read signed, or its top 24 bits unsigned, over 2**24 (as :func:`node_draws`)."""
    if symmetric:
        # The half read as a signed 32-bit word by truncation, not by a test on its sign bit:
        # that branch goes either way at random, a misprediction every other draw.
        return np.float32(np.int32(half) >> np.int32(7)) * _SCALE
    return np.float32(half >> 8) * _SCALE


@njit(cache=True, error_model="numpy")
def flip_kernel(pos, ptr, acting, key, p, graph_ids, sizes, want_x, points, point_ptr, axis):
    """Mirror coordinate ``axis`` of the graphs that flip, with their ``x`` and path points.

    Parameters
    ----------
    pos : ndarray float32 or float64, shape (N, 2)
        Node positions (pixels).
    ptr : ndarray int64, shape (B + 1,)
        First node of every graph, then N.
    acting : ndarray bool, shape (B,) or (0,)
        Graphs that may flip (empty: all).
    key : int
        The call's key (:meth:`graphcloth.augment.random.KeySource.next_key`), or -1: no coin,
        every graph that acts flips.
    p : float32
        Probability of flipping: a graph flips where its coin, the top 24 bits of its state
        over 2**24 (:func:`graphcloth.augment.random.uniform_draws`), is below ``p``.
    graph_ids : ndarray int64, shape (B,) (read only with a key)
        Id of every graph.
    sizes : ndarray int64, shape (B, 2)
        Each graph's image (width, height) (pixels, positive: divisions are not checked).
    want_x : bool
        Whether to write ``x = pos / size`` (else an empty (0, 2) array comes back).
    points : ndarray int64, shape (P, 2)
        Edge path pixels (P = 0 without paths; then ``point_ptr`` is not read).
    point_ptr : ndarray int64, shape (B + 1,)
        First path point of every graph, then P.
    axis : int
        0 (horizontal flip, x) or 1 (vertical flip, y).

    Returns
    -------
    tuple
        New ``pos`` (N, 2), ``x`` float32 (N, 2) (or (0, 2)), ``points`` (P, 2), and the
        number of graphs that flipped.

    The mirror ``W - 1 - v`` is taken in float64 and rounded once to pos's dtype: the exact
    difference of two float32 numbers rounded to float32, as the torch path's float32
    subtraction (a double rounding through 53 bits is exact for a subtraction).
    """
    num_graphs = len(ptr) - 1
    hashed_key = _mix64(np.uint64(max(key, 0)))
    out = pos.copy()
    x = np.empty((pos.shape[0] if want_x else 0, 2), np.float32)
    # Each graph's points are copied or mirrored, in one pass over them (a skeleton graph
    # has some 40 path points per node: they are most of a flip's memory traffic).
    mirrored = np.empty_like(points)
    other = 1 - axis
    done = point_ptr[num_graphs] if points.shape[0] > 0 else 0
    mirrored[done:] = points[done:]
    flipped = 0
    for graph in range(num_graphs):
        flip = acting.shape[0] == 0 or acting[graph]
        if flip and key >= 0:
            state = _mix64(np.uint64(graph_ids[graph]) * _GOLDEN + hashed_key)
            flip = np.float32(state >> np.uint64(40)) * _SCALE < p
        top = sizes[graph, axis] - 1
        if flip:
            flipped += 1
            for i in range(ptr[graph], ptr[graph + 1]):
                out[i, axis] = np.float64(top) - np.float64(pos[i, axis])
            if points.shape[0] > 0:
                for k in range(point_ptr[graph], point_ptr[graph + 1]):
                    mirrored[k, axis] = top - points[k, axis]
                    mirrored[k, other] = points[k, other]
        elif points.shape[0] > 0:
            for k in range(point_ptr[graph], point_ptr[graph + 1]):
                mirrored[k, 0], mirrored[k, 1] = points[k, 0], points[k, 1]
        if want_x:
            width, height = np.float32(sizes[graph, 0]), np.float32(sizes[graph, 1])
            for i in range(ptr[graph], ptr[graph + 1]):
                x[i, 0] = np.float32(out[i, 0]) / width
                x[i, 1] = np.float32(out[i, 1]) / height
    return out, x, mirrored, flipped


@njit(cache=True)
def keep_lengths(lengths, old, touched):
    """Write ``old[e]`` into ``lengths[e]`` (both float32 (E, 1)) for every edge not
    ``touched``: the torch path's ``torch.where(touched[:, None], lengths, old)``, in place."""
    for e in range(touched.shape[0]):
        if not touched[e]:
            lengths[e, 0] = old[e, 0]


@njit(cache=True, error_model="numpy")
def perturb_kernel(pos, bounds, moved, ptr, graph_ids, key, symmetric, sizes, x, edge_index):
    """Move every node by its draws times its bound, with its ``x`` and its edges' lengths.

    Parameters
    ----------
    pos : ndarray float32 or float64, shape (N, 2)
        Node positions (pixels).
    bounds : ndarray, pos's dtype, shape (N,)
        Each node's bound per axis (pixels): the square root of
        :func:`graphcloth.augment.fused_paths.perturb_targets`'s squares.
    moved : ndarray bool, shape (N,)
        Nodes that move (the others keep ``x``).
    ptr : ndarray int64, shape (B + 1,)
        First node of every graph, then N.
    graph_ids : ndarray int64, shape (B,)
        Id of every graph.
    key : int
        The call's key (non-negative, :meth:`graphcloth.augment.random.KeySource.next_key`).
    symmetric : bool
        Draws in [-1, 1) or in [0, 1).
    sizes : ndarray int64, shape (B, 2)
        Image (width, height) of every graph (positive: divisions are not checked).
    x : ndarray float32, shape (N, 2) or (0, 2)
        The old ``x`` (none: shape (0, 2), and none comes back).
    edge_index : ndarray int64, shape (2, E)

    Returns
    -------
    tuple
        New ``pos`` (N, 2), ``x`` float32 (N, 2) (or (0, 2)), every edge's squared length
        float32 (E, 1), whether it has a moved end (E,) bool, and 1 where every edge has one,
        0 where not, or ``-1 - e`` for an edge ``e`` with an end outside the nodes.

    Each number is made as :class:`~graphcloth.augment.perturb.PerturbNodes`'s torch path
    makes it: the new coordinate is ``draw * bound + v`` with two roundings, a squared length
    ``dx * dx + dy * dy`` of float32 differences. Square roots are left to torch: its float32
    ``sqrt`` on the CPU is not always the correctly rounded one (numpy's and numba's are), and
    the two paths must give the same numbers.
    """
    want_x = x.shape[0] > 0
    key_hash = _mix64(np.uint64(key))
    out = np.empty_like(pos)
    new_x = np.empty_like(x)
    for graph in range(len(ptr) - 1):
        # Node j's hash is mix64(state + j * G): the Weyl sum grows by G per node.
        weyl = _mix64(np.uint64(graph_ids[graph]) * _GOLDEN + key_hash)
        width, height = np.float32(sizes[graph, 0]), np.float32(sizes[graph, 1])
        for i in range(ptr[graph], ptr[graph + 1]):
            hashed = _mix64(weyl)
            weyl += _GOLDEN
            low = np.int64(hashed & _LOW_HALF)
            high = np.int64(hashed >> np.uint64(32))
            # A float32 draw times a float64 bound is promoted exactly, as the reference's
            # .to(dtype); the product is rounded to pos's dtype before the add.
            out[i, 0] = _half_draw(low, symmetric) * bounds[i]
            out[i, 1] = _half_draw(high, symmetric) * bounds[i]
            out[i, 0] += pos[i, 0]
            out[i, 1] += pos[i, 1]
            if want_x:
                if moved[i]:
                    new_x[i, 0] = np.float32(out[i, 0]) / width
                    new_x[i, 1] = np.float32(out[i, 1]) / height
                else:
                    new_x[i, 0], new_x[i, 1] = x[i, 0], x[i, 1]
    num_edges = edge_index.shape[1]
    squares = np.empty((num_edges, 1), np.float32)
    touched = np.empty(num_edges, np.bool_)
    every = True
    num_nodes = pos.shape[0]
    for e in range(num_edges):
        s, t = edge_index[0, e], edge_index[1, e]
        if s < 0 or t < 0 or s >= num_nodes or t >= num_nodes:
            # An end outside the nodes (perturb_targets checks them only where it searches
            # leaves): the caller raises on the returned edge.
            return out, new_x, squares, touched, -1 - e
        touched[e] = moved[s] or moved[t]
        every &= touched[e]
        dx = np.float32(out[s, 0] - out[t, 0])
        dy = np.float32(out[s, 1] - out[t, 1])
        squares[e, 0] = dx * dx + dy * dy
    return out, new_x, squares, touched, 1 if every else 0
