"""The node perturbation of :class:`~graphcloth.augment.perturb.PerturbNodes` on CPU tensors:
four compiled passes around two torch square roots.

1. :func:`~graphcloth.augment.fused_paths.perturb_targets`: every node's target and bound's
   square (the torch path's ``_targets``, leaf-parent search included);
2. torch's ``sqrt`` of the squares (torch's float32 ``sqrt`` is not always numpy's: see
   :mod:`graphcloth.augment.fused`);
3. :func:`~graphcloth.augment.fused.perturb_kernel`: draws, positions, ``x``, the edges'
   squared lengths, then torch's ``sqrt`` of those;
4. :func:`~graphcloth.augment.fused_paths.redraw_paths` for graphs with edge paths.

The attribute store is read once (:func:`graphcloth.augment.base.attrs`) and every tensor is
handed over as a numpy view (no copy). The result equals the torch path's bit for bit
(``tests/test_augment_fused.py``).
"""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment.base import put, set_edge_values, set_node_values
from graphcloth.augment.edges import PATH_POINTS, PATH_SIZES
from graphcloth.augment.fused import keep_lengths, perturb_kernel
from graphcloth.augment.fused_paths import (
    BAD_EDGE,
    NO_LEAVES,
    PATH_COUNT,
    SHORT_CONTOUR,
    perturb_targets,
    redraw_paths,
)
from robots.checks import ArgumentValueError

#: Stand-ins of a missing ``x`` / ``node_kind`` (the kernels take arrays).
_NO_ROWS = np.zeros((0, 2), np.float32)
_NO_KINDS = np.zeros(0, np.int64)
#: :func:`perturb_targets`'s ``acting`` for every graph.
_ALL = np.zeros(0, bool)


def perturb_fused(
    data: Data,
    stored: dict,
    pos: torch.Tensor,
    sizes: np.ndarray,
    ids: np.ndarray,
    skeleton: np.ndarray,
    where: torch.Tensor | None,
    key: int,
    symmetric: bool,
) -> None:
    """Perturb the graphs ``where`` (None: all) of ``data`` in place of the torch path.

    Parameters
    ----------
    data : Data or Batch
        The transform's private shallow copy; its ``pos``, ``x``, ``edge_attr`` and edge paths
        are replaced.
    stored : dict
        ``attrs(data)``, read once by the caller.
    pos : Tensor float32 or float64, shape (N, 2)
        Node positions (pixels), on the CPU.
    sizes : ndarray int64, shape (B, 2)
        Image (width, height) of every graph (pixels).
    ids : ndarray int64, shape (B,)
        Graph ids (:func:`graphcloth.augment.base.graph_ids`).
    skeleton : ndarray bool, shape (B,)
        Skeleton graphs (the others are contours).
    where : Tensor bool, shape (B,), or None
        Graphs that move.
    key : int
        The call's key.
    symmetric : bool
        Draws in [-1, 1) or [0, 1).

    Raises
    ------
    ValueError
        As the torch path: a contour of fewer than 2 nodes, a skeleton without ``node_kind``
        or without leaves, a leaf without exactly one neighbour, paths that do not match the
        edges.
    """
    ptr = stored["ptr"].numpy() if isinstance(data, Batch) else np.array([0, pos.shape[0]])
    acting = _ALL if where is None else where.numpy()
    kinds = stored.get("node_kind")
    if kinds is None:
        if (skeleton if where is None else acting & skeleton).any():
            raise ArgumentValueError(
                "skeleton perturbation needs data.node_kind to find the leaves"
            )
        kinds = _NO_KINDS
    elif kinds.shape != (pos.shape[0],):
        raise ArgumentValueError(
            f"data.node_kind must have shape ({pos.shape[0]},), got {tuple(kinds.shape)}"
        )
    else:
        kinds = kinds.numpy()
    host = pos.numpy()
    edge_index = stored["edge_index"].numpy()
    targets, moved, squares, error = perturb_targets(host, ptr, acting, skeleton, kinds, edge_index)
    if error[0]:
        raise _target_error(error)
    x, old = stored.get("x"), stored.get("edge_attr")
    new_pos, new_x, lengths, touched, every = perturb_kernel(
        host,
        torch.from_numpy(squares).sqrt_().numpy(),
        moved,
        ptr,
        ids,
        key,
        symmetric,
        sizes,
        _NO_ROWS if x is None else x.numpy(),
        edge_index,
    )
    if every < 0:
        bad = -1 - every
        ends = edge_index[:, bad].tolist()
        raise ArgumentValueError(f"edge {bad} has an end outside the graph's nodes: {ends}")
    values = {"pos": torch.from_numpy(new_pos)}
    if x is not None:
        values["x"] = torch.from_numpy(new_x)
    set_node_values(data, values)
    lengths = torch.from_numpy(lengths).sqrt_()
    if old is not None and every == 0:
        if old.dtype == torch.float32 and old.shape == lengths.shape:
            keep_lengths(lengths.numpy(), old.numpy(), touched)
        else:
            # Another dtype or shape: torch's promotion and broadcasting, as the torch path.
            lengths = torch.where(torch.from_numpy(touched)[:, None], lengths, old)
    set_edge_values(data, {"edge_attr": lengths})
    points = stored.get(PATH_POINTS)
    if points is not None and moved.any():
        _redraw(data, stored, new_pos, edge_index, moved, points)


