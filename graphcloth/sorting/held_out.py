"""A held-out protocol beside the study's: one capture's items against another's views."""

from __future__ import annotations

import time

import numpy as np

from graphcloth.sorting.experiment import (
    SilhouetteSet,
    SortingResult,
    SortingRow,
    _accuracies,
)
from graphcloth.sorting.features import COMBINATIONS, pairwise_features
from robots.checks import ArgumentValueError

__all__ = ["database_experiment"]


def database_experiment(queries: SilhouetteSet, database: SilhouetteSet) -> SortingResult:
    """Every item of ``queries`` classified against every view of ``database``.

    A held-out protocol beside the study's: the database is another capture (a tuning seed's
    items, all of them), the queries items never seen while choosing a rule. One protocol,
    ``"against another capture's N items"``, every combination and rule.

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
    protocol = f"against another capture's {len(np.unique(database.items))} items"
    measured = _accuracies(
        dict(COMBINATIONS),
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
