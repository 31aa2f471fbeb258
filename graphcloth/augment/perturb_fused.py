"""The node perturbation of :class:`~graphcloth.augment.perturb.PerturbNodes` on CPU tensors,
with the flip after it in a composition: one call of
:func:`graphcloth.augment.fused_perturb.perturb_kernel` (through
:func:`graphcloth.augment.fused_at.perturb_at`).

The kernel finds every node's target (leaf parents included), draws, bounds, moves the nodes,
writes ``x``, the edge lengths and the straight paths, and flips, all in one pass over the
batch: the attribute store is read once (:func:`graphcloth.augment.base.attrs`), every tensor
is handed over by its address (no copy, :mod:`graphcloth.augment.fused_at`), and the results
are set without PyG's cache lookup (:func:`graphcloth.augment.base.put`). The result equals
the torch path's bit for bit (``tests/test_augment_fused.py``); positions must be float32
(see :func:`graphcloth.augment.base.rounded_sqrt` for why float64 ones take the torch path).
"""

from __future__ import annotations

import functools

import numpy as np
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment.base import (
    OWN_EDGES,
    graph_ids,
    put,
    require_image_sizes,
    set_edge_values,
    slice_tables,
)
from graphcloth.augment.edges import (
    PATH_MIRROR,
    PATH_POINTS,
    PATH_SIZES,
    mirror_flags,
    set_mirror,
)
from graphcloth.augment.fused import BAD_ID, BAD_SIZE, NO_FLIP, batch_tensors
from graphcloth.augment.fused_at import perturb_at
from graphcloth.augment.fused_paths import (
    BAD_EDGE,
    NO_LEAVES,
    PATH_COUNT,
    PATH_ERRORS,
    SHORT_CONTOUR,
)
from robots.checks import ArgumentValueError

#: The graph kinds a perturbation knows.
KINDS = frozenset({"skeleton", "contour"})


def batch_inputs(
    data: Data, stored: dict
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None, np.ndarray] | None:
    """``(pos, ptr, sizes, ids, skeleton)`` of a CPU batch that the fused kernel takes as it
    is (the arguments of :func:`perturb_fused`), or None where an input needs the full checks
    of the torch path's (``require_positions``, ``require_image_sizes``, ``graph_ids``...).

    The batch's own tensors are handed over (:func:`graphcloth.augment.fused.batch_tensors`,
    float32 ``pos``), every ``graph_kind`` known and no ``structure`` but the garment's own
    edges.
    """
    arrays = batch_tensors(data, stored, float64=False)
    if arrays is None or not fusable(stored, arrays[0]):
        return None
    kinds, structures = stored.get("graph_kind"), stored.get("structure")
    # the kernel reads one kind per graph without bounds checks: a list of another length
    # (a hand-made batch) takes the torch path, which says what is wrong
    if not isinstance(kinds, list) or len(kinds) != arrays[1].shape[0] - 1:
        return None
    skeleton = skeletons(kinds)
    if skeleton is None:
        return None
    if structures is not None and (
        not isinstance(structures, list)
        or structures.count(None) + structures.count(OWN_EDGES) != len(structures)
    ):
        return None
    return (*arrays, skeleton)


def skeletons(kinds: list) -> np.ndarray | None:
    """Which graphs (B,) bool of ``graph_kind`` values ``kinds`` are skeletons; None where a
    kind is not one of :data:`KINDS`.

    Counted with ``list.count`` (a loop in C): a generator over the kinds of 256 graphs took
    some 13 us, a tenth of a call.
    """
    count = kinds.count("skeleton")
    if count == len(kinds):
        return _uniform_kinds(count, True)
    if count + kinds.count("contour") != len(kinds):
        return None
    if count == 0:
        return _uniform_kinds(len(kinds), False)
    return np.array([kind == "skeleton" for kind in kinds])


@functools.lru_cache(maxsize=64)
def _uniform_kinds(count: int, skeleton: bool) -> np.ndarray:
    """A read-only (count,) bool array of ``skeleton``, made once per count (``np.full`` is some
    4 us, a tenth of a call)."""
    kinds = np.full(count, skeleton)
    kinds.flags.writeable = False
    return kinds


