"""Re-placing a garment mask's boundary pixel by pixel: is each pixel more garment than table?
And cutting out the table that reaches into a mask from outside (a slit between legs).

A boundary pixel of a photograph mixes the garment's colour with the table's (the lens and the
sensor blur the edge). Its mask value is whether the garment's share of that mix exceeds a
half. The share is estimated against the colours next to it -- the garment just inside, the
table just outside, each a local mean -- so that textured fabric, a dark seam and the table's
own shading are the colours the pixel is compared with, not the whole image's; and the table
may be darker at the pixel than around it (a cast shadow), which does not count as garment.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from numba import njit

from graphcloth.masks import component_areas
from graphcloth.table_distance import SHADOW_DARKEST

__all__ = ["lit_table", "replace_boundary", "without_table_slits"]

# Local colour means are over this window (pixels, full resolution) around each pixel.
_WINDOW = 5
# Below this sine of the angle between the garment's and the table's RGB (same chromaticity,
# only brightness differs) a darker table cannot be told from garment: there the share is
# measured along the line between the two colours.
_MIN_SINE = 0.05

# The table as lit (see lit_table): this percentile of the frame's RGB sums, times this margin
# (the table's own shading and a blurred garment's colour in the table's window darken it by
# less).
_LIT_PERCENTILE = 5
_LIT_MARGIN = 0.9
# Beside a cast shadow, a textured garment's rim is fitted with the garment colour in its
# window nearest its own where that colour lies farther than this share of the garment-table
# contrast from the garment's mean (see replace_boundary).
_TEXTURE_SHARE = 0.35

# Table reaching into the region from outside (see without_table_slits) is cut out where it
# is no wider than twice _SLIT of the garment's size (the square root of its area), covers
# at least _SLIT_AREA of its area (noise at the outline carves specks), and only when the cut
# keeps _SLIT_KEPT of the region.
_SLIT = 0.04
_SLIT_AREA = 0.02
_SLIT_KEPT = 0.8


def lit_table(image: np.ndarray, border: int) -> float:
    """The RGB sum (0-765) below which the table next to a garment is taken as in a cast
    shadow, for :func:`replace_boundary`: ``_LIT_MARGIN`` times the ``_LIT_PERCENTILE``-th
    percentile of the sums over the ``border``-pixel frame of the (H, W, 3) uint8 ``image``
    (the table's darkest unshadowed parts)."""
    # np.percentile's value (linear interpolation between the two order statistics round
    # the virtual index, numpy's arithmetic) from a count of the sums, 0-765, over the frame's
    # four strips (the corners in two of them): no copies of the strips and no partition.
    counts = _frame_sum_counts(image, border)
    n = int(counts.sum())
    virtual = (n - 1) * (_LIT_PERCENTILE / 100)
    below = math.floor(virtual)
    gamma = virtual - below
    cumulative = np.cumsum(counts)
    low, high = np.searchsorted(cumulative, [below, min(below + 1, n - 1)], side="right").tolist()
    step = high - low
    value = high - step * (1 - gamma) if gamma >= 0.5 else low + step * gamma
    return _LIT_MARGIN * float(value)


@njit(cache=True)
def _frame_sum_counts(image: np.ndarray, border: int) -> np.ndarray:
    """How many pixels of each RGB sum (0-765) the four ``border``-pixel strips along the
    sides of the (H, W, 3) uint8 ``image`` hold together, each strip counted whole (a corner
    pixel twice)."""
    height, width = image.shape[:2]
    counts = np.zeros(766, np.int64)
    for first, last, columns in (
        (0, border, True),  # the top strip's rows, every column
        (height - border, height, True),
        (0, border, False),  # the left strip's columns, every row
        (width - border, width, False),
    ):
        for a in range(first, last):
            for b in range(width if columns else height):
                i, j = (a, b) if columns else (b, a)
                counts[np.int64(image[i, j, 0]) + image[i, j, 1] + image[i, j, 2]] += 1
    return counts


def replace_boundary(image: np.ndarray, region: np.ndarray, lit: float = 0.0) -> np.ndarray:
    """The mask ``region`` with each pixel of its one-pixel rim and halo re-decided.

    Parameters
    ----------
    image : (H, W, 3) uint8
        The RGB photograph.
    region : (H, W) bool
        The garment mask found, whose boundary lies within a pixel of the true one.
    lit : float
        RGB sum (0-765) of the table as lit (:func:`lit_table`); 0: no table is taken as in
        shadow. Where the table next to a pixel is darker, its share is counted in units of
        the lit table.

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
    are nearly parallel the share is the projection of :math:`p - t` on :math:`g - t`. A pixel
    darker than the deepest shadow (its RGB sum below
    :data:`graphcloth.table_distance.SHADOW_DARKEST` times :math:`t`'s) is garment: a shadow
    cannot make the table that dark, and a black stripe at the outline fits as a dim mix whose
    table share is often the larger. Where :math:`t`'s RGB sum is below ``lit`` (a cast
    shadow next to the garment), :math:`b` is multiplied by their ratio: a garment rim pixel
    mixes the garment with the table as lit (the shadow falls beside the garment, not on its
    pixels), and measured against the shadowed table its table share came out too large by
    the shadow's depth (a rim of garment lost along every shadowed edge). There too, where the
    interior pixel in the window nearest :math:`p` in RGB lies farther than
    ``_TEXTURE_SHARE`` of :math:`|g - t|` from :math:`g`, it replaces :math:`g`: a dark check
    or stripe at a textured garment's outline fitted against the texture's mean came out
    nearer the shadowed table, and was lost. (Away from a shadow and on plain garments the
    mean stays: under blur the nearest interior pixel is itself a mix with the table.)
    """
    # Only the garment's bounding box (and a margin for the windows) is worked on.
    margin = _WINDOW // 2 + 2
    x, y, w, h = cv2.boundingRect(region.view(np.uint8))
    height, width = region.shape
    y0, x0 = max(y - margin, 0), max(x - margin, 0)
    y1, x1 = min(y + h + margin, height), min(x + w + margin, width)
    box = np.ascontiguousarray(region[y0:y1, x0:x1]).view(np.uint8)
    colours = np.ascontiguousarray(image[y0:y1, x0:x1]).reshape(-1, 3)
    out = region.copy()
    out[y0:y1, x0:x1] = _redecide(
        colours,
        box,
        _WINDOW // 2,
        np.float32(_MIN_SINE**2),
        np.float32(SHADOW_DARKEST),
        np.float32(lit + 3.0),  # the kernel's colours are each plus 1
        np.float32(_TEXTURE_SHARE**2),
    ).view(bool)
    return out


def without_table_slits(region: np.ndarray, table: np.ndarray) -> np.ndarray:
    """The garment mask ``region`` ((H, W) bool) less the table that reaches into it from
    outside: its ``table`` pixels ((H, W) bool, those whose unsmoothed distance is the
    table's) joined (8-connected) through such pixels to the table outside or to the region's
    rim, in parts no wider than twice ``_SLIT`` of the garment's size (the square root of its
    area, pixels) and at least ``_SLIT_AREA`` of its area. Returns an (H, W) bool mask.

    The smoothing that finds the garment blurs a slit a few pixels wide (trousers with their
    legs close) into garment; unsmoothed, its pixels are the table's. The rim counts as
    outside: a mixed pixel there can close a slit's mouth. Table-coloured stripes inside the
    garment are not joined to the outside, and table-coloured patches reaching the outline
    are wider or smaller: both stay. The region itself when the cut would split it or keep
    less than ``_SLIT_KEPT`` of it."""
    # Everything happens inside the region's box grown by a pixel: the grown ring is table
    # (outside) wherever the box does not meet the image's edge, so a table path that leaves
    # the box passes through it, the distances to the nearest non-carved pixel and the
    # labels' raster order are those of the whole image, and the erosion sees the image's
    # own edge where the box meets it (tests/test_photo_mask_slit.py compares both).
    height, width = region.shape
    x, y, w, h = cv2.boundingRect(region.view(np.uint8))
    if w == 0:
        return region
    y0, x0 = max(y - 1, 0), max(x - 1, 0)
    box = (slice(y0, min(y + h + 1, height)), slice(x0, min(x + w + 1, width)))
    inside = np.ascontiguousarray(region[box])
    rim = ~cv2.erode(inside.view(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    open_to_table = ~inside | table[box]
    count, labels = cv2.connectedComponents(open_to_table.view(np.uint8), connectivity=8)
    # The labels of table parts that reach the outside or the rim (label 0 is the garment's
    # non-table pixels, never among them).
    outside = np.zeros(count, bool)
    outside[labels[rim & open_to_table]] = True
    carved = inside & outside[labels]
    if not carved.any():
        return region
    # Each carved part's widest point (twice its pixels' largest distance from the rest) and
    # its area: noise and table-like texture at the outline make small or wide parts.
    area = int(np.count_nonzero(inside))
    depth = cv2.distanceTransform(carved.view(np.uint8), cv2.DIST_L2, 3)
    count, parts = cv2.connectedComponents(carved.view(np.uint8), connectivity=8)
    deepest = np.zeros(count, np.float32)
    np.maximum.at(deepest, parts[carved], depth[carved])
    sizes = np.bincount(parts[carved], minlength=count)
    slit = (deepest <= _SLIT * np.sqrt(area)) & (sizes >= _SLIT_AREA * area)
    carved &= slit[parts]
    if not carved.any():
        return region
    kept = inside & ~carved
    pieces, labels, areas = component_areas(kept.view(np.uint8), 8)
    largest = int(areas[1:].max()) if pieces > 1 else 0
    # Specks the cut leaves (up to 1 % of the region) are dropped; larger pieces mean a split.
    if largest < _SLIT_KEPT * area or largest < areas[1:].sum() - 0.01 * area:
        return region
    out = np.zeros_like(region)
    out[box] = labels == 1 + int(np.argmax(areas[1:]))
    return out


@njit(cache=True, error_model="numpy")
def _redecide(
    colours: np.ndarray,
    region: np.ndarray,
    half: int,
    min_sine_squared: np.float32,
    darkest: np.float32,
    lit: np.float32,
    texture_squared: np.float32,
) -> np.ndarray:
    """The box ``region`` (uint8 (h, w), 0/1) with each rim and halo pixel re-decided from
    the box's RGB ``colours`` ((h * w, 3) uint8), in float32 as :func:`replace_boundary`
    describes: interior pixels are garment pixels whose four neighbours in the box are
    garment, exterior ones likewise table; band pixels are the rest; a band pixel whose RGB
    sum is below ``darkest`` times the table mean's is garment; a table mean whose RGB sum
    (each channel plus 1) is below ``lit`` scales the table share by their ratio, and there
    the interior pixel of the window nearest the band pixel's colour (the first in raster
    order) is the garment colour where its squared distance from the garment mean exceeds
    ``texture_squared`` times the mean's from the table mean. The window
    means are of integer sums below 2^24, exact in float32; the fit's arithmetic is numpy's,
    operation by operation (no fused multiply-adds)."""
    rows, cols = region.shape
    # Each pixel's part: 1 interior (garment), 2 exterior (table), 0 the band between.
    part = np.empty((rows, cols), np.uint8)
    for i in range(rows):
        # A neighbour outside the box does not count: the clamped index reads the pixel
        # itself, which changes neither "all four set" nor "none set".
        up, down = max(i - 1, 0), min(i + 1, rows - 1)
        here, above, below, kinds = region[i], region[up], region[down], part[i]
        # The inner columns need no clamping (and the loop vectorises); the two edge ones do.
        for j in range(1, cols - 1):
            count = here[j] + above[j] + below[j] + here[j - 1] + here[j + 1]
            kinds[j] = 1 if count == 5 else 2 if count == 0 else 0
        for j in (0, cols - 1):
            left, right = max(j - 1, 0), min(j + 1, cols - 1)
            count = here[j] + above[j] + below[j] + here[left] + here[right]
            kinds[j] = 1 if count == 5 else 2 if count == 0 else 0
    out = region.copy()
    one = np.float32(1.0)
    floor = np.float32(1e-6)
    for i in range(rows):
        for j in range(cols):
            if part[i, j] != 0:
                continue
            # Integer sums over the window (clamped to the box): exact, as float32 sums of
            # these integers were.
            n_garment = n_table = 0
            garment0 = garment1 = garment2 = table0 = table1 = table2 = 0
            here = i * cols + j
            nearest = -1
            least = 1 << 30
            for dy in range(-half, half + 1):
                row = min(max(i + dy, 0), rows - 1)
                for dx in range(-half, half + 1):
                    col = min(max(j + dx, 0), cols - 1)
                    at = row * cols + col
                    kind = part[row, col]
                    if kind == 1:
                        c0 = np.int64(colours[at, 0]) - colours[here, 0]
                        c1 = np.int64(colours[at, 1]) - colours[here, 1]
                        c2 = np.int64(colours[at, 2]) - colours[here, 2]
                        squared = c0 * c0 + c1 * c1 + c2 * c2
                        if squared < least:
                            least, nearest = squared, at
                        n_garment += 1
                        garment0 += colours[at, 0]
                        garment1 += colours[at, 1]
                        garment2 += colours[at, 2]
                    elif kind == 2:
                        n_table += 1
                        table0 += colours[at, 0]
                        table1 += colours[at, 1]
                        table2 += colours[at, 2]
            if n_garment == 0 or n_table == 0:
                continue  # no garment or no table colour near: the pixel keeps its value
            at = i * cols + j
            p0 = np.float32(colours[at, 0]) + one
            p1 = np.float32(colours[at, 1]) + one
            p2 = np.float32(colours[at, 2]) + one
            count = np.float32(n_garment)
            g0 = np.float32(garment0) / count + one
            g1 = np.float32(garment1) / count + one
            g2 = np.float32(garment2) / count + one
            count = np.float32(n_table)
            t0 = np.float32(table0) / count + one
            t1 = np.float32(table1) / count + one
            t2 = np.float32(table2) / count + one
            table_sum = t0 + t1 + t2
            if table_sum < lit:
                # Beside a shadow: a texture's own colour where it is far from its mean.
                n0 = np.float32(colours[nearest, 0]) + one
                n1 = np.float32(colours[nearest, 1]) + one
                n2 = np.float32(colours[nearest, 2]) + one
                spread = (n0 - g0) * (n0 - g0) + (n1 - g1) * (n1 - g1) + (n2 - g2) * (n2 - g2)
                contrast = (g0 - t0) * (g0 - t0) + (g1 - t1) * (g1 - t1) + (g2 - t2) * (g2 - t2)
                if spread > texture_squared * contrast:
                    g0, g1, g2 = n0, n1, n2
            gg = g0 * g0 + g1 * g1 + g2 * g2
            tt = t0 * t0 + t1 * t1 + t2 * t2
            gt = g0 * t0 + g1 * t1 + g2 * t2
            gp = g0 * p0 + g1 * p1 + g2 * p2
            tp = t0 * p0 + t1 * p1 + t2 * p2
            det = gg * tt - gt * gt
            a = (tt * gp - gt * tp) / max(det, floor)
            b = (gg * tp - gt * gp) / max(det, floor)
            if table_sum < lit:
                # The table next to the pixel is in shadow: its share in lit table.
                b = b * (table_sum / lit)
            total = a + b
            if a <= 0:
                share = np.float32(0.0)
            elif b < 0:
                share = one
            else:
                share = a / (total if total > 0 else one)
            if not det > min_sine_squared * gg * tt:
                d0, d1, d2 = g0 - t0, g1 - t1, g2 - t2
                along = (p0 - t0) * d0 + (p1 - t1) * d1 + (p2 - t2) * d2
                share = along / max(d0 * d0 + d1 * d1 + d2 * d2, floor)
            if p0 + p1 + p2 < darkest * (t0 + t1 + t2):
                # Darker than the deepest shadow of the table next to it: garment (a black
                # stripe at the outline fits as a dim mix, the table's share often the larger).
                share = one
            out[i, j] = share > 0.5
    return out
