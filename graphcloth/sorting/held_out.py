"""A held-out protocol beside the study's: one capture's items against another's views."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from graphcloth.sorting.experiment import (
    SilhouetteSet,
    SortingResult,
    SortingRow,
    _accuracies,
)
from graphcloth.sorting.extra import with_extra_features
from graphcloth.sorting.features import COMBINATIONS, pairwise_features
from graphcloth.sorting.profile import PROFILE_COMBINATIONS, profile_features, view_profiles
from robots.checks import ArgumentValueError

__all__ = ["database_experiment", "merged_database"]


def merged_database(sets: Sequence[SilhouetteSet]) -> SilhouetteSet:
    """Several captures as one database, each item kept apart.

    Why: a sorting line's database grows with every capture it has labelled, and more items
    per category is one way past the socks / underwear and shorts / top mistakes. Item names
    repeat between captures (``"socks/0"`` in each), and the hanging profile takes each item's
    medians over the views that share its name, so every name is prefixed with its set's
    index (``"1:socks/0"``).

    Parameters
    ----------
    sets : sequence of SilhouetteSet
        At least one; all with pixel sizes or all without, of one image size.

    Returns
    -------
    SilhouetteSet
        The views in the order given; ``seconds_per_item`` the mean of the sets', weighted by
        their items.

    Raises
    ------
    ValueError
        If no set is given, the image sizes differ, or only some sets have pixel sizes.
    """
    sets = list(sets)
    if not sets:
        raise ArgumentValueError("merged_database needs at least one set of silhouettes")
    if len(sets) == 1:
        return sets[0]
    if len({s.masks.shape[1:] for s in sets}) != 1:
        raise ArgumentValueError(
            f"the sets' images differ in size: {sorted({s.masks.shape[1:] for s in sets})}"
        )
    if len({s.pixel_sizes is None for s in sets}) != 1:
        raise ArgumentValueError("the sets must all have pixel sizes or none")
    counts = [len(np.unique(s.items)) for s in sets]
    return SilhouetteSet(
        masks=np.concatenate([s.masks for s in sets]),
        greys=np.concatenate([s.greys for s in sets]),
        categories=np.concatenate([s.categories.astype(str) for s in sets]),
        items=np.concatenate(
            [np.char.add(f"{k}:", s.items.astype(str)) for k, s in enumerate(sets)]
        ),
        seconds_per_item=float(np.average([s.seconds_per_item for s in sets], weights=counts)),
        speeds=_joined([s.speeds for s in sets]),
        pixel_sizes=_joined([s.pixel_sizes for s in sets]),
    )


def _joined(arrays: list[np.ndarray | None]) -> np.ndarray | None:
    """The arrays end to end; None if any is None."""
    return None if any(a is None for a in arrays) else np.concatenate(arrays)


def database_experiment(
    queries: SilhouetteSet, database: SilhouetteSet, *, profile: bool = False
) -> SortingResult:
    """Every item of ``queries`` classified against every view of ``database``.

    A held-out protocol beside the study's: the database is another capture (a tuning seed's
    items, all of them), the queries items never seen while choosing a rule. One protocol,
    ``"against another capture's N items"``, every combination and rule; with ``profile``
    also the hanging profile's (:mod:`graphcloth.sorting.profile`).

    Raises
    ------
    ValueError
        If only one of the two sets has pixel sizes, or a query category is not in the
        database.
    """
    if (queries.pixel_sizes is None) != (database.pixel_sizes is None):
        raise ArgumentValueError(
            "the queries and the database must both have pixel sizes or neither"
        )
    missing = set(queries.categories.tolist()) - set(database.categories.tolist())
    if missing:
        raise ArgumentValueError(f"query categories {sorted(missing)} are not in the database")
    start = time.perf_counter()
    stored = database.descriptors()
    database_features = pairwise_features(stored, stored)
    features = pairwise_features(queries.descriptors(), stored)
    combinations: dict[str, tuple[float, ...]] = dict(COMBINATIONS)
    if profile:
        query_views = view_profiles(queries.masks, queries.pixel_sizes)
        stored_views = view_profiles(database.masks, database.pixel_sizes)
        features, combinations = with_extra_features(
            features, combinations,
            profile_features(query_views, queries.items, stored_views, database.items),
            PROFILE_COMBINATIONS,
        )  # fmt: skip
        database_features = np.concatenate(
            [
                database_features,
                profile_features(stored_views, database.items, stored_views, database.items),
            ],
            axis=-1,
        )
    protocol = f"against another capture's {len(np.unique(database.items))} items"
    measured = _accuracies(
        combinations,
        features,
        database_features,
        database.categories,
        queries.categories,
        queries.items,
        None,
        all_views=True,
    )
    rows = [SortingRow(protocol, name, *values) for name, values in measured.accuracies.items()]
    return SortingResult(
        rows=rows,
        views=len(queries.categories),
        items=len(np.unique(queries.items)),
        feature_seconds=time.perf_counter() - start,
        categories=tuple(np.unique(database.categories.astype(str)).tolist()),
        confusions={protocol: measured.confusions},
    )
