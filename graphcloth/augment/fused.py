"""Fused CPU kernels of the feature augmentations: one compiled pass per call.

Why two paths. On a batch of 64 graphs a flip or a perturbation does little arithmetic; written
with torch operations its cost is the interpreter's (some 120-170 Python-level calls per flip,
300-500 per perturbation, against 57 for PyG's ``RandomFlip``). On CPU tensors the transforms
therefore hand numpy views of their tensors (``Tensor.numpy()``, no copy) and small per-graph
tables to one numba kernel of this module, which writes every output in one pass. The torch
code stays the path for every other device (CUDA) and is the reference: the tests check that
both paths give bit-for-bit equal results on random batches (each kernel does the reference's
operations in the reference's order and dtype, with no fused multiply-add: numba does not
contract ``a * b + c`` unless asked to).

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


@njit(cache=True)
def flip_kernel(pos, batch, flip, last, sizes, want_x, points, point_ptr, axis):
    """Mirror coordinate ``axis`` of the graphs that flip, with their ``x`` and path points.

    Parameters
    ----------
    pos : ndarray float32 or float64, shape (N, 2)
        Node positions (pixels).
    batch : ndarray int64, shape (N,)
        Graph of every node.
    flip : ndarray bool, shape (B,)
        Whether each graph flips.
    last : ndarray, pos's dtype, shape (B,)
        Each graph's image size along ``axis`` minus 1 (pixels): the mirror is ``last - v``.
    sizes : ndarray float32, shape (B, 2)
        Each graph's image (width, height), for ``x = pos / size``.
    want_x : bool
        Whether to write ``x`` (else an empty (0, 2) array comes back).
    points : ndarray int64, shape (P, 2)
        Edge path pixels (P = 0 without paths).
    point_ptr : ndarray int64, shape (B + 1,)
        First path point of every graph, then P.
    axis : int
        0 (horizontal flip, x) or 1 (vertical flip, y).

    Returns
    -------
    tuple of ndarray
        New ``pos`` (N, 2), ``x`` float32 (N, 2) (or (0, 2)) and ``points`` (P, 2).
    """
    out = pos.copy()
    x = np.empty((pos.shape[0] if want_x else 0, 2), np.float32)
    for i in range(pos.shape[0]):
        graph = batch[i]
        if flip[graph]:
            out[i, axis] = last[graph] - pos[i, axis]
        if want_x:
            x[i, 0] = np.float32(out[i, 0]) / sizes[graph, 0]
            x[i, 1] = np.float32(out[i, 1]) / sizes[graph, 1]
    mirrored = points.copy()
    # Without paths point_ptr is not read (it may be shorter than B + 1).
    for graph in range(len(flip) if points.shape[0] > 0 else 0):
        if flip[graph]:
            # An int64 image size minus 1: the same integer as the reference's W - 1 - v.
            top = np.int64(last[graph])
            for k in range(point_ptr[graph], point_ptr[graph + 1]):
                mirrored[k, axis] = top - points[k, axis]
    return out, x, mirrored
