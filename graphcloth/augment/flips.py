"""Horizontal and vertical flips of node positions about each graph's own image.

CPU tensors take one fused kernel (:mod:`graphcloth.augment.fused`); other devices the torch
operations of :func:`_mirrored` and :func:`_mirrored_points`, the reference the kernel is
tested equal to, bit for bit.
"""

from __future__ import annotations

import numpy as np
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment.base import (
    BatchTransform,
    attrs,
    graph_ids,
    node_rows,
    put,
    require_image_sizes,
    require_positions,
    set_node_values,
    slice_tables,
)
from graphcloth.augment.edges import PATH_POINTS, has_paths, per_point
from graphcloth.augment.fused import NO_FLIP, flip_kernel, fused_for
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


def _mirrored_points(
    data: Data, axis: int, flip: np.ndarray | None, sizes: np.ndarray
) -> torch.Tensor:
    """``path_points`` (P, 2) int64 of ``data`` with coordinate ``axis`` of the points of every
    graph that flips (``flip`` (B,), None: all) mirrored in its image of ``sizes`` (B,)
    pixels."""
    points = data[PATH_POINTS]
    mirrored = points.clone()
    column = mirrored.select(1, axis)
    if flip is None and (sizes == sizes[0]).all():
        # Every graph flips about the same pixel: no gather.
        column.neg_().add_(int(sizes[0]) - 1)
        return mirrored
    # W - 1 - v = (v XOR -1) + W for a flipped graph's points and v = (v XOR 0) + 0 for the
    # rest: integer XOR and add, which vectorise (an int64 multiply does not). One gather of
    # the (B, 2) int64 rows (mask, add) gives every point its graph's row.
    if flip is None:
        flip = np.ones(len(sizes), bool)
    table = np.zeros((len(sizes), 2), np.int64)
    table[:, 0] = -flip.astype(np.int64)
    table[:, 1] = np.where(flip, sizes, 0)
    rows = per_point(data, torch.from_numpy(table).to(points.device))
    column.bitwise_xor_(rows[:, 0]).add_(rows[:, 1])
    return mirrored


def _flip_fused(
    data: Data,
    pos: torch.Tensor,
    axis: int,
    where: torch.Tensor | None,
    keys: KeySource | None,
    p: float,
    sizes: np.ndarray,
) -> None:
    """The flip of :meth:`_Flip._apply` on CPU tensors: the coins, ``pos``, ``x`` and path
    points in one call of :func:`graphcloth.augment.fused.flip_kernel` (equal to the torch
    path's coins, :func:`_mirrored` and :func:`_mirrored_points`)."""
    stored = attrs(data)
    points = stored.get(PATH_POINTS)
    if isinstance(data, Batch):
        ptr = stored["ptr"].numpy()
        point_ptr = slice_tables(data)[0][PATH_POINTS].numpy() if points is not None else _NO_POINTS
    else:
        ptr = np.array([0, pos.shape[0]])
        point_ptr = np.array([0, 0 if points is None else points.shape[0]])
    want_x = stored.get("x") is not None
    new_pos, x, new_points, flipped = flip_kernel(
        pos.numpy(),
        ptr,
        _ALL if where is None else where.numpy(),
        -1 if keys is None else keys.next_key(),
        np.float32(p),
        _NO_IDS if keys is None else graph_ids(data),
        sizes,
        want_x,
        _NO_PATH if points is None else points.numpy(),
        point_ptr,
        axis,
    )
    if not flipped:
        # No graph flips: the input as it was, as on the torch path.
        return
    values = {"pos": torch.from_numpy(new_pos)}
    if want_x:
        values["x"] = torch.from_numpy(x)
    if points is not None:
        # Path points keep their slices: put, not set_node_values.
        put(data, {PATH_POINTS: torch.from_numpy(new_points)})
    set_node_values(data, values)


#: The arguments of :func:`flip_kernel` for every graph acting, no graph ids, no paths.
_ALL = np.zeros(0, bool)
_NO_IDS = np.zeros(0, np.int64)
_NO_PATH = np.zeros((0, 2), np.int64)
_NO_POINTS = np.zeros(1, np.int64)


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
        pos = require_positions(data)
        sizes = require_image_sizes(data)
        if self.p == 0.0:
            return data
        if fused_for(pos):
            _flip_fused(data, pos, self.axis, where, self.keys, self.p, sizes)
            return data
        # None: every graph flips (p = 1 on the whole batch), the common case, kept cheap.
        flip = None if where is None else where.cpu().numpy()
        if self.keys is not None:
            coins = uniform_draws(self.keys.next_key(), graph_ids(data)) < self.p
            flip = coins if flip is None else flip & coins
        if flip is not None and not flip.any():
            return data
        values = _mirrored(data, pos, self.axis, flip, sizes)
        set_node_values(data, values)
        if has_paths(data):
            data[PATH_POINTS] = _mirrored_points(data, self.axis, flip, sizes[:, self.axis])
        # Lengths (edge_attr) and propagation weights (edge_weight) are invariant under a mirror.
        return data

    def kernel_flip(self) -> tuple[int, float, int]:
        """This flip as :func:`graphcloth.augment.fused.perturb_kernel` takes one after a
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

    Changes ``pos`` (float32 or float64) and the edge paths ``path_points`` (if present) of
    the flipped graphs, and sets ``x`` (if present) to ``pos`` divided by the image size for
    every graph (the graphs' convention, which leaves the x of a graph that is not flipped as
    it was built). Nothing else changes: the set of attributes is the input's.

    Cost: on CPU tensors, one call of the fused kernel
    :func:`graphcloth.augment.fused.flip_kernel` (coins, pos, x and path points in one pass). On
    other devices (the torch path, which the CPU kernel is tested equal to): a few element-wise
    operations on the positions read as complex numbers, one gather of the per-graph image
    sizes for ``x``, and, where graphs of a batch flip differently or have images of different
    sizes, one gather of a per-graph table. Edge paths add two integer operations on their
    points (a skeleton graph has some 40 path pixels per node, so its paths cost more than its
    nodes) and, where graphs flip differently, one repeat of a per-graph table to the points.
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
