"""The colour mixture of a patterned fabric around each fragment, for joins of its pieces.

A checked or striped fabric is cut at its colour edges into fragments of its two (or more)
colours; two pieces of it that are not neighbours (one on either side of a fold's depth
step) share no boundary the embeddings could join across, but both see the same colours.
:func:`~graphcloth.segment.regions.local_colours` measures that mixture over a fixed square
(13 px), shorter than the fabrics' periods (10-30 px on the rendered piles): a check larger
than the square sees only its own colour. :func:`pair_mixtures` measures it over each
fragment's own period instead: the mean of the fragment's colour and of the colours across its
edges (its flat neighbours', weighted by the boundary they share), which is, for a check of
either colour, the same pair of the fabric's colours, whatever the check's size. Between two
flat neighbours that mixture is no test (each is half of the other's): it compares pieces a
depth step parts, and :func:`colour_pairs` tests flat neighbours with the pair itself left
out, each fragment's colour against what the other sees across its other edges. On the tuning
scenes the two together covered checked items 36.0 % against the window's 32.3 % (README,
segmentation).
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError, check_number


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


def pair_mixtures(
    colours: np.ndarray,
    pairs: np.ndarray,
    counts: np.ndarray,
    step_share: np.ndarray,
    candidates: np.ndarray,
) -> np.ndarray:
    """Per fragment, its pixel count times the mean of its own and its neighbours' colours.

    A fragment's mixture is ``(own + across) / 2``: ``own`` its mean colour, ``across`` the mean
    colour of its candidate neighbours, each weighted by the length of the boundary they share
    off depth steps (``counts * (1 - step_share)``); a fragment without such a neighbour has
    its own colour. Scaled by the fragment's pixel count, so that a group's mixture is the
    sum over its fragments divided by its pixel count (what
    :func:`~graphcloth.segment.joining.join_fragments` takes as ``mixtures``).

    Parameters
    ----------
    colours : (F + 1, 4) float, from :func:`fragment_colours`
    pairs, counts, step_share : from :func:`~graphcloth.segment.joining.fragment_pairs`
    candidates : (F + 1,) bool, the fragments that count as neighbours (cloth)

    Returns
    -------
    (F + 1, 3) float64, CIE Lab times pixel count (0 for empty labels)
    """
    colours, pairs, counts, step_share, candidates = _checked_neighbours(
        colours, pairs, counts, step_share, candidates
    )
    check_number(float(step_share.min(initial=0.0)), "step_share", minimum=0.0)
    pixels = colours[:, 3]
    own = colours[:, :3] / np.maximum(pixels, 1.0)[:, None]
    both = candidates[pairs[:, 0]] & candidates[pairs[:, 1]]
    a, b = pairs[both, 0], pairs[both, 1]
    weight = counts[both] * (1.0 - step_share[both])
    across = np.zeros_like(own)
    total = np.zeros(len(own))
    for this, other in ((a, b), (b, a)):
        np.add.at(across, this, own[other] * weight[:, None])
        np.add.at(total, this, weight)
    alone = total <= 0
    across = np.where(alone[:, None], own, across / np.maximum(total, 1e-12)[:, None])
    return 0.5 * (own + across) * pixels[:, None]


def colour_pairs(
    colours: np.ndarray,
    pairs: np.ndarray,
    counts: np.ndarray,
    step_share: np.ndarray,
    candidates: np.ndarray,
    *,
    delta_e: float,
) -> np.ndarray:
    """Which neighbouring fragments are the two colours of one pattern, each as the other sees it.

    Fragments ``a`` and ``b`` pass where ``b``'s colour is within ``delta_e`` (CIE76) of the
    colour ``a`` sees across its *other* edges (its candidate neighbours but ``b``, weighted
    by the boundary they share off depth steps), and ``a``'s colour of what ``b`` sees across
    its other edges: on a checked or striped fabric a check of one colour is ringed by checks
    of the other. Leaving the pair itself out is what makes it a test: two fragments that
    only touch each other (a plain item's piece beside a stripe) see nothing else and do not
    pass, where every mixture over their neighbours would count each as half the other.

    Parameters
    ----------
    colours : (F + 1, 4) float, from :func:`fragment_colours`
    pairs, counts, step_share : from :func:`~graphcloth.segment.joining.fragment_pairs`
    candidates : (F + 1,) bool, the fragments that count as neighbours (cloth)
    delta_e : float > 0, CIE76

    Returns
    -------
    (P,) bool, per pair of ``pairs``
    """
    check_number(delta_e, "delta_e", minimum=0.0, low_open=True)
    colours, pairs, counts, step_share, candidates = _checked_neighbours(
        colours, pairs, counts, step_share, candidates
    )
    own = colours[:, :3] / np.maximum(colours[:, 3], 1.0)[:, None]
    a, b = pairs[:, 0], pairs[:, 1]
    weight = np.where(candidates[a] & candidates[b], counts * (1.0 - step_share), 0.0)
    seen = np.zeros_like(own)
    total = np.zeros(len(own))
    for this, other in ((a, b), (b, a)):
        np.add.at(seen, this, own[other] * weight[:, None])
        np.add.at(total, this, weight)

    def fits(this: np.ndarray, other: np.ndarray) -> np.ndarray:
        rest = total[this] - weight
        beyond = (seen[this] - own[other] * weight[:, None]) / np.maximum(rest, 1e-12)[:, None]
        return (rest > 1e-9) & (np.linalg.norm(beyond - own[other], axis=1) <= delta_e)

    return (weight > 0) & fits(a, b) & fits(b, a)


def _checked_neighbours(
    colours: np.ndarray,
    pairs: np.ndarray,
    counts: np.ndarray,
    step_share: np.ndarray,
    candidates: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The fragments' colours and neighbour pairs as arrays, their shapes checked against
    each other (the inputs of :func:`pair_mixtures` and :func:`colour_pairs`)."""
    colours = np.asarray(colours, dtype=np.float64)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    counts, step_share = np.asarray(counts, dtype=np.float64), np.asarray(step_share, dtype=float)
    candidates = np.asarray(candidates, dtype=bool)
    if colours.ndim != 2 or colours.shape[1] != 4 or len(candidates) != len(colours):
        raise ArgumentValueError(
            f"colours {colours.shape} must be (F + 1, 4) for {len(candidates)} candidate flags"
        )
    if not len(pairs) == len(counts) == len(step_share):
        raise ArgumentValueError(
            f"{len(pairs)} pairs, {len(counts)} counts and {len(step_share)} step shares"
        )
    return colours, pairs, counts, step_share, candidates
