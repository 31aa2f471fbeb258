"""Fused CPU kernels of the feature augmentations: one compiled call per transform call.

Why two paths. On a batch of 64 graphs a flip or a perturbation does little arithmetic; written
with torch operations its cost is the interpreter's (some 120-170 Python-level calls per flip,
300-500 per perturbation, against 57 for PyG's ``RandomFlip``). On CPU tensors the transforms
therefore hand numpy views of their tensors (``Tensor.numpy()``, no copy) and small per-graph
tables to one numba kernel call, which writes every output (a flip, :func:`flip_kernel`, draws
its coins there too; a perturbation, :func:`~graphcloth.augment.fused_perturb.perturb_kernel`,
also its leaf-parent search and its straight paths, from :mod:`graphcloth.augment.fused_paths`,
and the flip that follows it in a composition). The tensors of a collated batch go to the
kernels as they are (:func:`batch_arrays`); the kernels check what the skipped Python checks
would. The torch code stays the path for every other device (CUDA) and is the reference: the
tests check that both paths give bit-for-bit equal results on random batches (each kernel does
the reference's operations in the reference's order and dtype, with no fused multiply-add:
numba does not contract ``a * b + c`` unless asked to). Square roots are correctly rounded on
both paths (:func:`graphcloth.augment.base.rounded_sqrt`; numba's are), which is what lets a
perturbation be one kernel with no torch call inside.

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
from torch_geometric.data import Batch, Data

#: Whether CPU tensors take the fused kernels (``GRAPHCLOTH_FUSED=0`` turns them off).
ENABLED = os.environ.get("GRAPHCLOTH_FUSED", "1") != "0"


def fused_for(tensor: torch.Tensor) -> bool:
    """Whether a transform of ``tensor`` takes the fused CPU kernels."""
    return ENABLED and tensor.is_cpu and not tensor.requires_grad


#: The kernels' ``graph_ids`` for ids that are batch indices.
INDEXED = np.zeros(0, np.int64)


def batch_arrays(
    data: Data, stored: dict, *, float64: bool
) -> tuple[torch.Tensor, np.ndarray, np.ndarray, np.ndarray] | None:
    """``(pos, ptr, sizes, ids)`` of a CPU ``Batch`` whose tensors the kernels take as they
    are: :func:`batch_tensors`' with numpy views of ``ptr``, ``image_size`` and ``graph_id``
    (absent: :data:`INDEXED`); None where :func:`batch_tensors` gives None."""
    tensors = batch_tensors(data, stored, float64=float64)
    if tensors is None:
        return None
    pos, ptr, size, ids = tensors
    return pos, ptr.numpy(), size.numpy(), INDEXED if ids is None else ids.numpy()


def batch_tensors(
    data: Data, stored: dict, *, float64: bool
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor | None] | None:
    """``(pos, ptr, sizes, ids)`` of a CPU ``Batch`` whose tensors the kernels take as they
    are: ``pos``, ``ptr`` (B + 1,) int64, ``image_size`` (B, 2) int64 and ``graph_id`` (B,)
    int64 (None where absent), all on the CPU; None where an input needs the full checks
    (``require_positions``, ``require_image_sizes``, ``graph_ids``).

    ``pos`` must be float32 (or float64 if ``float64``) (N, 2). The kernels check the sizes'
    and ids' signs (:data:`BAD_SIZE`, :data:`BAD_ID`): the many small checks of the full path
    are most of a flip's Python time.
    """
    pos, size, ids = stored.get("pos"), stored.get("image_size"), stored.get("graph_id")
    # Class tests by type and through the MRO: isinstance goes through torch's and PyG's
    # metaclasses (some 0.2 us each); a subclass of Tensor takes the full checks.
    if not (
        Batch in type(data).__mro__ and type(pos) is torch.Tensor and type(size) is torch.Tensor
    ):
        return None
    ptr = stored["ptr"]
    num_graphs = ptr.shape[0] - 1
    if (
        not (pos.dtype is torch.float32 or (float64 and pos.dtype is torch.float64))
        or pos.shape != (stored["batch"].shape[0], 2)
        or size.dtype is not torch.int64
        or size.shape != (num_graphs, 2)
        or not (ENABLED and pos.is_cpu and not pos.requires_grad)
        or not size.is_cpu
        or ptr.dtype is not torch.int64
        or not ptr.is_cpu
    ):
        return None
    if ids is not None and not (
        type(ids) is torch.Tensor
        and ids.dtype is torch.int64
        and ids.shape == (num_graphs,)
        and ids.is_cpu
    ):
        return None
    return pos, ptr, size, ids


_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_FACTOR_1, _FACTOR_2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_SCALE = np.float32(1.0 / (1 << 24))


@njit(cache=True)
def _mix64(x):
    """SplitMix64's finaliser of one uint64 (as :func:`graphcloth.augment.random.mix64`)."""
    x = (x ^ (x >> np.uint64(30))) * _FACTOR_1
    x = (x ^ (x >> np.uint64(27))) * _FACTOR_2
    return x ^ (x >> np.uint64(31))


