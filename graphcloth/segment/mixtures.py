"""Each fragment's summed colour, for the mixture joins of a patterned fabric's pieces and the
piece test of the look joins.

:func:`~graphcloth.segment.regions.vote_areas` sums each pixel's local mean colour
(:func:`~graphcloth.segment.regions.local_colours`) over each fragment with
:func:`fragment_colours`, so that a joined group's mixture is its pixels' mean; with
``fragment_piece_px`` it sums each fragment's own colour moments (:func:`colour_moments`), and
:func:`piece_mismatch` keeps a small piece of another colour out of a plain item's area.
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


#: least pixels of the larger group for the piece test of :func:`piece_mismatch` (input pixels;
#: a plain item's body: on the tuning scenes' 320-px crops an item shows 2000-10000 px)
PIECE_PARTNER_PX = 2000
#: most colour spread of that group (the RMS CIE76 distance of its pixels from their mean) for
#: it to count as single-coloured: a plain item's shading, not a pattern's two colours
PIECE_SPREAD = 5.0


def colour_moments(fragments: np.ndarray, lab: np.ndarray, count: int) -> np.ndarray:
    """Each fragment's summed CIE Lab, pixel count and summed squared Lab norm.

    Parameters
    ----------
    fragments : (H, W) int >= 0, 0 = no fragment
    lab : (H, W, 3) float, CIE Lab
    count : int, labels 0 .. count - 1 are counted (count > fragments.max())

    Returns
    -------
    (count, 5) float64: summed L, a, b, the pixel count, then the summed L² + a² + b²
    (sums, so that a joined group's moments are its fragments' sums)
    """
    sums = fragment_colours(fragments, lab, count)
    lab = np.asarray(lab, dtype=np.float64).reshape(-1, 3)
    squares = np.bincount(
        np.asarray(fragments).ravel(), weights=(lab**2).sum(axis=1), minlength=count
    )
    return np.concatenate([sums, squares[:, None]], axis=1)


def piece_mismatch(
    first: np.ndarray, second: np.ndarray, *, piece_px: float, delta_e: float
) -> bool:
    """Whether a small piece and a large single-coloured group differ in colour.

    True where one group has fewer than ``piece_px`` pixels, the other at least
    :data:`PIECE_PARTNER_PX` with a colour spread under :data:`PIECE_SPREAD`, and their mean
    colours lie more than ``delta_e`` apart (CIE76). A piece smaller than a few 16-px patches
    has the mean embedding of the patches it shares with its neighbours, so its cosine to a
    large neighbour says little about its own look; its colour still does.

    Parameters
    ----------
    first, second : (5,) float, :func:`colour_moments` rows of the two groups
    piece_px : float > 0, pixels
    delta_e : float > 0, CIE76
    """
    small, large = (first, second) if first[3] <= second[3] else (second, first)
    if small[3] >= piece_px or large[3] < PIECE_PARTNER_PX or small[3] == 0:
        return False
    mean_small, mean_large = small[:3] / small[3], large[:3] / large[3]
    spread = np.sqrt(max(large[4] / large[3] - float(mean_large @ mean_large), 0.0))
    return spread < PIECE_SPREAD and float(np.linalg.norm(mean_small - mean_large)) > delta_e