def fusable(stored: dict, pos: torch.Tensor) -> bool:
    """Whether the fused kernel makes exactly the torch path's result for attributes
    ``stored`` and positions ``pos``: float32 positions (see the module's docstring), ``x``
    absent or float32 (N, 2) and ``edge_attr`` absent or float32 (E, 1), the rows the kernel
    writes; ``pos`` contiguous (the kernel reads it as one flat run); and every tensor the
    kernel reads on the CPU, of the dtype it reads (int64 ``edge_index`` (2, E),
    ``node_kind`` and edge paths: :func:`graphcloth.augment.fused_at.perturb_at`), as the
    kernel reads them at their addresses."""
    x, lengths = stored.get("x"), stored.get("edge_attr")
    edges, kinds = stored["edge_index"], stored.get("node_kind")
    points, sizes = stored.get(PATH_POINTS), stored.get(PATH_SIZES)
    return (
        pos.dtype is torch.float32
        and pos.is_contiguous()
        and edges.dtype is torch.int64
        and edges.dim() == 2
        and edges.shape[0] == 2
        and edges.is_cpu
        and (x is None or (x.dtype is torch.float32 and x.shape == pos.shape and x.is_cpu))
        and (
            lengths is None
            or (
                lengths.dtype is torch.float32
                and lengths.shape == (edges.shape[1], 1)
                and lengths.is_cpu
            )
        )
        and (kinds is None or (kinds.dtype is torch.int64 and kinds.is_cpu))
        and (points is None or (points.dtype is torch.int64 and points.is_cpu))
        and (sizes is None or (sizes.dtype is torch.int64 and sizes.is_cpu))
    )


def perturb_fused(
    data: Data,
    stored: dict,
    inputs: tuple,
    where: torch.Tensor | None,
    key: int,
    symmetric: bool,
    flip: tuple[int, float, int] | None = None,
) -> None:
    """Perturb the graphs ``where`` (None: all) of ``data`` in place of the torch path.

    Parameters
    ----------
    data : Data or Batch
        The transform's private shallow copy; its ``pos``, ``x``, ``edge_attr`` and edge paths
        are replaced.
    stored : dict
        ``attrs(data)``, read once by the caller (:func:`fusable` holds).
    inputs : tuple
        ``(pos, ptr, sizes, ids, skeleton)``: node positions float32 (N, 2) (pixels, on the
        CPU), each graph's first node (B + 1,), image (width, height) int64 (B, 2) (pixels),
        graph ids int64 (B,) (:func:`graphcloth.augment.base.graph_ids`; None: the batch
        indices), tensors or numpy arrays on the host, and which graphs (B,) bool are
        skeletons (the others are contours), a numpy array.
    where : Tensor bool, shape (B,), or None
        Graphs that move.
    key : int
        The call's key.
    symmetric : bool
        Draws in [-1, 1) or [0, 1).
    flip : (key, p, axis), optional
        The flip that follows in a composition: its key (-1 for p = 1,
        :data:`~graphcloth.augment.fused.NO_FLIP` for p = 0), probability and axis
        (:func:`~graphcloth.augment.fused_perturb.perturb_kernel`'s ``flip_*``), or None.

    Raises
    ------
    ValueError
        As the torch path: a contour of fewer than 2 nodes, a skeleton without ``node_kind``
        or without leaves, a leaf without exactly one neighbour, an edge end outside the
        nodes, paths that do not match the edges.
    """
    pos, ptr, sizes, ids, skeleton = inputs
    num_nodes = pos.shape[0]
    if where is not None and (where.dtype != torch.bool or where.shape != skeleton.shape):
        raise ArgumentValueError(
            f"where must be a ({len(skeleton)},) bool tensor, got {where.dtype} "
            f"{tuple(where.shape)}"
        )
    kinds = stored.get("node_kind")
    if kinds is None:
        if (skeleton if where is None else where.numpy() & skeleton).any():
            raise ArgumentValueError(
                "skeleton perturbation needs data.node_kind to find the leaves"
            )
    elif kinds.shape != (num_nodes,):
        raise ArgumentValueError(
            f"data.node_kind must have shape ({num_nodes},), got {tuple(kinds.shape)}"
        )
    # A class test through the MRO: isinstance goes through PyG's ABCMeta (some 0.2 us).
    batched = Batch in type(data).__mro__
    x, old, points = stored.get("x"), stored.get("edge_attr"), stored.get(PATH_POINTS)
    mirror = path_sizes = None
    if points is not None:
        path_sizes = _path_sizes(stored, points)
        # The flags are read only by a flip that follows.
        mirror = None if flip is None else mirror_flags(data)
    edge_index = stored["edge_index"]
    flip_key, flip_p, flip_axis = (NO_FLIP, 0.0, 0) if flip is None else flip
    # Each input C-contiguous on the CPU (fusable, batch_tensors and the checks above say
    # dtypes and shapes), held here for the call; its address and rows go to the kernel, in
    # one pass (three comprehensions over them were some 1.5 us of a call). A batch's tensors
    # are already contiguous (tested inline: a call per input was some 0.7 us a call).
    held, addresses, rows = [], [], []
    for value in (
        pos,
        ptr,
        where,
        kinds,
        edge_index,
        ids,
        sizes,
        x,
        old,
        points,
        path_sizes,
        mirror,
    ):
        if value is None:
            addresses.append(0)
            rows.append(0)
            continue
        if type(value) is not torch.Tensor or not value.is_contiguous():
            value = _contiguous(value)
            held.append(value)
        addresses.append(value.data_ptr())
        rows.append(value.shape[0])
    rows[4] = edge_index.shape[1]
    nodes, new_sizes, straightened, flipped, new_mirror, error = perturb_at(
        tuple(addresses),
        tuple(rows),
        skeleton,
        key,
        symmetric,
        flip_key,
        np.float32(flip_p),
        flip_axis,
        flip is not None and points is not None,
    )
    if error[0]:
        if error[0] in (BAD_SIZE, BAD_ID):
            # The full checks word the error (and raise it).
            require_image_sizes(data)
            graph_ids(data)
        raise _kernel_error(error, edge_index, points, path_sizes)
    # pos, x, the path sizes and their flags are the input's keys where it has them (then they
    # have their slices: the paths' are unchanged, as every graph keeps its paths and points);
    # edge_attr and the flags may be new: one put, then slices for them.
    new_pos, new_x, lengths = nodes
    values = {"pos": torch.from_numpy(new_pos), "edge_attr": torch.from_numpy(lengths)}
    if x is not None:
        values["x"] = torch.from_numpy(new_x)
    if straightened:
        values[PATH_SIZES] = torch.from_numpy(new_sizes)
    if flip is not None and points is not None and (flipped or mirror is None):
        values[PATH_MIRROR] = torch.from_numpy(new_mirror)
    put(data, values)
    if batched:
        slices = slice_tables(data)[0]
        if "edge_attr" not in slices:
            set_edge_values(data, {"edge_attr": values["edge_attr"]})
        if PATH_MIRROR in values and PATH_MIRROR not in slices:
            set_mirror(data, values[PATH_MIRROR])


