"""The *rescaled* all-views rule: summed, then re-decided between the two nearest categories
with the features rescaled over those two categories alone.

Why: each feature is divided by its 95th percentile over the database pairs (the study's robust
maximum). Over a database of six categories that percentile is set by pairs of very different
sizes (trousers against socks: thousands of pixels of area, tens of pixels of Hausdorff
distance), so between two small categories (socks and underwear, about 60 px tall at the
study's framing) every scaled feature is a few hundredths and the item's views tie. The rule
ranks the categories by the summed rule (:func:`graphcloth.sorting.features.classify_items`),
keeps the ``candidates`` nearest, rescales every feature by its percentile over the database
views of those categories only, and decides between them by the summed rule again. The
features and the combinations' weights are the study's; only the scale is local (and, with
``pair_weights``, the weights of one named pair's decision).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from graphcloth.sorting.features import combined_distance, feature_scale
from robots.checks import ArgumentValueError

__all__ = ["rescaled_items"]


def _per_category(distance: np.ndarray, labels: np.ndarray, categories: np.ndarray) -> np.ndarray:
    """(Nq, C): each query view's distance to the nearest database view of each category."""
    return np.stack([distance[:, labels == c].min(axis=1) for c in categories], axis=1)


def rescaled_items(
    features: np.ndarray,
    database_features: np.ndarray,
    labels: Sequence[str],
    groups: Sequence[object],
    weights: Sequence[float],
    *,
    exclude: np.ndarray | None = None,
    candidates: int = 2,
    percentile: float = 95.0,
    pair_weights: Mapping[frozenset[str], Sequence[float]] | None = None,
) -> np.ndarray:
    """One category per query item by the rescaled rule.

    Parameters
    ----------
    features : np.ndarray, shape (Nq, Nd, F)
        Raw features between every query view and every database view
        (:func:`graphcloth.sorting.features.pairwise_features`).
    database_features : np.ndarray, shape (Nd, Nd, F)
        Raw features of the database against itself (its scales are taken there).
    labels : sequence of str, length Nd
        Database categories.
    groups : sequence, length Nq
        Item of each query view; items in order of first appearance.
    weights : sequence of float, length F
        A combination's weights (:data:`graphcloth.sorting.features.COMBINATIONS`).
    exclude : np.ndarray of bool, shape (Nq, Nd), optional
        Pairs that may not be compared (the query's own item); the database views excluded
        for any of an item's views are left out of its local scales too.
    candidates : int
        Categories kept from the first, global ranking (>= 2, at most the category count).
    percentile : float in (0, 100]
        The robust maximum's percentile (the study: 95).
    pair_weights : mapping, optional
        ``{frozenset({a, b}): weights}``: where an item's kept candidates are exactly ``a``
        and ``b``, its second, local decision weighs the features by these (length F) in
        place of ``weights`` (the first ranking always uses ``weights``), so that a pair is
        decided by the measures that tell it apart without moving the other categories'
        decisions (:data:`graphcloth.sorting.profile.PAIR_WEIGHTS`).

    Returns
    -------
    np.ndarray of object (str), shape (items,)

    Raises
    ------
    ValueError
        On mismatched shapes, a candidate count out of range, pair weights for other than
        two categories or of another length than ``weights``, or, among an item's
        candidates, fewer than two database views left (no pair to take a scale from) or a
        candidate with none.
    """
    f = np.asarray(features, dtype=np.float64)
    db = np.asarray(database_features, dtype=np.float64)
    labels = np.asarray(labels, dtype=object)
    groups = np.asarray(groups, dtype=object).astype(str)
    if f.ndim != 3 or db.shape != (f.shape[1], f.shape[1], f.shape[2]):
        raise ArgumentValueError(
            f"features must be (Nq, Nd, F) and database features (Nd, Nd, F), got {f.shape} "
            f"and {db.shape}"
        )
    if labels.shape != (f.shape[1],) or groups.shape != (f.shape[0],):
        raise ArgumentValueError(
            f"need {f.shape[1]} labels and {f.shape[0]} groups, got {labels.shape} and "
            f"{groups.shape}"
        )
    pairs = {} if pair_weights is None else dict(pair_weights)
    for pair, local_weights in pairs.items():
        if len(pair) != 2 or len(local_weights) != len(weights):
            raise ArgumentValueError(
                f"pair weights need two categories and {len(weights)} weights, got "
                f"{sorted(pair)} and {len(local_weights)}"
            )
    categories = np.array(sorted(set(labels.tolist())), dtype=object)
    if not 2 <= candidates <= len(categories):
        raise ArgumentValueError(
            f"candidates must be in 2..{len(categories)} (the categories), got {candidates}"
        )
    blocked = np.zeros(f.shape[:2], dtype=bool) if exclude is None else np.asarray(exclude, bool)
    if blocked.shape != f.shape[:2]:
        raise ArgumentValueError(f"exclude must have shape {f.shape[:2]}, got {blocked.shape}")
    distance = combined_distance(f, feature_scale(db, percentile=percentile), weights)
    distance[blocked] = np.inf
    per_category = _per_category(distance, labels, categories)
    _, first, inverse = np.unique(groups, return_index=True, return_inverse=True)
    out = []
    for g in np.argsort(first):
        rows = np.flatnonzero(inverse == g)
        ranked = np.argsort(per_category[rows].sum(axis=0), kind="stable")
        kept = categories[ranked[:candidates]]
        local = np.flatnonzero(np.isin(labels, kept) & ~blocked[rows].any(axis=0))
        present = set(labels[local].tolist())
        if len(local) < 2 or len(present) < len(kept):
            raise ArgumentValueError(
                f"item {groups[rows[0]]!r} has {len(local)} database view(s) of "
                f"{sorted(present)} among its candidates {list(kept)}; a local scale needs two "
                "views and every candidate"
            )
        scale = feature_scale(db[np.ix_(local, local)], percentile=percentile)
        local_weights = pairs.get(frozenset(kept.tolist()), weights)
        near = _per_category(
            combined_distance(f[np.ix_(rows, local)], scale, local_weights), labels[local], kept
        )
        out.append(kept[int(np.argmin(near.sum(axis=0)))])
    return np.array(out, dtype=object)
