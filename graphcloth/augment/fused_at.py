"""The fused perturbation kernel on tensors read at their addresses, not as numpy views.

Why. A tensor handed to a numba kernel goes as a numpy view (``Tensor.numpy()``), one torch
call of some 0.5 us, and the dispatcher then types and unpacks each array; a perturbation of a
skeleton batch hands over a dozen tensors, some 8 us of a call of some 45 on 256 skeletons.
A tensor's address (``Tensor.data_ptr()``) is some 0.05 us and an integer is the cheapest
argument to dispatch: :func:`perturb_at` takes the address and the row count of each input,
makes the arrays in the compiled code (``numba.carray``) and runs
:func:`~graphcloth.augment.fused_perturb.perturb_kernel` on them, the same kernel (its result
the same, number for number).

The arrays it makes own nothing and are not bounds-checked, so the caller
(:func:`graphcloth.augment.perturb_fused.perturb_fused`) hands over only C-contiguous CPU
tensors of the dtypes :func:`perturb_at` lists, whose shapes it checked, and holds them until
the call returns; no input comes back (an output is the kernel's own array, or a new empty
one).
"""

from __future__ import annotations

import numpy as np
from numba import carray, njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from graphcloth.augment.fused_perturb import perturb_kernel


@intrinsic
def _pointer(typingctx, address):
    """An integer address as a ``void *`` (for ``numba.carray``)."""
    if not isinstance(address, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return types.voidptr(address), codegen


@njit(cache=True, error_model="numpy")
def perturb_at(addresses, rows, skeleton, key, symmetric, flip_key, flip_p, flip_axis, want_mirror):
    """:func:`~graphcloth.augment.fused_perturb.perturb_kernel` on arrays at ``addresses``.

    Parameters
    ----------
    addresses, rows : tuple of 12 int
        Address and row count of each input, in this order: ``pos`` float32 (N, 2), ``ptr``
        int64 (B + 1,), ``acting`` bool (B,), ``node_kind`` int64 (N,), ``edge_index`` int64
        (2, E) (its rows: E), ``graph_ids`` int64 (B,), ``sizes`` int64 (B, 2), ``x`` float32
        (N, 2), ``old_lengths`` float32 (E, 1), ``points`` int64 (P, 2), ``path_sizes`` int64
        (E_u,), ``mirror`` bool (B, 2); an input the kernel takes
        empty: any address and 0 rows.
    skeleton : ndarray bool, shape (B,)
    key, symmetric, flip_key, flip_p, flip_axis, want_mirror
        As :func:`~graphcloth.augment.fused_perturb.perturb_kernel` takes them.

    Returns
    -------
    tuple
        As :func:`~graphcloth.augment.fused_perturb.perturb_kernel`'s, but that the path sizes
        are an empty array where no path was made straight (the kernel's would be its input)
        and the error is a tuple of 3 ints (an array more to hand back costs some 0.3 us).
    """
    pos = carray(_pointer(addresses[0]), (rows[0], 2), np.float32)
    ptr = carray(_pointer(addresses[1]), rows[1], np.int64)
    acting = carray(_pointer(addresses[2]), rows[2], np.bool_)
    node_kind = carray(_pointer(addresses[3]), rows[3], np.int64)
    edge_index = carray(_pointer(addresses[4]), (2, rows[4]), np.int64)
    graph_ids = carray(_pointer(addresses[5]), rows[5], np.int64)
    sizes = carray(_pointer(addresses[6]), (rows[6], 2), np.int64)
    x = carray(_pointer(addresses[7]), (rows[7], 2), np.float32)
    old_lengths = carray(_pointer(addresses[8]), (rows[8], 1), np.float32)
    points = carray(_pointer(addresses[9]), (rows[9], 2), np.int64)
    path_sizes = carray(_pointer(addresses[10]), rows[10], np.int64)
    mirror = carray(_pointer(addresses[11]), (rows[11], 2), np.bool_)
    nodes, new_sizes, straightened, flipped, new_mirror, error = perturb_kernel(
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
    )
    if not straightened:
        new_sizes = np.zeros(0, np.int64)
    return nodes, new_sizes, straightened, flipped, new_mirror, (error[0], error[1], error[2])
