"""Canonical views of a garment mask: turned upright, centred on its centroid, scaled by the
square root of its area, at ``VIEW_SIZE`` pixels a side (what the category classifiers of
:mod:`graphcloth.category` and :mod:`graphcloth.category_pair` see; :mod:`graphcloth.orientation`
makes about a hundred per frame estimate).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from graphcloth.mask_resize import shrink_mask
from graphcloth.masks import validate_mask

__all__ = ["VIEW_SIZE", "PreparedMask", "canonical_view", "prepare_mask", "view_at", "views_at"]

#: Side of the canonical views, pixels.
VIEW_SIZE = 32
# The square root of the garment's area spans this share of the view's side.
_VIEW_SCALE = 0.45


@dataclass(frozen=True, eq=False)
class PreparedMask:
    """A mask made ready for many views: downsampled (area-weighted), blurred to about a view
    pixel; its centroid and the square root of its area, in its own pixels."""

    source: np.ndarray
    centre: np.ndarray
    size: float


# The prepared mask's square root of area, pixels: twice the view's, so that the view
# resamples a finer image.
_PREPARED_SIZE = 2.0 * _VIEW_SCALE * VIEW_SIZE


def prepare_mask(mask: np.ndarray) -> PreparedMask:
    """``mask`` ((H, W) bool, a valid garment mask) made ready for :func:`view_at` and
    :func:`views_at`."""
    area = float(np.count_nonzero(mask))
    factor = min(1.0, _PREPARED_SIZE / np.sqrt(area))
    # OpenCV's INTER_AREA values, summed over the garment's box only.
    source = shrink_mask(mask, factor=factor) if factor < 1.0 else mask.astype(np.float32)
    # Anti-aliasing: blur to about the view's pixel before sampling it.
    total = float(source.sum())
    scale = _VIEW_SCALE * VIEW_SIZE / np.sqrt(total)
    sigma = 0.5 / scale
    if sigma > 0.7:
        source = cv2.GaussianBlur(source, (0, 0), sigma)
    ys, xs = np.indices(source.shape, dtype=np.float64)
    centre = np.array([(xs * source).sum(), (ys * source).sum()]) / float(source.sum())
    return PreparedMask(source, centre, float(np.sqrt(total)))


def view_at(prepared: PreparedMask, up: np.ndarray | tuple[float, float]) -> np.ndarray:
    """The view (VIEW_SIZE, VIEW_SIZE) float32 in [0, 1] of ``prepared`` with ``up`` (image
    coordinates, any length) turned to the view's top."""
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    return _warp(prepared, np.array([ux]), np.array([uy]))[0]


def views_at(prepared: PreparedMask, angles: np.ndarray | list[float]) -> np.ndarray:
    """The views (N, VIEW_SIZE, VIEW_SIZE) float32 at ``angles`` (degrees clockwise on
    screen from the image's up, as :func:`graphcloth.orientation.up_vector`): those of
    :func:`view_at` at each angle's up vector, made in one batch (this runs about a hundred
    times per frame estimate)."""
    theta = np.deg2rad(np.asarray(angles, np.float64))
    ux, uy = np.sin(theta), -np.cos(theta)
    norm = np.hypot(ux, uy)
    return _warp(prepared, ux / norm, uy / norm)


def _warp(prepared: PreparedMask, ux: np.ndarray, uy: np.ndarray) -> np.ndarray:
    """The views (N, VIEW_SIZE, VIEW_SIZE) float32 with unit up vectors ``(ux, uy)`` (N,)."""
    scale = _VIEW_SCALE * VIEW_SIZE / prepared.size
    # Rotation taking (ux, uy) to (0, -1), as in the fold planner's garment frame, scaled,
    # and the offset that puts the centroid at the view's centre.
    a, b, c, d = -uy * scale, ux * scale, -ux * scale, -uy * scale
    cx, cy = prepared.centre
    half = 0.5 * (VIEW_SIZE - 1)
    matrices = np.stack(
        [a, b, half - a * cx - b * cy, c, d, half - c * cx - d * cy], axis=1
    ).astype(np.float32)
    views = np.empty((len(ux), VIEW_SIZE, VIEW_SIZE), np.float32)
    for view, matrix in zip(views, matrices.reshape(-1, 2, 3), strict=True):
        cv2.warpAffine(
            prepared.source, matrix, (VIEW_SIZE, VIEW_SIZE), dst=view, flags=cv2.INTER_LINEAR
        )
    # Gaussian tails leave denormal floats, which slow matrix products a hundredfold.
    flat = views.reshape(-1, VIEW_SIZE)
    cv2.threshold(flat, 1e-6, 0.0, cv2.THRESH_TOZERO, dst=flat)
    cv2.min(flat, 1.0, dst=flat)
    return views


def canonical_view(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> np.ndarray:
    """The mask turned upright (``up`` to the view's top), centred on its centroid and scaled
    by the square root of its area: float32 ``(VIEW_SIZE, VIEW_SIZE)`` in [0, 1]."""
    return view_at(prepare_mask(validate_mask(mask)), up)
