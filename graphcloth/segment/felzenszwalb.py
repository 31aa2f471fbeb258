"""Felzenszwalb graph-based segmentation with the table removed: a baseline of the table."""

from __future__ import annotations

import cv2
import numpy as np

from .interface import Segmentation, check_rgb, relabel_areas


class FelzenszwalbSegmenter:
    """Felzenszwalb graph-based segmentation with the table removed.

    ``skimage.segmentation.felzenszwalb(rgb, scale=k, sigma=sigma, min_size=min_size)``; a
    segment is the table when at least ``border_share`` of its pixels lie on the image's
    outer ``border_px`` ring or its mean colour is within ``table_delta_e`` (CIE Lab Delta E)
    of the border's median colour.

    Parameters
    ----------
    k : float, the scale (the laundry-sorting study's k = 500)
    sigma : float, pre-smoothing, pixels
    min_size : int, least segment size, pixels
    """

    name = "felzenszwalb"

    def __init__(
        self,
        *,
        k: float = 500.0,
        sigma: float = 0.8,
        min_size: int = 50,
        border_px: int = 4,
        border_share: float = 0.02,
        table_delta_e: float = 12.0,
        min_area: float = 0.002,
    ) -> None:
        self.k, self.sigma, self.min_size = k, sigma, min_size
        self.border_px, self.border_share = border_px, border_share
        self.table_delta_e, self.min_area = table_delta_e, min_area

    def segment(self, rgb: np.ndarray, depth: np.ndarray | None = None) -> Segmentation:
        """Segment an (H, W, 3) uint8 RGB image; depth is not used."""
        from skimage.segmentation import felzenszwalb

        rgb = check_rgb(rgb)
        segments = felzenszwalb(rgb, scale=self.k, sigma=self.sigma, min_size=self.min_size) + 1
        n = int(segments.max()) + 1
        border = np.zeros(segments.shape, dtype=bool)
        b = self.border_px
        border[:b], border[-b:], border[:, :b], border[:, -b:] = True, True, True, True
        size = np.bincount(segments.ravel(), minlength=n)
        on_border = np.bincount(segments[border], minlength=n)
        lab = cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB).reshape(-1, 3).astype(np.float64)
        lab[:, 0] *= 100.0 / 255.0
        lab[:, 1:] -= 128.0
        mean = (
            np.stack(
                [np.bincount(segments.ravel(), weights=lab[:, c], minlength=n) for c in range(3)], 1
            )
            / np.maximum(size, 1)[:, None]
        )
        table_colour = np.median(lab[border.ravel()], axis=0)
        table = (on_border >= self.border_share * size) | (
            np.linalg.norm(mean - table_colour, axis=1) <= self.table_delta_e
        )
        table[0] = True
        areas = np.where(table[segments], 0, segments)
        min_area = max(int(np.ceil(self.min_area * areas.size)), 1)
        return relabel_areas(areas, np.ones(areas.shape), min_area=min_area, method=self.name)

    def __repr__(self) -> str:
        return f"FelzenszwalbSegmenter(k={self.k}, sigma={self.sigma}, min_size={self.min_size})"
