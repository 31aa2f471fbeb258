"""Classify one hanging item from its silhouettes against a labelled database."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graphcloth.sorting.features import (
    COMBINATIONS,
    ITEM_RULES,
    classify_items,
    combined_distance,
    describe_silhouette,
    feature_scale,
    nearest_neighbour,
    pairwise_features,
)
from graphcloth.sorting.profile import (
    PAIR_WEIGHTS,
    PROFILE_COMBINATIONS,
    profile_features,
    view_profiles,
)
from graphcloth.sorting.rescaled import rescaled_items
from robots.checks import ArgumentValueError, check_choice

#: Every combination an item can be classified by: the study's and the hanging profile's
#: (:data:`graphcloth.sorting.profile.PROFILE_COMBINATIONS`, the item's views' medians).
ITEM_COMBINATIONS: tuple[str, ...] = (*COMBINATIONS, *PROFILE_COMBINATIONS)

#: Every all-views rule an item can be classified by: :data:`ITEM_RULES` on the combined
#: distances, and ``"rescaled"`` (:func:`graphcloth.sorting.rescaled.rescaled_items`).
VIEW_RULES: tuple[str, ...] = (*ITEM_RULES, "rescaled")


@dataclass(frozen=True)
class ItemClassification:
    """An item's category from all its views, and each view's 1-NN.

    Attributes
    ----------
    predicted : str
        By ``rule`` over all views.
    view_predictions : list of str
        Each view's 1-NN category.
    combination, rule : str
    """

    predicted: str
    view_predictions: list[str]
    combination: str
    rule: str


def classify_views(
    masks: Sequence[np.ndarray],
    greys: Sequence[np.ndarray],
    database,
    *,
    combination: str = "Combo D",
    rule: str = "summed",
    pixel_size: float | None = None,
) -> ItemClassification:
    """One item's category from its views, 1-NN against ``database``.

    Parameters
    ----------
    masks, greys : sequences of (S, S) bool / uint8 arrays, same length >= 1
        The item's silhouettes and grey images (as :class:`robots.hanging.HangingView`).
    database : graphcloth.sorting.experiment.SilhouetteSet
        Labelled silhouettes of the same size; the features are scaled by their 95th
        percentiles over the database's own pairs.
    combination : str
        One of :data:`ITEM_COMBINATIONS`.
    rule : str
        One of :data:`VIEW_RULES`.
    pixel_size : float, optional
        Side of one pixel of the views, m, for a full-size item
        (:meth:`robots.silhouette_framing.SilhouetteFraming.pixel_size`); needed where the database
        holds pixel sizes, and then features are metric.

    Raises
    ------
    ValueError
        No view, views and greys of different counts, views of another size than the
        database's, an unknown combination or rule, or a database with pixel sizes and no
        ``pixel_size`` (or the other way round).
    """
    check_choice(combination, "combination", ITEM_COMBINATIONS)
    check_choice(rule, "rule", VIEW_RULES)
    if len(masks) == 0 or len(masks) != len(greys):
        raise ArgumentValueError(
            f"need one grey per silhouette and at least one, got {len(masks)} and {len(greys)}"
        )
    if np.asarray(masks[0]).shape != database.masks.shape[1:]:
        raise ArgumentValueError(
            f"views are {np.asarray(masks[0]).shape}, the database's {database.masks.shape[1:]}"
        )
    if (pixel_size is None) != (database.pixel_sizes is None):
        held = "without" if database.pixel_sizes is None else "with"
        raise ArgumentValueError(
            "the views and the database must both have pixel sizes or neither: got "
            f"pixel_size={pixel_size} and a database {held} them"
        )
    size = 1.0 if pixel_size is None else 1e3 * pixel_size  # mm, as SilhouetteSet.descriptors
    queries = [
        describe_silhouette(m, grey=g, pixel_size=size) for m, g in zip(masks, greys, strict=True)
    ]
    stored = database.descriptors()
    database_features = pairwise_features(stored, stored)
    features = pairwise_features(queries, stored)
    weights = COMBINATIONS.get(combination)
    if weights is None:
        # the item's medians against each database item's (all the item's views are here)
        weights = PROFILE_COMBINATIONS[combination]
        sizes = None if pixel_size is None else np.full(len(masks), pixel_size)
        query_profiles = view_profiles(np.asarray(masks, dtype=bool), sizes)
        stored_profiles = view_profiles(database.masks, database.pixel_sizes)
        groups_q = ["query"] * len(masks)
        features = np.concatenate(
            [features, profile_features(query_profiles, groups_q, stored_profiles, database.items)],
            axis=-1,
        )
        database_features = np.concatenate(
            [
                database_features,
                profile_features(stored_profiles, database.items, stored_profiles, database.items),
            ],
            axis=-1,
        )
    distance = combined_distance(features, feature_scale(database_features), weights)
    labels = np.asarray(database.categories, dtype=object)
    views = nearest_neighbour(distance, labels)
    groups = ["item"] * len(queries)
    if rule == "rescaled":
        predicted = rescaled_items(
            features, database_features, labels, groups, weights,
            pair_weights=PAIR_WEIGHTS.get(combination),
        )[0]  # fmt: skip
    else:
        predicted = classify_items(distance, labels, groups, rule=rule)[0]
    return ItemClassification(
        predicted=str(predicted),
        view_predictions=[str(p) for p in views.predicted],
        combination=combination,
        rule=rule,
    )