@njit(cache=True, error_model="numpy")
def flip_kernel(pos, ptr, acting, key, p, graph_ids, sizes, want_x, mirror, want_mirror, axis):
    """Mirror coordinate ``axis`` of the graphs that flip, with their ``x`` and path flags.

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
    graph_ids : ndarray int64, shape (B,) or (0,) (read only with a key)
        Id of every graph (empty: its index in the batch; checked non-negative:
        :data:`BAD_ID`).
    sizes : ndarray int64, shape (B, 2)
        Each graph's image (width, height) (pixels; checked positive: :data:`BAD_SIZE`).
    want_x : bool
        Whether to write ``x = pos / size`` (else an empty (0, 2) array comes back).
    mirror : ndarray bool, shape (B, 2) or (0, 2)
        The graphs' ``path_mirror`` flags (:mod:`graphcloth.augment.edges`), or none.
    want_mirror : bool
        Whether to give the new flags (the graphs have edge paths): ``mirror`` (all False if
        none) with axis ``axis`` toggled for the graphs that flip.
    axis : int
        0 (horizontal flip, x) or 1 (vertical flip, y).

    Returns
    -------
    tuple
        New ``pos`` (N, 2), ``x`` float32 (N, 2) (or (0, 2)), flags (B, 2) (or (0, 2)), the
        number of graphs that flipped (where none flips, ``pos`` and ``x`` are empty), and
        an error code (0, :data:`BAD_SIZE` or :data:`BAD_ID`).

    The mirror ``W - 1 - v`` is one subtraction in pos's dtype (:func:`mirror_graphs`), as
    the torch path's.
    """
    num_graphs = len(ptr) - 1
    indexed = graph_ids.shape[0] == 0
    # The coins first (B hashes): where no graph flips, nothing per node is written.
    flips = np.zeros(num_graphs, np.bool_)
    flipped = _coins(acting, key, p, graph_ids, flips)
    new_mirror = np.zeros((num_graphs if want_mirror else 0, 2), np.bool_)
    for graph in range(num_graphs):
        if sizes[graph, 0] <= 0 or sizes[graph, 1] <= 0:
            return pos[:0], pos[:0].astype(np.float32), new_mirror, 0, BAD_SIZE
        if not indexed and graph_ids[graph] < 0:
            return pos[:0], pos[:0].astype(np.float32), new_mirror, 0, BAD_ID
        if want_mirror:
            if mirror.shape[0] > 0:
                new_mirror[graph, 0], new_mirror[graph, 1] = mirror[graph, 0], mirror[graph, 1]
            new_mirror[graph, axis] ^= flips[graph]
    if flipped == 0:
        return pos[:0], pos[:0].astype(np.float32), new_mirror, 0, 0
    out = np.empty((pos.shape[0], 2), pos.dtype)
    mirror_graphs(np.ascontiguousarray(pos), ptr, sizes, flips, axis, out)
    x = np.empty((pos.shape[0] if want_x else 0, 2), np.float32)
    if want_x:
        _normalise(out, ptr, sizes, x)
    return out, x, new_mirror, flipped, 0


@njit(cache=True, error_model="numpy")
def mirror_graphs(pos, ptr, sizes, flips, axis, out):
    """Write into ``out`` (N, 2) the positions ``pos`` (N, 2) (both C-ordered, of one dtype,
    not overlapping) with coordinate ``axis`` of the graphs ``flips`` (B,) mirrored:
    ``W - 1 - v`` (``sizes`` (B, 2) (width, height)), the other graphs copied.

    One subtraction in pos's dtype (``W - 1`` is exact in it), over each graph's 2n numbers
    as one contiguous loop that picks the mirror or the copy by the number's axis: it
    compiles to vector instructions, where a loop over the nodes writing one coordinate of
    each had stayed scalar (some 8 us of a flip of 256 contours).
    """
    flat, moved = pos.reshape(-1), out.reshape(-1)
    # Each graph's W - 1 (or H - 1) in pos's dtype.
    tops = np.empty(len(ptr) - 1, pos.dtype)
    for graph in range(len(ptr) - 1):
        tops[graph] = sizes[graph, axis] - 1
    side = np.uint64(axis)
    for graph in range(len(ptr) - 1):
        start, end = np.uint64(2 * ptr[graph]), np.uint64(2 * ptr[graph + 1])
        if flips[graph]:
            top = tops[graph]
            for j in range(start, end):
                value = flat[j]
                moved[j] = top - value if (j & np.uint64(1)) == side else value
        else:
            for j in range(start, end):
                moved[j] = flat[j]


@njit(cache=True)
def _coins(acting, key, p, graph_ids, flips):
    """Write into ``flips`` (B,) which graphs flip (:func:`flip_kernel`'s rule; empty
    ``graph_ids``: batch indices) and return how many do."""
    hashed_key = _mix64(np.uint64(max(key, 0)))
    indexed = graph_ids.shape[0] == 0
    flipped = 0
    for graph in range(flips.shape[0]):
        flip = acting.shape[0] == 0 or acting[graph]
        if flip and key >= 0:
            gid = graph if indexed else graph_ids[graph]
            state = _mix64(np.uint64(gid) * _GOLDEN + hashed_key)
            flip = np.float32(state >> np.uint64(40)) * _SCALE < p
        flips[graph] = flip
        flipped += flip
    return flipped


#: ``flip_key`` of :func:`~graphcloth.augment.fused_perturb.perturb_kernel` for no flip after
#: the perturbation.
NO_FLIP = -2
#: The kernels' codes of an image size that is not positive and of a negative graph id (after
#: :func:`~graphcloth.augment.fused_paths.perturb_targets`'s).
BAD_SIZE, BAD_ID = 5, 6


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
        # Unsigned indices: no wraparound test per store.
        for i in range(np.uint64(2 * ptr[graph]), np.uint64(2 * ptr[graph + 1]), np.uint64(2)):
            divisors[i] = width
            divisors[i + np.uint64(1)] = height
    for j in range(flat_out.shape[0]):
        flat_x[j] = np.float32(flat_out[j]) / divisors[j]
