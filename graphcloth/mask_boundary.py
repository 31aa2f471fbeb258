"""Re-placing a garment mask's boundary pixel by pixel: is each pixel more garment than table?

A boundary pixel of a photograph mixes the garment's colour with the table's (the lens and the
sensor blur the edge). Its mask value is whether the garment's share of that mix exceeds a
half. The share is estimated against the colours next to it -- the garment just inside, the
table just outside, each a local mean -- so that textured fabric, a dark seam and the table's
own shading are the colours the pixel is compared with, not the whole image's; and the table
may be darker at the pixel than around it (a cast shadow), which does not count as garment.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit

__all__ = ["replace_boundary"]

# Local colour means are over this window (pixels, full resolution) around each pixel.
_WINDOW = 5
# Below this sine of the angle between the garment's and the table's RGB (same chromaticity,
# only brightness differs) a darker table cannot be told from garment: there the share is
# measured along the line between the two colours.
_MIN_SINE = 0.05


def replace_boundary(image: np.ndarray, region: np.ndarray) -> np.ndarray:
    """The mask ``region`` with each pixel of its one-pixel rim and halo re-decided.

    Parameters
    ----------
    image : (H, W, 3) uint8
        The RGB photograph.
    region : (H, W) bool
        The garment mask found, whose boundary lies within a pixel of the true one.

    Returns
    -------
    (H, W) bool
        ``region`` with its rim (garment pixels next to table) and halo (table pixels next to
        garment) set to whether the pixel is more than half garment. Pixels without both
        garment and table colours near them keep their value.

    Notes
    -----
    With garment colour :math:`g` and table colour :math:`t` (the local means over the
    region's interior and exterior, one pixel in from the rim and the halo), a pixel :math:`p`
    is fitted as :math:`a g + b t` by least squares: :math:`a` is the garment's share and
    :math:`b` the table's, in whatever light; the pixel is garment when :math:`a / (a + b) >
    1/2`. A shadowed table pixel fits as :math:`b < 1, a = 0`. Where :math:`g` and :math:`t`
    are nearly parallel the share is the projection of :math:`p - t` on :math:`g - t`.
    """
    # Only the garment's bounding box (and a margin for the windows) is worked on.
    margin = _WINDOW // 2 + 2
    x, y, w, h = cv2.boundingRect(region.view(np.uint8))
    height, width = region.shape
    y0, x0 = max(y - margin, 0), max(x - margin, 0)
    y1, x1 = min(y + h + margin, height), min(x + w + margin, width)
    r = np.ascontiguousarray(region[y0:y1, x0:x1]).view(np.uint8)
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    # Interior: garment pixels whose four neighbours are garment; exterior likewise.
    inner = cv2.erode(r, cross)
    outer = 1 - cv2.dilate(r, cross)
    ys, xs = np.nonzero((inner == 0) & (outer == 0))
    box_width = r.shape[1]
    # The mean colours of the interior and exterior pixels in each band pixel's window,
    # summed over the band's few pixels only, not filtered over the whole box.
    colours = np.ascontiguousarray(image[y0:y1, x0:x1]).reshape(-1, 3)
    sums, counts = _window_sums(colours, inner, outer, ys, xs, _WINDOW // 2)
    known = (counts[0] > 0.5) & (counts[1] > 0.5)
    one = np.float32(1.0)
    p = colours[ys[known] * box_width + xs[known]].astype(np.float32) + one
    g = sums[0][known] / counts[0][known][:, None] + one
    t = sums[1][known] / counts[1][known][:, None] + one
    gg, tt, gt = (g * g).sum(1), (t * t).sum(1), (g * t).sum(1)
    gp, tp = (g * p).sum(1), (t * p).sum(1)
    det = gg * tt - gt * gt
    a = (tt * gp - gt * tp) / np.maximum(det, 1e-6)
    b = (gg * tp - gt * gp) / np.maximum(det, 1e-6)
    total = a + b
    share = np.where(a <= 0, 0.0, np.where(b < 0, 1.0, a / np.where(total > 0, total, 1.0)))
    d = g - t
    along = ((p - t) * d).sum(1) / np.maximum((d * d).sum(1), 1e-6)
    share = np.where(det > _MIN_SINE**2 * gg * tt, share, along)
    out = region.copy()
    out[ys[known] + y0, xs[known] + x0] = share > 0.5
    return out


@njit(cache=True)
def _window_sums(
    colours: np.ndarray,
    inner: np.ndarray,
    outer: np.ndarray,
    ys: np.ndarray,
    xs: np.ndarray,
    half: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Per band pixel ``(ys[i], xs[i])``: the summed RGB ``sums[k, i]`` (float32 (2, N, 3))
    and the count ``counts[k, i]`` (float32 (2, N)) of the interior (k = 0, ``inner`` set) and
    exterior (k = 1, ``outer`` set) pixels of the (2 half + 1)^2 window around it, the window
    clamped to the box. ``colours`` is the box's (rows * cols, 3) uint8 RGB. The sums are of
    integers below 2^24, exact in float32 in any order."""
    rows, cols = inner.shape
    n = len(ys)
    sums = np.zeros((2, n, 3), np.float32)
    counts = np.zeros((2, n), np.float32)
    for i in range(n):
        for dy in range(-half, half + 1):
            row = min(max(ys[i] + dy, 0), rows - 1)
            for dx in range(-half, half + 1):
                col = min(max(xs[i] + dx, 0), cols - 1)
                at = row * cols + col
                if inner[row, col]:
                    counts[0, i] += 1.0
                    for c in range(3):
                        sums[0, i, c] += colours[at, c]
                if outer[row, col]:
                    counts[1, i] += 1.0
                    for c in range(3):
                        sums[1, i, c] += colours[at, c]
    return sums, counts
