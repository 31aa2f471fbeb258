"""Fused CPU kernels of the feature augmentations: one compiled call per transform call.

Why two paths. On a batch of 64 graphs a flip or a perturbation does little arithmetic; written
with torch operations its cost is the interpreter's (some 120-170 Python-level calls per flip,
300-500 per perturbation, against 57 for PyG's ``RandomFlip``). On CPU tensors the transforms
therefore hand numpy views of their tensors (``Tensor.numpy()``, no copy) and small per-graph
tables to one numba kernel call of this module, which writes every output (a flip draws its
coins there too; a perturbation, :func:`perturb_kernel`, also its leaf-parent search and its
straight paths, from :mod:`graphcloth.augment.fused_paths`, and the flip that follows it in a
composition). The torch code stays the path for every other device (CUDA) and is the
reference: the tests check that both paths give bit-for-bit equal results on random batches
(each kernel does the reference's operations in the reference's order and dtype, with no fused
multiply-add: numba does not contract ``a * b + c`` unless asked to). Square roots are
correctly rounded on both paths (:func:`graphcloth.augment.base.rounded_sqrt`; numba's are),
which is what lets a perturbation be one kernel with no torch call inside.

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

from graphcloth.augment.fused_paths import (
    BAD_EDGE,
    PATH_ERRORS,
    graph_point_ptr,
    perturb_targets,
    straighten_paths,
)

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


#: ``flip_key`` of :func:`perturb_kernel` for no flip after the perturbation.
NO_FLIP = -2
#: :func:`perturb_kernel`'s codes of an image size that is not positive and of a negative
#: graph id (after :func:`~graphcloth.augment.fused_paths.perturb_targets`'s).
BAD_SIZE, BAD_ID = 5, 6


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
    path_ptr,
    flip_key,
    flip_p,
    flip_axis,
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
    points, path_sizes, path_ptr : ndarray int64, shapes (P, 2), (E_u,), (B + 1,)
        Edge paths, as :func:`graphcloth.augment.fused_paths.straighten_paths` takes them;
        without paths, ``path_ptr`` is empty.
    flip_key : int
        :data:`NO_FLIP`; or a flip of ``flip_axis`` after the perturbation, of the graphs that
        act: all of them (-1) or those whose coin (``flip_key``, ``flip_p``) says so, as
        :func:`flip_kernel` flips.
    flip_p : float32
    flip_axis : int

    Returns
    -------
    tuple
        ``pos`` (N, 2), ``x`` float32 (N, 2) (or (0, 2)), ``edge_attr`` float32 (E, 1), path
        points (P', 2), path sizes (E_u,) and each graph's first point (B + 1,) (the input's
        where no path was made straight), whether paths were made straight, the number of
        graphs flipped,
        and an error (code, index, value: :data:`BAD_SIZE`, :data:`BAD_ID`,
        :func:`perturb_targets`'s codes, :data:`~graphcloth.augment.fused_paths.BAD_EDGE` for
        any edge, or a
        :func:`straighten_paths` code plus :data:`~graphcloth.augment.fused_paths.PATH_ERRORS`).

    Each number is made as :class:`~graphcloth.augment.perturb.PerturbNodes`'s torch path
    makes it, and the flip as :func:`flip_kernel`: a bound is the square root of its float32
    square taken in float64 and rounded to float32 (as
    :func:`graphcloth.augment.base.rounded_sqrt`), the new coordinate ``draw * bound + v``
    with two roundings, an edge's length the rounded square root of ``dx * dx + dy * dy`` of
    float32 differences; edges without a moved end keep their old length, paths without a
    moved end their points (copied a run at a time); the others become straight, stored by
    their ends (:mod:`graphcloth.augment.edges`), so that a flip after it mirrors only the
    points kept.
    """
    num_graphs, num_nodes, num_edges = len(ptr) - 1, pos.shape[0], edge_index.shape[1]
    # Every row of out and new_x is written below (a copy first would be a second pass).
    # C-ordered (their rows are read as one flat run by _normalise).
    out = np.empty((num_nodes, 2), pos.dtype)
    new_x = np.empty((x.shape[0], 2), np.float32)
    lengths = np.empty((num_edges, 1), np.float32)
    new_points, new_sizes, point_ptr = points, path_sizes, path_ptr
    indexed = graph_ids.shape[0] == 0
    for graph in range(num_graphs):
        if sizes[graph, 0] <= 0 or sizes[graph, 1] <= 0 or (not indexed and graph_ids[graph] < 0):
            error = np.zeros(3, np.int64)
            error[0] = BAD_SIZE if sizes[graph, 0] <= 0 or sizes[graph, 1] <= 0 else BAD_ID
            return out, new_x, lengths, new_points, new_sizes, point_ptr, False, 0, error
    moved, squares, error = perturb_targets(pos, ptr, acting, skeleton, node_kind, edge_index)
    if error[0]:
        return out, new_x, lengths, new_points, new_sizes, point_ptr, False, 0, error
    want_x = x.shape[0] > 0
    # The flip's coins first: where a graph flips, every x comes from the flipped positions
    # (flip_kernel's rule), so the perturbation's own x is not written at all.
    flips = np.zeros(num_graphs, np.bool_)
    flipped = 0
    if flip_key != NO_FLIP:
        hashed_key = _mix64(np.uint64(max(flip_key, 0)))
        for graph in range(num_graphs):
            flip = acting.shape[0] == 0 or acting[graph]
            if flip and flip_key >= 0:
                gid = graph if indexed else graph_ids[graph]
                state = _mix64(np.uint64(gid) * _GOLDEN + hashed_key)
                flip = np.float32(state >> np.uint64(40)) * _SCALE < flip_p
            flips[graph] = flip
            flipped += flip
    key_hash = _mix64(np.uint64(key))
    any_moved, stayed = False, 0
    for graph in range(num_graphs):
        # Node j's hash is mix64(state + j * G): the Weyl sum grows by G per node.
        gid = graph if indexed else graph_ids[graph]
        weyl = _mix64(np.uint64(gid) * _GOLDEN + key_hash)
        start, end = ptr[graph], ptr[graph + 1]
        # An acting contour's node moves within its distance to the next node of the ring
        # (the last node's, the first), read here rather than in perturb_targets.
        ring = not skeleton[graph] and (acting.shape[0] == 0 or acting[graph])
        for i in range(start, end):
            hashed = _mix64(weyl)
            weyl += _GOLDEN
            if ring:
                t = i + 1 if i + 1 < end else start
                dx = pos[t, 0] - pos[i, 0]
                dy = pos[t, 1] - pos[i, 1]
                square = dx * dx + dy * dy
            elif moved[i]:
                square = squares[i]
            else:
                # Bound 0: the reference's draw * 0 + v is v (up to the sign of a zero).
                out[i, 0], out[i, 1] = pos[i, 0], pos[i, 1]
                stayed += 1
                continue
            any_moved = True
            bound = np.float32(np.sqrt(np.float64(square)))
            # The product is rounded to float32 before the add, as the reference's.
            first = _half_draw(np.int64(hashed & _LOW_HALF), symmetric) * bound + pos[i, 0]
            second = _half_draw(np.int64(hashed >> np.uint64(32)), symmetric) * bound + pos[i, 1]
            out[i, 0], out[i, 1] = first, second
    if want_x and flipped == 0:
        # x = pos / size where a node moved; a node that stays keeps its x.
        _normalise(out, ptr, sizes, new_x)
        if stayed:
            for i in range(num_nodes):
                if not moved[i]:
                    new_x[i, 0], new_x[i, 1] = x[i, 0], x[i, 1]
    keep = old_lengths.shape[0] > 0
    for e in range(num_edges):
        s, t = edge_index[0, e], edge_index[1, e]
        if s < 0 or t < 0 or s >= num_nodes or t >= num_nodes:
            error[0], error[1] = BAD_EDGE, e
            error[2] = max(s, t) if s >= 0 and t >= 0 else min(s, t)
            return out, new_x, lengths, new_points, new_sizes, point_ptr, False, 0, error
        if keep and not (moved[s] or moved[t]):
            lengths[e, 0] = old_lengths[e, 0]
        else:
            dx = np.float32(out[s, 0] - out[t, 0])
            dy = np.float32(out[s, 1] - out[t, 1])
            lengths[e, 0] = np.float32(np.sqrt(np.float64(dx * dx + dy * dy)))
    with_paths = path_ptr.shape[0] > 0
    straightened = with_paths and any_moved
    if straightened:
        new_points, new_sizes, point_ptr, code = straighten_paths(
            edge_index, moved, points, path_sizes, path_ptr
        )
        if code:
            error[0] = PATH_ERRORS + code
            return out, new_x, lengths, new_points, new_sizes, point_ptr, False, 0, error
    if flipped == 0:
        return out, new_x, lengths, new_points, new_sizes, point_ptr, straightened, 0, error
    if with_paths and not straightened:
        new_points = points.copy()
        point_ptr = graph_point_ptr(path_sizes, path_ptr)
    axis = flip_axis
    for graph in range(num_graphs):
        if not flips[graph]:
            continue
        top = sizes[graph, axis] - 1
        for i in range(ptr[graph], ptr[graph + 1]):
            out[i, axis] = np.float64(top) - np.float64(out[i, axis])
        if with_paths:
            for k in range(point_ptr[graph], point_ptr[graph + 1]):
                new_points[k, axis] = top - new_points[k, axis]
    if want_x:
        # A flip sets x = pos / size for every graph (flip_kernel).
        _normalise(out, ptr, sizes, new_x)
    return out, new_x, lengths, new_points, new_sizes, point_ptr, straightened, flipped, error


@njit(cache=True, error_model="numpy")
def _normalise(out, ptr, sizes, new_x):
    """Write ``new_x = out / (width, height)`` of each node's graph (``out``, ``new_x`` C-ordered
    (N, 2), float32 quotients).

    The divisors are laid out beside the coordinates first, so that the divisions are one
    contiguous loop, which the compiler turns into vector divisions: one float32 division at a
    time was some 40 us of a perturbation of 256 contours (16,384 nodes), this some 18 us.
    """
    flat_out, flat_x = out.reshape(-1), new_x.reshape(-1)
    divisors = np.empty(flat_out.shape[0], np.float32)
    for graph in range(len(ptr) - 1):
        width, height = np.float32(sizes[graph, 0]), np.float32(sizes[graph, 1])
        for i in range(ptr[graph], ptr[graph + 1]):
            divisors[2 * i] = width
            divisors[2 * i + 1] = height
    for j in range(flat_out.shape[0]):
        flat_x[j] = np.float32(flat_out[j]) / divisors[j]
