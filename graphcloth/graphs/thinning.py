"""Zhang-Suen thinning, the skeleton of :func:`skimage.morphology.skeletonize`, pixel for pixel.

scikit-image's thinning scans the whole image twice per iteration. The rule is parallel: each
sub-iteration decides every pixel from the image as it was when the sub-iteration began, so
the order the pixels are visited in does not matter, and only set pixels can be removed.
:func:`thin` therefore visits a list of the set pixels, which shrinks as pixels are removed,
and gives the same skeleton (``tests/test_thinning.py`` compares the two on random images
and on garment masks).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from graphcloth.masks import framed

__all__ = ["thin"]

# For each of the 256 neighbourhoods of a set pixel -- the sum of 1 (up-left), 2 (up),
# 4 (up-right), 8 (right), 16 (down-right), 32 (down), 64 (down-left) and 128 (left) over the
# set neighbours -- whether the pixel is removed in the first sub-iteration (bit 1) and in
# the second (bit 2): scikit-image's table (0.26), one digit per neighbourhood, 32 a line.
_TABLE = (
    np.frombuffer(
        (
            b"00010013003110130000000020203033"
            b"00000000300000000000000020003022"
            b"00000000000000000000000000000000"
            b"20000000200020003000000030003020"
            b"00310013000000010000000000000001"
            b"31000000000000002000000000000000"
            b"23130013000000010000000000000000"
            b"23010001000000003301000022002000"
        ),
        np.uint8,
    )
    - ord("0")
).astype(np.uint8)


# The bit (see ``_TABLE``) of the neighbour at offset (dr, dc), indexed [dr + 1, dc + 1].
_BIT = np.array([[1, 2, 4], [128, 0, 8], [64, 32, 16]], np.int64)


def thin(mask: np.ndarray) -> np.ndarray:
    """The one-pixel skeleton of a 2-D mask by Zhang-Suen thinning.

    Parameters
    ----------
    mask : (H, W) array
        Non-zero (or ``True``) is foreground.

    Returns
    -------
    (H, W) bool
        The skeleton :func:`skimage.morphology.skeletonize` gives for ``mask``.
    """
    padded = framed(np.asarray(mask).astype(bool), 0)
    return _thin(padded, _TABLE)[1:-1, 1:-1].view(bool)


@njit(cache=True)
def _code(image: np.ndarray, r: int, c: int) -> int:
    """The neighbourhood number of pixel (r, c) (see ``_TABLE``)."""
    return (
        image[r - 1, c - 1]
        + 2 * image[r - 1, c]
        + 4 * image[r - 1, c + 1]
        + 8 * image[r, c + 1]
        + 16 * image[r + 1, c + 1]
        + 32 * image[r + 1, c]
        + 64 * image[r + 1, c - 1]
        + 128 * image[r, c - 1]
    )


@njit(cache=True)
def _thin(image: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Thin ``image`` (uint8 (H, W), 0/1, an empty one-pixel frame) in place and return it.

    Only candidates are visited: set pixels whose neighbourhood the table removes in either
    sub-iteration. A pixel's neighbourhood changes only when a neighbour is removed, so the
    candidates are found once and then among the removed pixels' neighbours."""
    height, width = image.shape
    codes = np.zeros((height, width), np.int64)
    listed = np.zeros((height, width), np.bool_)
    rows, cols = np.nonzero(image)
    capacity = len(rows)
    cand_r = np.empty(capacity, np.int64)
    cand_c = np.empty(capacity, np.int64)
    n = 0
    for k in range(capacity):
        r, c = rows[k], cols[k]
        codes[r, c] = _code(image, r, c)
        if table[codes[r, c]] != 0:
            cand_r[n], cand_c[n] = r, c
            listed[r, c] = True
            n += 1
    gone_r = np.empty(capacity, np.int64)
    gone_c = np.empty(capacity, np.int64)
    idle = 0  # sub-iterations in a row that removed nothing: two make a fixed point
    bit = 1
    while idle < 2:
        # Every decision reads the image as the sub-iteration found it; removals after.
        n_gone = 0
        kept = 0
        for k in range(n):
            r, c = cand_r[k], cand_c[k]
            value = table[codes[r, c]]
            if value & bit:
                gone_r[n_gone], gone_c[n_gone] = r, c
                n_gone += 1
                listed[r, c] = False
            elif value != 0:
                cand_r[kept], cand_c[kept] = r, c
                kept += 1
            else:
                listed[r, c] = False
        n = kept
        for k in range(n_gone):
            image[gone_r[k], gone_c[k]] = 0
        for k in range(n_gone):
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    r, c = gone_r[k] + dr, gone_c[k] + dc
                    if image[r, c] == 0:
                        continue
                    # The removed pixel's bit leaves the neighbour's number: the number of
                    # the image after all removals once every removed neighbour has left.
                    codes[r, c] -= _BIT[1 - dr, 1 - dc]
                    if not listed[r, c] and table[codes[r, c]] != 0:
                        cand_r[n], cand_c[n] = r, c
                        listed[r, c] = True
                        n += 1
        idle = idle + 1 if n_gone == 0 else 0
        bit = 3 - bit
    return image
