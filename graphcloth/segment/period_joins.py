"""A striped or checked item's own areas joined by the colour pair their boundaries repeat.

A striped fabric falls into one fragment per stripe
(:func:`~graphcloth.segment.regions.cloth_fragments`), and the look joins
(:func:`~graphcloth.segment.joining.join_fragments`) make only some of an item's stripes one
area: on the tuning scenes of the eighteenth pass a striped item kept 42.6 % of its pixels in
a median of 8 other areas of its own, and only 43 % of the striped items reach the edge
density at which the texture joins are tried. Where the look joins did put two stripes of an
item together, the group's own internal boundary is the fabric's colour pair (stripe A beside
stripe B); the next stripe across the group's outline shows the same pair.
:func:`period_joins` grows such a group by every neighbour whose boundary with it is that
pair, round after round, across flat boundaries only.

The twelfth pass's colour pairs compared each of two fragments with what the *other* saw
across its other edges, so two pieces of two items that saw little else could pass, and
held-out mFDR rose on every set; here the pair must already lie *inside* one of the two
groups, made by the look joins, and a group with no pair of its own never starts a join.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from robots.checks import ArgumentValueError, check_integer, check_number


def _merged(group: np.ndarray, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """``group`` with the groups of each (first, second) pair made one, transitively: each
    joined set takes its smallest label."""
    n = len(group)
    graph = coo_matrix((np.ones(len(first)), (first, second)), shape=(n, n))
    _, component = connected_components(graph, directed=False)
    smallest = np.full(n, n, dtype=np.int64)
    np.minimum.at(smallest, component, np.arange(n))
    return smallest[component][group]


def period_joins(
    group: np.ndarray,
    pairs: np.ndarray,
    step_share: np.ndarray,
    counts: np.ndarray,
    colours: np.ndarray,
    candidates: np.ndarray,
    *,
    delta_e: float,
    contrast_delta_e: float,
    max_step_share: float,
    min_share: float = 0.5,
    max_rounds: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """Grow each patterned group by the neighbours its own colour pair lies across.

    A group's *internal pairs* are the neighbouring pairs of its own fragments across a flat
    boundary whose mean colours differ by at least ``contrast_delta_e`` (two stripes the look
    joins already made one area). A neighbouring group joins it where their whole boundary is
    flat (at most ``max_step_share`` at a depth step) and at least ``min_share`` of it (pixel
    pairs) lies between fragments whose two mean colours are, in one order or the other, each
    within ``delta_e`` of one internal pair's two colours of either group. The joined groups'
    pairs are then internal too, and the test runs again, at most ``max_rounds`` times (one
    stripe after another). A group with no internal pair is only ever joined, never grows by
    itself: an item beside a patterned one, or two items that touch only each other, have no
    pair of their own to repeat.

    Parameters
    ----------
    group : (F + 1,) int, each fragment's group (:func:`~graphcloth.segment.joining.join_fragments`)
    pairs, step_share, counts : from :func:`~graphcloth.segment.joining.fragment_pairs`
    colours : (F + 1, 4) float, :func:`~graphcloth.segment.mixtures.fragment_colours` (summed
        CIE Lab, pixel count)
    candidates : (F + 1,) bool, the fragments that are areas (cloth)
    delta_e : float > 0, CIE76, how near each colour of the pair must be
    contrast_delta_e : float >= 0, CIE76, least colour difference of an internal pair
    max_step_share : float in [0, 1], most share of a boundary at a depth step
    min_share : float in (0, 1], share of the boundary between the two groups
    max_rounds : int >= 1

    Returns
    -------
    group : (F + 1,) int64, each fragment's group after the joins (the smallest group label
        of those joined)
    joined : (F + 1,) bool, at each returned group label that was made by such a join
    """
    check_number(delta_e, "delta_e", minimum=0.0, low_open=True)
    check_number(contrast_delta_e, "contrast_delta_e", minimum=0.0)
    check_number(max_step_share, "max_step_share", minimum=0.0, maximum=1.0)
    check_number(min_share, "min_share", minimum=0.0, maximum=1.0, low_open=True)
    check_integer(max_rounds, "max_rounds", minimum=1)
    group = np.array(group, dtype=np.int64)
    pairs, step_share = np.asarray(pairs, dtype=np.int64), np.asarray(step_share, dtype=float)
    counts, colours = np.asarray(counts, dtype=float), np.asarray(colours, dtype=float)
    candidates = np.asarray(candidates, dtype=bool)
    n = len(group)
    if colours.shape != (n, 4) or len(candidates) != n:
        raise ArgumentValueError(
            f"{n} groups, colours {colours.shape} and {len(candidates)} candidate flags "
            "do not agree"
        )
    if pairs.ndim != 2 or pairs.shape[1] != 2 or not len(step_share) == len(counts) == len(pairs):
        raise ArgumentValueError(
            f"pairs {pairs.shape}, {len(step_share)} step shares and {len(counts)} counts "
            "do not agree"
        )
    start = group.copy()
    if not len(pairs):
        return group, np.zeros(n, dtype=bool)
    usable = candidates[pairs[:, 0]] & candidates[pairs[:, 1]]
    a, b = pairs[usable, 0], pairs[usable, 1]
    share, count = step_share[usable], counts[usable]
    mean = colours[:, :3] / np.maximum(colours[:, 3:4], 1.0)
    flat = share <= max_step_share
    contrast = np.linalg.norm(mean[a] - mean[b], axis=1) >= contrast_delta_e
    # each fragment pair's colours both ways round: (colour of a, colour of b) and swapped
    forward = np.concatenate([mean[a], mean[b]], axis=1)
    for _ in range(max_rounds):
        ga, gb = group[a], group[b]
        inside = (ga == gb) & flat & contrast
        across = np.flatnonzero(ga != gb)
        if not inside.any() or not len(across):
            break
        # a fragment pair across two groups repeats a pair where it is near an internal pair
        # of either group, in either order
        repeated = np.zeros(len(across), dtype=bool)
        owners = ga[inside]
        for g in np.unique(owners):
            own = forward[inside][owners == g]
            rows = np.flatnonzero((ga[across] == g) | (gb[across] == g))
            if not len(rows):
                continue
            pair = forward[across[rows]]
            straight = (np.linalg.norm(pair[:, None, :3] - own[None, :, :3], axis=2) <= delta_e) & (
                np.linalg.norm(pair[:, None, 3:] - own[None, :, 3:], axis=2) <= delta_e
            )
            turned = (np.linalg.norm(pair[:, None, :3] - own[None, :, 3:], axis=2) <= delta_e) & (
                np.linalg.norm(pair[:, None, 3:] - own[None, :, :3], axis=2) <= delta_e
            )
            repeated[rows] |= (straight | turned).any(axis=1)
        low = np.minimum(ga[across], gb[across])
        high = np.maximum(ga[across], gb[across])
        keys, where = np.unique(low * n + high, return_inverse=True)
        total = np.bincount(where, weights=count[across])
        stepped = np.bincount(where, weights=(share * count)[across])
        matched = np.bincount(where, weights=count[across] * repeated)
        level = stepped <= max_step_share * total
        joins = keys[level & (matched >= min_share * total) & (matched > 0)]
        if not len(joins):
            break
        group = _merged(group, joins // n, joins % n)
    joined = np.zeros(n, dtype=bool)
    joined[np.unique(group[group != start])] = True
    return group, joined
