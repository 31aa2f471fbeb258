"""Bobbing: how the study's gripper closes on the top item of a pile.

Stereo depth on cloth is noisy, so the gripper closes a little above the item's estimated
height, lifts, checks whether something came up, and on an empty grasp descends a little
further (:func:`bobbing_heights`; run by :mod:`graphcloth.sorting.episode`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentValueError


@dataclass(frozen=True)
class BobbingPolicy:
    """Bobbing: lower to just above the estimated height, close, lift, check, go lower.

    The study's pick from a pile closes the gripper a little above the top item's estimated
    height (stereo depth is noisy on cloth), lifts, checks whether something came up, and on
    an empty grasp descends a little further; :mod:`graphcloth.sorting.episode` runs it.

    Attributes
    ----------
    clearance : float
        First closing height above the estimated surface, m.
    step : float
        How much further each retry descends, m.
    retries : int
        Attempts in all.
    floor : float
        Lowest closing height allowed, m (the table or the cart's floor, plus the fingers).
    """

    clearance: float = 0.02
    step: float = 0.01
    retries: int = 4
    floor: float = 0.0

    def __post_init__(self) -> None:
        if self.clearance < 0 or self.step <= 0 or self.retries < 1:
            raise ArgumentValueError(
                f"bobbing needs clearance >= 0, step > 0 and retries >= 1; got {self.clearance}, "
                f"{self.step}, {self.retries}"
            )


def bobbing_heights(surface_z: float, policy: BobbingPolicy) -> np.ndarray:
    """Closing heights to try, descending, m: ``surface_z + clearance - k step``, above floor.

    Parameters
    ----------
    surface_z : float
        Estimated height of the item's top at the grasp point, world z, m.
    policy : BobbingPolicy

    Returns
    -------
    np.ndarray of float64, shape (n,), 1 <= n <= retries
        Strictly decreasing; tries that would go below ``policy.floor`` are left out.

    Raises
    ------
    ValueError
        If `surface_z` is not finite, or even the first try is below the floor.
    """
    if not np.isfinite(surface_z):
        raise ArgumentValueError(f"surface height must be finite, got {surface_z}")
    heights = surface_z + policy.clearance - policy.step * np.arange(policy.retries)
    heights = heights[heights >= policy.floor]
    if len(heights) == 0:
        raise ArgumentValueError(
            f"the first closing height {surface_z + policy.clearance:.3f} m is below the floor "
            f"{policy.floor:.3f} m"
        )
    return heights
