"""One capture's items classified against another capture's views."""

import numpy as np
import pytest

from graphcloth.sorting.experiment import SilhouetteSet
from graphcloth.sorting.held_out import database_experiment, merged_database
from graphcloth.sorting.profile import item_medians, view_profiles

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


def test_captures_merge_into_one_database_with_their_items_apart(ellipse_silhouettes):
    first = ellipse_silhouettes(np.random.default_rng(0), items=3, zoom=1.0, **_SHAPES)
    second = ellipse_silhouettes(np.random.default_rng(2), items=3, zoom=1.5, **_SHAPES)
    merged = merged_database([first, second])
    assert len(merged.masks) == 48 and len(np.unique(merged.items)) == 12
    # each item's profile medians are its own capture's, not pooled with its namesake's
    medians = item_medians(view_profiles(merged.masks, merged.pixel_sizes), merged.items)
    apart = [item_medians(view_profiles(s.masks, s.pixel_sizes), s.items) for s in (first, second)]
    np.testing.assert_allclose(medians, np.concatenate(apart))
    queries = ellipse_silhouettes(np.random.default_rng(1), items=2, zoom=2.0, **_SHAPES)
    result = database_experiment(queries, merged, profile=True)
    assert {r.protocol for r in result.rows} == {"against another capture's 12 items"}
    assert merged_database([first]) is first
    unsized = SilhouetteSet(
        second.masks, second.greys, second.categories, second.items, 0.0, pixel_sizes=None
    )
    with pytest.raises(ValueError, match="pixel sizes"):
        merged_database([first, unsized])
    with pytest.raises(ValueError, match="at least one"):
        merged_database([])


def test_the_command_takes_several_databases_as_one(ellipse_silhouettes, tmp_path, capsys):
    import json

    from graphcloth.cli import main

    paths = []
    for k, zoom in enumerate((1.0, 1.5, 2.0)):
        path = tmp_path / f"seed{k}.npz"
        ellipse_silhouettes(np.random.default_rng(k), items=2, zoom=zoom, **_SHAPES).save(path)
        paths.append(str(path))
    out = tmp_path / "out"
    argv = ["experiment", "sorting", "--silhouettes", paths[0], "--out", str(out), "--database"]
    assert main([*argv, *paths[1:]]) == 0
    result = json.loads((out / "result.json").read_text())
    assert result["database"] == paths[1:]
    assert {row["protocol"] for row in result["rows"]} == {"against another capture's 8 items"}
    capsys.readouterr()
