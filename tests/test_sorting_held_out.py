"""One capture's items classified against another capture's views."""

import numpy as np
import pytest

from graphcloth.sorting.experiment import SilhouetteSet
from graphcloth.sorting.held_out import database_experiment


def _ellipse(size: int, a: float, b: float) -> np.ndarray:
    r, c = np.mgrid[:size, :size]
    return ((r - size / 2) / a) ** 2 + ((c - size / 2) / b) ** 2 <= 1.0


def _set(rng: np.random.Generator, items: int, zoom: float) -> SilhouetteSet:
    """Tall and round items, 4 views each, photographed at ``zoom`` (pixels 4 mm / zoom)."""
    masks, cats, names = [], [], []
    for category, (a, b) in {"tall": (12.0, 4.0), "round": (8.0, 8.0)}.items():
        for k in range(items):
            for _ in range(4):
                a_, b_ = (zoom * (v + rng.uniform(-0.5, 0.5)) for v in (a, b))
                masks.append(_ellipse(64, a_, b_))
                cats.append(category)
                names.append(f"{category}/{k}")
    masks = np.stack(masks)
    return SilhouetteSet(
        masks=masks,
        greys=masks.astype(np.uint8) * 200,
        categories=np.array(cats),
        items=np.array(names),
        seconds_per_item=0.0,
        pixel_sizes=np.full(len(masks), 0.004 / zoom),
    )


def test_held_out_items_are_sorted_against_another_capture():
    database = _set(np.random.default_rng(0), items=3, zoom=1.0)
    # the queries seen at twice the zoom: metric features still match them up
    queries = _set(np.random.default_rng(1), items=2, zoom=2.0)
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
