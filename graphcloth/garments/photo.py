"""Photographic corruptions of a rendered garment: cast shadow, exposure, white balance,
sensor noise, blur and JPEG compression, each seeded, so that masks can be judged on what a
real camera gives.
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.checks import ArgumentValueError

from .shape import as_generator

__all__ = ["CORRUPTIONS", "corrupt_photo"]

#: The corruptions :func:`corrupt_photo` knows, in the order they are applied.
CORRUPTIONS: tuple[str, ...] = ("shadow", "exposure", "white_balance", "blur", "noise", "jpeg")


def corrupt_photo(
    image: np.ndarray,
    mask: np.ndarray,
    *,
    rng: int | np.random.Generator,
    kinds: tuple[str, ...] = CORRUPTIONS,
) -> np.ndarray:
    """Apply photographic corruptions to an RGB rendering of a garment.

    Ranges (drawn uniformly):

    - ``shadow``: the garment's outline, offset by 1-6 % of the shorter image side and blurred
      (sigma 0.5-3 % of it), darkens the table by 25-60 % (a lamp at an angle);
    - ``exposure``: all channels times a gain in [0.6, 1.4], clipped to [0, 255];
    - ``white_balance``: each channel times a gain in [0.8, 1.2];
    - ``blur``: Gaussian, sigma 0.5-1.5 pixels;
    - ``noise``: Gaussian, sigma 3-10 grey levels per pixel and channel;
    - ``jpeg``: JPEG compression at quality 10-30.

    Parameters
    ----------
    image : (H, W, 3) uint8
        RGB rendering.
    mask : (H, W) bool
        The garment's true mask (the shadow falls on the table only, never on the garment).
    rng : int or numpy.random.Generator
    kinds : tuple of str
        Which corruptions to apply, a subset of :data:`CORRUPTIONS` (applied in its order).

    Returns
    -------
    (H, W, 3) uint8 RGB image.

    Raises
    ------
    robots.checks.ArgumentValueError
        Wrong image or mask shape or dtype, or an unknown corruption name.
    """
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3:
        raise ArgumentValueError(
            f"image must be a uint8 (H, W, 3) array, got {getattr(image, 'shape', image)}"
        )
    if not isinstance(mask, np.ndarray) or mask.dtype != bool or mask.shape != image.shape[:2]:
        raise ArgumentValueError(f"mask must be bool with shape {image.shape[:2]}")
    unknown = set(kinds) - set(CORRUPTIONS)
    if unknown:
        raise ArgumentValueError(
            f"unknown corruptions {sorted(unknown)}; known: {', '.join(CORRUPTIONS)}"
        )
    rng = as_generator(rng)
    height, width = mask.shape
    size = min(height, width)
    out = image.astype(np.float32)
    if "shadow" in kinds:
        offset = rng.uniform(0.01, 0.06, 2) * size * rng.choice([-1.0, 1.0], 2)
        shift = np.float32([[1, 0, offset[0]], [0, 1, offset[1]]])
        shadow = cv2.warpAffine(mask.astype(np.float32), shift, (width, height))
        shadow = cv2.GaussianBlur(shadow, (0, 0), rng.uniform(0.005, 0.03) * size)
        shadow[mask] = 0.0
        out *= (1.0 - rng.uniform(0.25, 0.6) * shadow)[..., None]
    if "exposure" in kinds:
        out *= rng.uniform(0.6, 1.4)
    if "white_balance" in kinds:
        out *= rng.uniform(0.8, 1.2, 3).astype(np.float32)
    out = np.clip(out, 0.0, 255.0)
    if "blur" in kinds:
        out = cv2.GaussianBlur(out, (0, 0), rng.uniform(0.5, 1.5))
    if "noise" in kinds:
        out += rng.uniform(3.0, 10.0) * rng.standard_normal(out.shape).astype(np.float32)
    out = np.clip(out, 0.0, 255.0).astype(np.uint8)
    if "jpeg" in kinds:
        quality = int(rng.integers(10, 31))
        ok, data = cv2.imencode(".jpg", out[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
        out = cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1].copy()
    return out