def _target_error(error: np.ndarray) -> ArgumentValueError:
    """The error of a :func:`perturb_targets` code, worded as the torch path's."""
    code, index, count = (int(v) for v in error)
    if code == SHORT_CONTOUR:
        return ArgumentValueError(f"a contour needs at least 2 nodes to perturb (graph {index})")
    if code == NO_LEAVES:
        return ArgumentValueError(
            f"skeleton graph has no leaf nodes (node_kind 0) to perturb (graph {index})"
        )
    if code == BAD_EDGE:
        return ArgumentValueError(f"edge {index} has an end {count} outside the graph's nodes")
    # LEAF_NEIGHBOURS, the one code left.
    return ArgumentValueError(f"leaf node {index} has {count} neighbours, expected 1")


def _redraw(
    data: Data,
    stored: dict,
    pos: np.ndarray,
    edge_index: np.ndarray,
    moved: np.ndarray,
    points: torch.Tensor,
) -> None:
    """Redraw the paths of the edges with a moved end, in one call of
    :func:`~graphcloth.augment.fused_paths.redraw_paths`, and set the batch's path slices."""
    sizes = stored.get(PATH_SIZES)
    if sizes is None or sizes.dim() != 1 or points.dim() != 2 or points.shape[1] != 2:
        raise ArgumentValueError(
            f"edge paths need {PATH_POINTS} (P, 2) and {PATH_SIZES} (E,) tensors, got shapes "
            f"{tuple(points.shape)} and {None if sizes is None else tuple(sizes.shape)}"
        )
    batched = isinstance(data, Batch)
    path_ptr = (
        data._slice_dict[PATH_SIZES].numpy() if batched else np.array([0, len(sizes)], np.int64)
    )
    new_points, new_sizes, point_ptr, error = redraw_paths(
        pos, edge_index, moved, points.numpy(), sizes.numpy(), path_ptr
    )
    if error == PATH_COUNT:
        upper = int((edge_index[0] < edge_index[1]).sum())
        raise ArgumentValueError(
            f"{PATH_SIZES} has {len(sizes)} paths for {upper} undirected edges"
        )
    if error:
        raise ArgumentValueError(
            f"{PATH_SIZES} adds up to {int(sizes.sum())} points, {PATH_POINTS} has {len(points)}"
        )
    put(data, {PATH_POINTS: torch.from_numpy(new_points), PATH_SIZES: torch.from_numpy(new_sizes)})
    if batched:
        # The slices edges.set_paths gives (the paths per graph are as they were).
        data._slice_dict[PATH_POINTS] = torch.from_numpy(point_ptr)
        for key in (PATH_POINTS, PATH_SIZES):
            # Paths concatenate without an increment: a collated batch already has these.
            if data._inc_dict.get(key) is None:
                data._inc_dict[key] = torch.zeros(len(path_ptr) - 1, dtype=torch.long)
