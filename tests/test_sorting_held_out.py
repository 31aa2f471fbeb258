"""One capture's items classified against another capture's views."""

import numpy as np
import pytest

from graphcloth.sorting.experiment import SilhouetteSet
from graphcloth.sorting.held_out import database_experiment

# tall and round items, 4 views each (pixels 4 mm / zoom)
_SHAPES = {"shapes": {"tall": (12.0, 4.0), "round": (8.0, 8.0)}, "size": 64, "jitter": 0.5}


def test_held_out_items_are_sorted_against_another_capture(ellipse_silhouettes):
    database = ellipse_silhouettes(np.random.default_rng(0), items=3, zoom=1.0, **_SHAPES)
    # the queries seen at twice the zoom: metric features still match them up
    queries = ellipse_silhouettes(np.random.default_rng(1), items=2, zoom=2.0, **_SHAPES)
    result = database_experiment(queries, database)
    assert result.items == 4 and result.views == 16
    (protocol,) = {r.protocol for r in result.rows}
    assert protocol == "against another capture's 6 items"
    rows = {r.combination: r for r in result.rows}
    for name in ("Area", "Binary edges", "Combo A"):
        assert rows[name].single_view == 100.0 and rows[name].all_views_summed == 100.0
    matrix = result.confusions[protocol]["Combo D, summed"]
    assert matrix.sum() == 4
    unsized = SilhouetteSet(
        queries.masks, queries.greys, queries.categories, queries.items, 0.0, pixel_sizes=None
    )
    with pytest.raises(ValueError, match="pixel sizes"):
        database_experiment(unsized, database)
