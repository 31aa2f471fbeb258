"""Each fragment's summed colour, for the mixture joins of a patterned fabric's pieces.

:func:`~graphcloth.segment.regions.vote_areas` sums each pixel's local mean colour
(:func:`~graphcloth.segment.regions.local_colours`) over each fragment with
:func:`fragment_colours`, so that a joined group's mixture is its pixels' mean.
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError


def fragment_colours(fragments: np.ndarray, lab: np.ndarray, count: int) -> np.ndarray:
    """Each fragment's summed CIE Lab and pixel count.

    Parameters
    ----------
    fragments : (H, W) int >= 0, 0 = no fragment
    lab : (H, W, 3) float, CIE Lab
    count : int, labels 0 .. count - 1 are counted (count > fragments.max())

    Returns
    -------
    (count, 4) float64: summed L, a, b, then the pixel count
    """
    flat = np.asarray(fragments).ravel()
    lab = np.asarray(lab, dtype=np.float64).reshape(-1, 3)
    if len(lab) != len(flat):
        raise ArgumentValueError(f"lab has {len(lab)} pixels for {len(flat)} fragment pixels")
    columns = [np.bincount(flat, weights=lab[:, k], minlength=count) for k in range(3)]
    columns.append(np.bincount(flat, minlength=count).astype(np.float64))
    return np.stack(columns, axis=1)
