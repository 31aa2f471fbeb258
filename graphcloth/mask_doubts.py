"""How far a garment mask can be trusted: :class:`MaskEstimate` (a mask, its confidence and its
doubts in words), shared by the plain mask of rendered views
(:func:`graphcloth.masks.plain_mask_estimate`) and the photograph mask
(:func:`graphcloth.photo_mask.estimate_garment_mask`), the photograph mask's shape checks, and
the plain mask's checks for table patches at its outline (:func:`notch_share`) and for the
table in shadow taken as garment (:func:`shadow_share`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["MaskEstimate", "notch_share", "shadow_share", "shape_doubts"]

# The deepest shadow of a rendered view keeps about this share of the table's luminance (the
# renderer's shadows reach 35 %; 0.35, the photograph mask's bound, missed their cores).
_RENDERED_SHADOW_DARKEST = 0.2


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


def notch_share(region: np.ndarray) -> float:
    """Share of the ``bool`` ``(H, W)`` mask ``region``'s area that a closing with a 5 x 5
    disc, holes then filled, adds to it.

    Table-coloured patches of a melange or a print that reach the outline are left out of a
    mask, and hole filling cannot take them back: they open onto the table through mouths a
    few pixels wide, which the closing seals. A garment's own outline has no such pockets:
    the closing adds its corners' few pixels."""
    # Only the region's box can change: it is worked on inside a margin of twice the disc's
    # reach (what lies beyond the margin erodes nothing there).
    x, y, w, h = cv2.boundingRect(region.view(np.uint8))
    box = np.zeros((h + 8, w + 8), np.uint8)
    box[4:-4, 4:-4] = region[y : y + h, x : x + w]
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
    closed = cv2.morphologyEx(box, cv2.MORPH_CLOSE, disc)
    # Imported here: graphcloth.masks imports this module.
    from graphcloth.masks import fill_holes

    added = np.count_nonzero(fill_holes(closed.view(bool))) - np.count_nonzero(box)
    return added / max(np.count_nonzero(box), 1)


def shadow_share(
    lab: np.ndarray,
    region: np.ndarray,
    centre: np.ndarray,
    spread: np.ndarray,
    threshold: float,
) -> tuple[float, float]:
    """Shares of the ``bool`` ``(H, W)`` mask ``region``'s pixels, and of its interior's (more
    than 4 px inside its outline), that are the table in shadow.

    A cast shadow is the table under less light: in CIELAB its lightness is lower and its
    a* and b* shrink towards grey by the same factor as its :math:`f(Y) = (L^* + 16) / 116`
    (the cube root of its luminance). A pixel is table in shadow when, its a* and b* divided
    by that factor (the table's over the pixel's), it lies within ``threshold`` spreads of the
    table's chroma, and it is darker than the table by more than ``threshold`` spreads of
    lightness but keeps at least ``_RENDERED_SHADOW_DARKEST`` of its luminance. The plain
    mask counts lightness a third, so a dark garment's shadow, whose chroma the darkening
    shrinks by several spreads, is taken in as a band along the outline; a garment coloured
    like the table's shadow is so in its interior too.

    Parameters
    ----------
    lab : (H, W, 3) uint8
        OpenCV's 8-bit CIELAB of the image (L* scaled to 0-255, a* and b* offset by 128).
    region : (H, W) bool
        The mask found.
    centre, spread : (3,) float
        The table's median L, a, b (OpenCV's 8-bit scale) and robust spread of each.
    threshold : float
        Distance in spreads within which a colour is the table's.

    Returns
    -------
    tuple of float
        The share over the whole region and over its interior (0 where it has none).
    """
    if not region.any():
        return 0.0, 0.0
    pixels = lab[region].astype(np.float32)
    lightness = pixels[:, 0] * np.float32(100.0 / 255.0) + np.float32(16.0)
    # The table's f(Y) over the pixel's: how much the darkening shrank the pixel's chroma.
    ratio = np.float32(centre[0] * 100.0 / 255.0 + 16.0) / lightness
    chroma_a = ((pixels[:, 1] - 128.0) * ratio - (centre[1] - 128.0)) / spread[1]
    chroma_b = ((pixels[:, 2] - 128.0) * ratio - (centre[2] - 128.0)) / spread[2]
    shaded = (
        (chroma_a * chroma_a + chroma_b * chroma_b <= threshold * threshold)
        & (centre[0] - pixels[:, 0] > threshold * spread[0])
        & (ratio <= _RENDERED_SHADOW_DARKEST ** (-1.0 / 3.0))
    )
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9))
    # The interior, read at the region's pixels (the order of ``lab[region]``).
    interior = cv2.erode(region.view(np.uint8), disc).view(bool)[region]
    inner = np.count_nonzero(interior)
    inner_share = np.count_nonzero(shaded & interior) / inner if inner else 0.0
    return float(np.count_nonzero(shaded) / len(pixels)), float(inner_share)
