"""A bool mask shrunk by pixel-area averaging: OpenCV's ``INTER_AREA`` values, bit for bit,
without its cost on the mask's empty part.

OpenCV's area resampling at a non-integer scale walks every source pixel of the image (about
0.8 ms for a 640 x 480 mask, twice per fold plan from a photograph). A garment fills a share
of its image, and empty rows and columns add exact zeros: :func:`shrink_mask` sums only the
mask's bounding box, with OpenCV's own weight tables and summation order in float32, so the
result is the array ``cv2.resize(mask.astype(np.float32), ..., interpolation=cv2.INTER_AREA)``
gives.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from numba import njit

from robots.checks import ArgumentValueError

__all__ = ["shrink_mask"]

# OpenCV takes a scale as integer (its fast block-averaging path) within this of one.
_DBL_EPSILON = float(np.finfo(np.float64).eps)


def shrink_mask(
    mask: np.ndarray, *, factor: float | None = None, size: tuple[int, int] | None = None
) -> np.ndarray:
    """``cv2.resize(mask.astype(np.float32), ..., interpolation=cv2.INTER_AREA)``, shrinking.

    Parameters
    ----------
    mask : (H, W) bool
    factor : float in (0, 1], optional
        Scale of both axes (OpenCV's ``fx = fy``); the output is ``round(W * factor)`` by
        ``round(H * factor)`` pixels.
    size : (width, height), optional
        The output size instead (OpenCV's ``dsize``), at most the mask's on each axis.

    Returns
    -------
    (h, w) float32
        Each output pixel's share of garment, in [0, 1].

    Raises
    ------
    robots.checks.ArgumentValueError
        Not a 2-D bool mask, neither or both of ``factor`` and ``size``, or a scale that
        enlarges or gives an empty image.
    """
    if not isinstance(mask, np.ndarray) or mask.ndim != 2 or mask.dtype != np.bool_:
        shape = getattr(mask, "shape", None)
        raise ArgumentValueError(f"mask must be a 2-D bool array, got {type(mask).__name__}{shape}")
    if (factor is None) == (size is None):
        raise ArgumentValueError(f"give one of factor and size, got factor={factor}, size={size}")
    height, width = mask.shape
    if factor is not None:
        # OpenCV's output size for fx, fy: each side times the factor, rounded half to even.
        out_w, out_h = round(width * factor), round(height * factor)
        inv_x = inv_y = float(factor)
    else:
        out_w, out_h = (int(s) for s in size)
        inv_x, inv_y = out_w / width, out_h / height
    if not (0 < out_w <= width and 0 < out_h <= height):
        raise ArgumentValueError(
            f"shrink_mask shrinks a {width}x{height} mask to at least 1x1 pixel, got an output"
            f" of {out_w}x{out_h} (factor={factor}, size={size})"
        )
    scale_x, scale_y = 1.0 / inv_x, 1.0 / inv_y
    integer_x = abs(scale_x - round(scale_x)) < _DBL_EPSILON
    if integer_x and abs(scale_y - round(scale_y)) < _DBL_EPSILON:
        # Integer scales take OpenCV's block-averaging path, with its own arithmetic: it is
        # fast already.
        source = mask.astype(np.float32)
        if factor is not None:
            return cv2.resize(source, None, fx=factor, fy=factor, interpolation=cv2.INTER_AREA)
        return cv2.resize(source, (out_w, out_h), interpolation=cv2.INTER_AREA)
    x, y, box_w, box_h = cv2.boundingRect(mask.view(np.uint8))
    if box_w == 0:
        return np.zeros((out_h, out_w), np.float32)
    return _shrink(mask, out_h, out_w, scale_x, scale_y, y, y + box_h - 1, x, x + box_w - 1)


@njit(cache=True)
def _area_table(source: int, target: int, scale: float):
    """OpenCV's ``computeResizeAreaTab``: for each output pixel along one axis, the source
    pixels it covers and their weights (float32), as three arrays of entries in order."""
    capacity = 2 * source + 2
    targets = np.empty(capacity, np.int64)
    sources = np.empty(capacity, np.int64)
    weights = np.empty(capacity, np.float32)
    k = 0
    for d in range(target):
        start = d * scale
        end = start + scale
        cell = min(scale, source - start)
        first = min(math.ceil(start), min(math.floor(end), source - 1))
        last = min(math.floor(end), source - 1)
        if first - start > 1e-3:
            targets[k], sources[k], weights[k] = d, first - 1, np.float32((first - start) / cell)
            k += 1
        for s in range(first, last):
            targets[k], sources[k], weights[k] = d, s, np.float32(1.0 / cell)
            k += 1
        if end - last > 1e-3:
            targets[k], sources[k] = d, last
            weights[k] = np.float32(min(min(end - last, 1.0), cell) / cell)
            k += 1
    return targets[:k], sources[:k], weights[:k]


@njit(cache=True)
def _shrink(mask, out_h, out_w, scale_x, scale_y, row0, row1, col0, col1):
    """OpenCV's ``ResizeArea_Invoker`` on a 0/1 image whose non-zero pixels lie in rows
    ``row0..row1`` and columns ``col0..col1``: each source row's weighted sums into its
    output columns (``line``), added row by row into the output row (``total``), in float32
    and in OpenCV's order; outside the box every term is an exact zero and is skipped (a
    garment's box at about 60 px costs about 0.3 ms against OpenCV's 0.8 ms for a 640 x 480
    mask; on a crop to the box, OpenCV's own loop is faster)."""
    x_target, x_source, x_weight = _area_table(mask.shape[1], out_w, scale_x)
    y_target, y_source, y_weight = _area_table(mask.shape[0], out_h, scale_y)
    out = np.zeros((out_h, out_w), np.float32)
    k0 = np.searchsorted(x_source, col0)
    k1 = np.searchsorted(x_source, col1, side="right")
    d0, d1 = x_target[k0], x_target[k1 - 1] + 1
    # Each output column's entries of the table: k in first[i]..first[i + 1] - 1 for column
    # d0 + i, summed in a register in the table's order (OpenCV adds them one by one into a
    # zeroed buffer: the same sums).
    first = np.searchsorted(x_target, np.arange(d0, d1 + 1))
    line = np.zeros(out_w, np.float32)
    total = np.zeros(out_w, np.float32)
    zero = np.float32(0.0)
    previous = y_target[0]
    for j in range(len(y_target)):
        beta = y_weight[j]
        dy = y_target[j]
        sy = y_source[j]
        inside = row0 <= sy <= row1
        if inside:
            row = mask[sy]
            for i in range(d1 - d0):
                value = zero
                for k in range(first[i], first[i + 1]):
                    if row[x_source[k]]:
                        value += x_weight[k]
                line[d0 + i] = value
        if dy != previous:
            for dx in range(d0, d1):
                out[previous, dx] = total[dx]
                total[dx] = beta * line[dx] if inside else zero
            previous = dy
        elif inside:
            for dx in range(d0, d1):
                total[dx] += beta * line[dx]
    for dx in range(d0, d1):
        out[previous, dx] = total[dx]
    return out
