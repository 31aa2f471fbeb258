"""Synthetic depth maps of a Gaussian ridge (a wrinkle) on flat cloth, for tests and benchmarks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.checks import as_generator

__all__ = ["Ridge", "synthetic_ridge"]


@dataclass(frozen=True)
class Ridge:
    """A depth image with one straight Gaussian ridge.

    Attributes
    ----------
    depth : np.ndarray of float32, shape (H, W)
        Metres; the ridge is nearer the camera (smaller depth) than the cloth around it.
    crest_point : tuple of float
        A pixel (x, y) on the crest line.
    angle_deg : float
        Direction of the crest line, degrees from the image x axis towards +y.
    """

    depth: np.ndarray
    crest_point: tuple[float, float]
    angle_deg: float

    def distance_to_crest(self, xy: tuple[float, float]) -> float:
        """Distance in pixels from ``xy`` to the crest line."""
        angle = np.radians(self.angle_deg)
        normal = np.array([-np.sin(angle), np.cos(angle)])
        return float(abs((np.asarray(xy) - np.asarray(self.crest_point)) @ normal))


def synthetic_ridge(
    shape: tuple[int, int] = (96, 96),
    *,
    angle_deg: float = 90.0,
    width_px: float = 4.0,
    height: float = 0.02,
    distance: float = 1.0,
    tilt: float = 0.0,
    noise: float = 0.0,
    rng: int | np.random.Generator,
) -> Ridge:
    """A flat surface at ``distance`` with a Gaussian ridge through a random point near the centre.

    Parameters
    ----------
    shape : tuple of int
        (H, W) pixels.
    angle_deg : float
        Crest direction, degrees from the x axis towards +y (90 = a vertical crest, which the
        study's horizontal window sees best).
    width_px : float
        Standard deviation of the ridge's cross-section, pixels.
    height : float
        Ridge height, metres.
    distance : float
        Depth of the flat surface, metres.
    tilt : float
        Depth slope of the surface along x, metres per pixel (a table seen at an angle).
    noise : float
        Standard deviation of Gaussian depth noise, metres.
    rng : int or numpy.random.Generator
        Seed (>= 0) or generator for the crest point and the noise (required).

    Returns
    -------
    Ridge
    """
    rng = as_generator(rng, name="synthetic_pile")
    h, w = shape
    crest = (w / 2 + rng.uniform(-w / 8, w / 8), h / 2 + rng.uniform(-h / 8, h / 8))
    angle = np.radians(angle_deg)
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    across = (cols - crest[0]) * -np.sin(angle) + (rows - crest[1]) * np.cos(angle)
    depth = distance + tilt * cols - height * np.exp(-(across**2) / (2 * width_px**2))
    depth = depth + rng.normal(0.0, noise, size=shape) if noise > 0 else depth
    return Ridge(depth=depth.astype(np.float32), crest_point=crest, angle_deg=float(angle_deg))
