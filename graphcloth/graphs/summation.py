"""numpy's float64 sum, ``np.add.reduce``, in numba: the same pairwise order, bit for bit.

numpy sums a contiguous float64 array from 0 by pairwise summation: fewer than 8 values one
after another; up to 128 in eight interleaved partial sums added pairwise, then the rest;
longer ones split in two at a multiple of 8 below the middle. A kernel that sums slices of
a path in this order gives the lengths ``arr.sum()`` gives (``tests/test_graphs_summation.py``
compares the two on random arrays of every length to 700).
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["pairwise_sum"]

_BLOCK = 128  # numpy's PW_BLOCKSIZE


@njit(cache=True)
def pairwise_sum(values: np.ndarray) -> float:
    """``float(values.sum())`` of a 1-D float64 array (contiguous or a slice of one)."""
    n = len(values)
    if n <= _BLOCK:
        return 0.0 + _block(values, 0, n)
    # numpy's recursion, on a stack of its own (numba's cache cannot hold a function that
    # calls itself): each range longer than a block is the sum of its two halves' sums.
    los = np.empty(64, np.int64)
    sizes = np.empty(64, np.int64)
    lefts = np.empty(64, np.float64)  # a range's left half's sum, once known
    has_left = np.zeros(64, np.bool_)
    top = 0
    los[0], sizes[0] = 0, n
    while True:
        lo, size = los[top], sizes[top]
        if size > _BLOCK:  # a fresh long range: its left half first
            half = size // 2
            half -= half % 8
            has_left[top] = False
            top += 1
            los[top], sizes[top] = lo, half
            continue
        value = _block(values, lo, size)
        top -= 1
        while top >= 0 and has_left[top]:  # both halves known: the range's sum
            value = lefts[top] + value
            top -= 1
        if top < 0:
            return 0.0 + value
        # value is the left half's sum of the range on top: its right half next.
        lefts[top] = value
        has_left[top] = True
        half = sizes[top] // 2
        half -= half % 8
        top += 1
        los[top], sizes[top] = los[top - 1] + half, sizes[top - 1] - half


@njit(cache=True)
def _block(a: np.ndarray, lo: int, n: int) -> float:
    """numpy's ``pairwise_sum_DOUBLE`` of ``a[lo:lo + n]`` for ``n <= 128``."""
    if n < 8:
        total = 0.0
        for i in range(n):
            total += a[lo + i]
        return total
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += a[lo + i]
        i += 1
    return total
