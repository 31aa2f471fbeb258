"""How far a garment mask can be trusted: :class:`MaskEstimate` (a mask, its confidence and its
doubts in words), shared by the plain mask of rendered views
(:func:`graphcloth.masks.plain_mask_estimate`) and the photograph mask
(:func:`graphcloth.photo_mask.estimate_garment_mask`), the photograph mask's shape checks, and the
plain mask's outline check (:func:`left_out_share`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["MaskEstimate", "left_out_share", "shape_doubts"]


@dataclass(frozen=True, eq=False)
class MaskEstimate:
    """A garment mask with how far it can be trusted.

    Attributes
    ----------
    mask : (H, W) bool
        The garment.
    confidence : float in [0, 1]
        Agreement (IoU) of two masks found in different ways from the same image: a garment
        that stands out from its background gives the same mask both ways; a doubtful one does
        not. The photograph mask compares the masks found at 0.7 and 1.4 times its threshold;
        the plain mask compares its own with the one found when lightness counts in full.
    doubts : tuple of str
        Why the mask is doubtful, in words (empty when it is not): low confidence, a shape that
        is not garment-like, a garment cut by the image border, a garment coloured like the
        table's shadow.
    """

    mask: np.ndarray
    confidence: float
    doubts: tuple[str, ...]

    @property
    def doubtful(self) -> bool:
        """Whether a plan made on this mask should say so instead of being trusted."""
        return bool(self.doubts)


def shape_doubts(region: np.ndarray) -> list[str]:
    """Reasons why the ``bool`` ``(H, W)`` mask ``region`` does not look like one garment
    lying flat, or may be cut off by the image border (empty when neither)."""
    doubts = []
    sh, sw = region.shape
    if region[0].any() or region[-1].any() or region[:, 0].any() or region[:, -1].any():
        doubts.append("the garment touches the image border: it may be cut off")
    contours, _ = cv2.findContours(region.view(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    outline = max(contours, key=cv2.contourArea)
    area = max(cv2.contourArea(outline), 1.0)
    hull = max(cv2.contourArea(cv2.convexHull(outline)), 1.0)
    # A flat garment is at least a third of its convex hull (trousers with spread legs are
    # about half) and its outline is smooth: perimeter^2 / area ~ 20-60, noise gives far more.
    if area / hull < 0.3:
        doubts.append(f"shape not garment-like: it fills only {area / hull:.0%} of its hull")
    roughness = cv2.arcLength(outline, True) ** 2 / area
    if roughness > 150:
        doubts.append(
            f"shape not garment-like: a ragged outline (perimeter^2/area {roughness:.0f})"
        )
    if region.sum() > 0.9 * sh * sw:
        doubts.append("the garment fills the image: the background may have been taken for it")
    return doubts


def left_out_share(
    region: np.ndarray,
    distance: np.ndarray,
    threshold: float,
    *,
    inner: int = 4,
    outer: int = 8,
    level: float = 0.5,
    window: int = 17,
) -> float:
    """How much of a region's outline has garment-like pixels just outside it.

    A true outline is a step from garment to table: a few pixels outside it the distance to
    the table model is the table's own (about one spread). Where the outline runs through the
    garment instead (stripes or melange patches near the table's colour cut off at the edge,
    a garment side shaded to within the threshold), the pixels beyond it are garment that
    fell just short of the threshold. Each outline pixel's outside level is the mean distance
    of the band more than ``inner`` and at most ``outer`` pixels outside the region (chessboard
    distance) within a ``window`` x ``window`` square around it.

    Parameters
    ----------
    region : (H, W) bool
        The filled garment region.
    distance : (H, W) float32
        Each pixel's distance to the table model, in robust spreads (the region is
        ``distance > threshold``, cleaned up).
    threshold : float
        The region's threshold, spreads (> 0).
    inner, outer : int
        The band outside the outline, pixels (0 < inner < outer); 4 and 8 at the plain mask's
        working resolution (a 640x480 image at 320x240) leave out the outline's own blur.
    level : float
        Outside levels above ``level * threshold`` count as garment left out.
    window : int
        Side of the square over which the band is averaged, pixels (odd, > 2 * outer).

    Returns
    -------
    float in [0, 1]
        The share of the outline (pixels more than ``outer`` from the image border, where the
        band is whole) whose outside level is above ``level * threshold``; 0 when there is
        no such outline pixel.

    Raises
    ------
    ValueError
        Shapes that differ, a region that is not bool, a threshold that is not positive, or
        a band or window out of range.
    """
    if region.dtype != bool or region.ndim != 2:
        raise ValueError(f"region must be a 2-D bool array, got {region.dtype} {region.shape}")
    if distance.shape != region.shape:
        raise ValueError(f"distance has shape {distance.shape}, the region {region.shape}")
    if not threshold > 0:
        raise ValueError(f"threshold must be positive, got {threshold}")
    if not 0 < inner < outer or window % 2 == 0 or window <= 2 * outer:
        raise ValueError(
            f"need 0 < inner < outer and an odd window > 2 * outer, got {inner}, {outer}, {window}"
        )
    pixels = region.view(np.uint8)
    # Only the region's box (and a margin of the band and the window) is looked at.
    x, y, w, h = cv2.boundingRect(pixels)
    if w == 0:
        return 0.0
    margin = outer + window // 2 + 1
    top, left = max(y - margin, 0), max(x - margin, 0)
    box = (slice(top, y + h + margin), slice(left, x + w + margin))
    part = pixels[box]
    # Square neighbourhoods: several times cheaper to dilate with than disks.
    band = cv2.dilate(part, np.ones((2 * outer + 1,) * 2, np.uint8)) > cv2.dilate(
        part, np.ones((2 * inner + 1,) * 2, np.uint8)
    )
    rim = (part > cv2.erode(part, np.ones((3, 3), np.uint8))).view(np.uint8)
    cols, rows = cv2.findNonZero(rim).reshape(-1, 2).T  # faster than np.nonzero
    # The band is cut at the image border: outline pixels near it are left out.
    sh, sw = region.shape
    keep = (
        (rows + top >= outer)
        & (rows + top < sh - outer)
        & (cols + left >= outer)
        & (cols + left < sw - outer)
    )
    rows, cols = rows[keep], cols[keep]
    if rows.size == 0:
        return 0.0
    # Window sums from integral images, read at the outline pixels only.
    band_f = band.astype(np.float32)
    sums = cv2.integral(cv2.merge([distance[box] * band_f, band_f]), sdepth=cv2.CV_64F)
    half = window // 2
    r0 = np.maximum(rows - half, 0)
    r1 = np.minimum(rows + half + 1, part.shape[0])
    c0 = np.maximum(cols - half, 0)
    c1 = np.minimum(cols + half + 1, part.shape[1])
    window_sums = sums[r1, c1] - sums[r0, c1] - sums[r1, c0] + sums[r0, c0]
    total, count = window_sums[:, 0], window_sums[:, 1]
    seen = count > 0
    if not seen.any():
        return 0.0
    return float(np.mean(total[seen] > level * threshold * count[seen]))
