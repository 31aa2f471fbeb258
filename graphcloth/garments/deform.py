"""Mild, smooth non-rigid deformation of a garment outline.

The displacement is a sum of plane waves, ``u(p) = sum_k a_k e_k sin(w_k . p + phi_k)``.
Its Jacobian has operator norm at most ``sum_k |a_k| |w_k|``, kept below `max_strain` < 1, so
``p -> p + u(p)`` is one-to-one (a simple polygon stays simple, its orientation is kept) and
distances change by at most that fraction (gaps between legs stay open).
"""

from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentValueError


@dataclass(frozen=True, eq=False)
class WaveDeformation:
    """A smooth displacement field, a sum of K plane waves.

    Attributes
    ----------
    amplitudes : (K,) float64, metres
    directions : (K, 2) float64 unit vectors, the direction of each wave's displacement
    wavevectors : (K, 2) float64, radians per metre
    phases : (K,) float64, radians
    """

    amplitudes: np.ndarray
    directions: np.ndarray
    wavevectors: np.ndarray
    phases: np.ndarray

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Displace (M, 2) points (metres); returns a new (M, 2) float64 array."""
        p = np.asarray(points, dtype=np.float64)
        waves = np.sin(p @ self.wavevectors.T + self.phases) * self.amplitudes
        return p + waves @ self.directions

    @property
    def max_strain(self) -> float:
        """Bound on the Jacobian's operator norm of the displacement."""
        return float(np.sum(np.abs(self.amplitudes) * np.linalg.norm(self.wavevectors, axis=1)))


def sample_deformation(
    extent: float,
    *,
    rng: np.random.Generator,
    max_strain: float = 0.12,
    n_waves: int = 3,
) -> WaveDeformation:
    """Sample a smooth deformation for a garment of size `extent`.

    Parameters
    ----------
    extent : float
        Largest side of the garment's bounding box, metres; wavelengths are 0.7 to 2 times it.
    rng : numpy.random.Generator
    max_strain : float
        Bound on the displacement's Jacobian norm, in [0, 1).
    n_waves : int
        Number of plane waves K >= 1.

    Returns
    -------
    WaveDeformation
    """
    if not 0.0 <= max_strain < 1.0:
        raise ArgumentValueError(f"max_strain must be in [0, 1), got {max_strain}")
    if n_waves < 1:
        raise ArgumentValueError(f"n_waves must be at least 1, got {n_waves}")
    if not extent > 0.0:
        raise ArgumentValueError(f"extent must be positive, got {extent}")
    wave_angle = rng.uniform(0.0, 2 * np.pi, n_waves)
    wavelength = extent * rng.uniform(0.7, 2.0, n_waves)
    wavevectors = (2 * np.pi / wavelength)[:, None] * np.column_stack(
        [np.cos(wave_angle), np.sin(wave_angle)]
    )
    push_angle = rng.uniform(0.0, 2 * np.pi, n_waves)
    directions = np.column_stack([np.cos(push_angle), np.sin(push_angle)])
    phases = rng.uniform(0.0, 2 * np.pi, n_waves)
    # Share the strain budget between the waves at random, using 50-100 % of it in total.
    share = rng.dirichlet(np.ones(n_waves)) * rng.uniform(0.5, 1.0) * max_strain
    amplitudes = share / np.linalg.norm(wavevectors, axis=1)
    return WaveDeformation(amplitudes, directions, wavevectors, phases)
