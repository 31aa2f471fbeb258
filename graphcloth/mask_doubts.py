"""How far a garment mask can be trusted: :class:`MaskEstimate` (a mask, its confidence and its
doubts in words), shared by the plain mask of rendered views
(:func:`graphcloth.masks.plain_mask_estimate`) and the photograph mask
(:func:`graphcloth.photo_mask.estimate_garment_mask`), and the photograph mask's shape checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["MaskEstimate", "shape_doubts"]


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