def _path_sizes(stored: dict, points: torch.Tensor) -> torch.Tensor:
    """The edge paths' sizes (E_u,), the paths' points (P, 2) and sizes checked for shape."""
    sizes = stored.get(PATH_SIZES)
    if sizes is None or sizes.dim() != 1 or points.dim() != 2 or points.shape[1] != 2:
        raise ArgumentValueError(
            f"edge paths need {PATH_POINTS} (P, 2) and {PATH_SIZES} (E,) tensors, got shapes "
            f"{tuple(points.shape)} and {None if sizes is None else tuple(sizes.shape)}"
        )
    return sizes


def _contiguous(value: torch.Tensor | np.ndarray | None) -> torch.Tensor | None:
    """``value`` as a C-contiguous tensor sharing its memory where it is one (None stays
    None)."""
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(value))
    return value if value.is_contiguous() else value.contiguous()


def _kernel_error(
    error: tuple[int, int, int],
    edge_index: torch.Tensor,
    points: torch.Tensor | None,
    sizes: torch.Tensor | None,
) -> ArgumentValueError:
    """The error of a :func:`~graphcloth.augment.fused_perturb.perturb_kernel` code, worded as the
    torch path's."""
    code, index, value = error
    if code == SHORT_CONTOUR:
        return ArgumentValueError(f"a contour needs at least 2 nodes to perturb (graph {index})")
    if code == NO_LEAVES:
        return ArgumentValueError(
            f"skeleton graph has no leaf nodes (node_kind 0) to perturb (graph {index})"
        )
    if code == BAD_EDGE:
        return ArgumentValueError(f"edge {index} has an end {value} outside the graph's nodes")
    if code == PATH_ERRORS + PATH_COUNT:
        upper = int((edge_index[0] < edge_index[1]).sum())
        return ArgumentValueError(
            f"{PATH_SIZES} has {len(sizes)} paths for {upper} undirected edges"
        )
    if code > PATH_ERRORS:
        return ArgumentValueError(
            f"{PATH_SIZES} adds up to {int(sizes.sum())} points, {PATH_POINTS} has {len(points)}"
        )
    # LEAF_NEIGHBOURS, the one code left.
    return ArgumentValueError(f"leaf node {index} has {value} neighbours, expected 1")
