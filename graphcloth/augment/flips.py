"""Horizontal and vertical flips of node positions about each graph's own image.

CPU tensors take one fused kernel (:mod:`graphcloth.augment.fused`); other devices the torch
operations of :func:`_mirrored` and :func:`_mirrored_points`, the reference the kernel is
tested equal to, bit for bit.
"""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import (
    BatchTransform,
    attrs,
    graph_ids,
    host_ptr,
    node_rows,
    put,
    require_image_sizes,
    require_positions,
    set_node_values,
)
from graphcloth.augment.edges import (
    PATH_POINTS,
    has_paths,
    mirror_flags,
    set_mirror,
    toggled_mirror,
)
from graphcloth.augment.fused import INDEXED, NO_FLIP, batch_arrays, flip_kernel, fused_for
from graphcloth.augment.random import KeySource, Rng, uniform_draws
from robots.checks import ArgumentValueError


def flip_horizontal(positions: np.ndarray, width: int) -> np.ndarray:
    """Mirror (N, 2) pixel positions (x, y) about the image's vertical axis: ``x -> W - 1 - x``.

    This is the same mapping as ``cv2.flip(image, 1)`` applies to pixel columns.
    """
    if width <= 0:
        raise ArgumentValueError(f"image width must be positive, got {width}")
    flipped = np.array(positions, dtype=np.float64, copy=True)
    flipped[:, 0] = (width - 1) - flipped[:, 0]
    return flipped


def flip_vertical(positions: np.ndarray, height: int) -> np.ndarray:
    """Mirror (N, 2) pixel positions (x, y) about the image's horizontal axis: y -> H - 1 - y."""
    if height <= 0:
        raise ArgumentValueError(f"image height must be positive, got {height}")
    flipped = np.array(positions, dtype=np.float64, copy=True)
    flipped[:, 1] = (height - 1) - flipped[:, 1]
    return flipped


def _mirrored(
    data: Data, pos: torch.Tensor, axis: int, flip: np.ndarray | None, sizes: np.ndarray
) -> dict[str, torch.Tensor]:
    """New ``pos`` (and ``x``) of ``data``: axis ``axis`` of the graphs that flip (``flip``
    (B,), None: all) mirrored in their own images (``sizes`` (B, 2), pixels).

    Positions are read as complex numbers z = x + iy (a view, no copy), so that the mirror is
    a few contiguous element-wise operations instead of operations on every other number:
    ``W - 1 - conj(z)`` mirrors x and ``conj(z) + i (H - 1)`` mirrors y (each new coordinate
    has the one rounding of ``W - 1 - x``; the other is copied exactly).
    """
    z = torch.view_as_complex(pos.contiguous())
    last = sizes[:, axis] - 1
    mirrored = torch.conj_physical(z)
    if (last == last[0]).all():
        # One image size: the mirror is one number.
        shift = float(last[0]) if axis == 0 else complex(0.0, float(last[0]))
    else:
        dtype = np.complex64 if z.dtype == torch.complex64 else np.complex128
        shift = node_rows((last * (1 if axis == 0 else 1j)).astype(dtype), data, z.device)
    if axis == 0:
        mirrored.neg_()
    mirrored.add_(shift)
    if flip is not None:
        mirrored = torch.where(node_rows(flip, data, z.device), mirrored, z)
    values = {"pos": torch.view_as_real(mirrored)}
    if attrs(data).get("x") is not None:
        # x is pos / image size, as graphs are built (the same float32 numbers).
        sizes = node_rows(sizes.astype(np.float32), data, pos.device)
        values["x"] = normalised_positions(values["pos"], sizes)
    return values


def _flip_fused(
    data: Data,
    stored: dict,
    arrays: tuple[torch.Tensor, np.ndarray, np.ndarray, np.ndarray],
    axis: int,
    where: torch.Tensor | None,
    key: int,
    p: float,
) -> None:
    """The flip of :meth:`_Flip._apply` on CPU tensors: the coins, ``pos``, ``x`` and the path
    flags in one call of :func:`graphcloth.augment.fused.flip_kernel` (equal to the torch
    path's coins, :func:`_mirrored` and :func:`~graphcloth.augment.edges.toggled_mirror`).
    ``arrays`` is ``(pos, ptr, sizes, ids)`` as :func:`~graphcloth.augment.fused.batch_arrays`
    gives them."""
    pos, ptr, sizes, ids = arrays
    want_mirror = stored.get(PATH_POINTS) is not None
    mirror = mirror_flags(data) if want_mirror else None
    want_x = stored.get("x") is not None
    new_pos, x, new_mirror, flipped, error = flip_kernel(
        pos.numpy(),
        ptr,
        _ALL if where is None else where.numpy(),
        key,
        np.float32(p),
        ids,
        sizes,
        want_x,
        _NO_MIRROR if mirror is None else mirror.numpy(),
        want_mirror,
        axis,
    )
    if error:
        # The full checks word the error (and raise it).
        require_image_sizes(data)
        graph_ids(data)
    if flipped:
        # pos and x are the input's keys (they have their slices).
        put(
            data,
            {"pos": torch.from_numpy(new_pos), "x": torch.from_numpy(x)}
            if want_x
            else {"pos": torch.from_numpy(new_pos)},
        )
    if want_mirror and (flipped or mirror is None):
        set_mirror(data, torch.from_numpy(new_mirror))


#: The arguments of :func:`flip_kernel` for every graph acting and no path flags.
_ALL = np.zeros(0, bool)
_NO_MIRROR = np.zeros((0, 2), bool)


def normalised_positions(pos: torch.Tensor, sizes: torch.Tensor) -> torch.Tensor:
    """Positions (N, 2) divided by their graph's image (width, height) ``sizes`` (N, 2)."""
    return pos.to(torch.float32) / sizes.to(torch.float32)


class _Flip(BatchTransform):
    axis = 0

    def __init__(self, p: float = 1.0, *, rng: Rng | None = None) -> None:
        if not 0.0 <= p <= 1.0:
            raise ArgumentValueError(f"flip probability p must be in [0, 1], got {p}")
        self.p = p
        # A flip that always (or never) happens draws nothing and needs no rng.
        self.keys = KeySource(rng, type(self).__name__) if 0.0 < p < 1.0 else None

    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        stored = attrs(data)
        arrays = None if self.p == 0.0 else batch_arrays(data, stored, float64=True)
        if arrays is None:
            pos = require_positions(data)
            sizes = require_image_sizes(data)
            if fused_for(pos) and self.p > 0.0:
                ids = INDEXED if self.keys is None else graph_ids(data)
                arrays = (pos, host_ptr(data), sizes, ids)
        if arrays is not None:
            key = -1 if self.keys is None else self.keys.next_key()
            _flip_fused(data, stored, arrays, self.axis, where, key, self.p)
            return data
        # None: every graph flips (p = 1 on the whole batch), the common case, kept cheap.
        flip = None if where is None else where.cpu().numpy()
        if self.p == 0.0:
            flip = np.zeros(len(sizes), bool)
        elif self.keys is not None:
            coins = uniform_draws(self.keys.next_key(), graph_ids(data)) < self.p
            flip = coins if flip is None else flip & coins
        nothing = flip is not None and not flip.any()
        if has_paths(data) and not (nothing and mirror_flags(data) is not None):
            # The stored points stay; their graph's flag of this axis is toggled.
            toggle = None if flip is None else torch.from_numpy(flip)
            set_mirror(data, toggled_mirror(data, toggle, self.axis))
        if nothing:
            return data
        set_node_values(data, _mirrored(data, pos, self.axis, flip, sizes))
        # Lengths (edge_attr) and propagation weights (edge_weight) are invariant under a mirror.
        return data

    def kernel_flip(self) -> tuple[int, float, int]:
        """This flip as :func:`graphcloth.augment.fused_perturb.perturb_kernel` takes one after a
        perturbation: (key, p, axis), drawing the call's key as :meth:`_apply` does (key -1:
        every graph flips; :data:`~graphcloth.augment.fused.NO_FLIP` for p = 0)."""
        if self.p == 0.0:
            return NO_FLIP, 0.0, self.axis
        return -1 if self.keys is None else self.keys.next_key(), self.p, self.axis

    def __repr__(self) -> str:
        return f"{type(self).__name__}(p={self.p})"


class HorizontalFlip(_Flip):
    """Mirror positions about each graph's image's vertical axis (``x -> W - 1 - x``).

    Works on a ``Data`` or a whole ``Batch`` at once: every graph uses its own
    ``image_size`` and its own draw.

    Parameters
    ----------
    p : float
        Probability in [0, 1] of flipping each graph. Default 1 (always: the flip is an
        involution).
    rng : int, numpy Generator or torch Generator, optional
        Required when ``0 < p < 1``; draws follow :mod:`graphcloth.augment.random`'s rule.

    Changes ``pos`` (float32 or float64) of the flipped graphs, and sets ``x`` (if present) to
    ``pos`` divided by the image size for every graph (the graphs' convention, which leaves the
    x of a graph that is not flipped as it was built). Edge paths (if present) keep their stored
    points and sizes (a straight path's, stored by its ends with its size negated, is drawn
    between the flipped nodes): the flipped graphs' flag of this axis in ``path_mirror`` (B, 2)
    bool is toggled, and the flags are written for every graph (all False where none was set and
    nothing flipped), so the set of attributes is the input's plus ``path_mirror`` for graphs
    with paths (:func:`graphcloth.graphs.to_pyg` writes it too, all False, so that a graph as
    converted and a flipped one collate); read the pixels with
    :func:`graphcloth.augment.draw_paths` (:mod:`graphcloth.augment.edges`). Nothing else
    changes.

    Cost: on CPU tensors, one call of the fused kernel
    :func:`graphcloth.augment.fused.flip_kernel` (coins, pos, x and the path flags in one
    pass, the batch's tensors handed over as they are). On other devices (the torch path,
    which the CPU kernel is tested equal to): a few element-wise operations on the positions
    read as complex numbers, one gather of the per-graph image sizes for ``x``, and, where
    graphs of a batch flip differently or have images of different sizes, one gather of a
    per-graph table; the path flags are B numbers.
    The coins are drawn on the host on every device (on CPU tensors, inside the kernel).
    """

    axis = 0


class VerticalFlip(_Flip):
    """Mirror positions about each graph's image's horizontal axis (``y -> H - 1 - y``).

    Parameters
    ----------
    p : float
        Probability in [0, 1] of flipping each graph. Default 1.
    rng : int, numpy Generator or torch Generator, optional
        Required when ``0 < p < 1``.

    Changes ``pos``, ``x`` and ``path_points`` as :class:`HorizontalFlip` does.
    """

    axis = 1
