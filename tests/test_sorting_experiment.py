import json

import numpy as np
import pytest

from graphcloth.cli import main
from graphcloth.sorting.experiment import SilhouetteSet, SortingSize, sorting_experiment

# two categories far apart in shape (tall vs. round), 3 items x 4 views, jittered by 1 px
_SET = {
    "shapes": {"tall": (20.0, 6.0), "round": (14.0, 14.0)},
    "items": 3,
    "size": 48,
    "jitter": 1.0,
}


def test_separable_categories_are_sorted_by_every_protocol(tmp_path, ellipse_silhouettes):
    silhouettes = ellipse_silhouettes(np.random.default_rng(0), **_SET)
    result = sorting_experiment(silhouettes, train_items=2)
    assert result.views == 24 and result.items == 6
    protocols = list(dict.fromkeys(r.protocol for r in result.rows))
    assert len(protocols) == 5 and len(result.rows) == 5 * 8
    for row in result.rows:
        if row.combination in ("Area", "Binary edges", "Combo A"):
            assert row.single_view == 100.0, row
    best = result.best("leave-one-item-out", "all_views")
    assert best.all_views == 100.0
    assert result.best("leave-one-item-out", "all_views_rescaled").all_views_rescaled == 100.0
    # every split of 2 of the 3 items: 3 splits, the mean between the worst and the best
    mean, worst = protocols[3:]
    assert mean == "every train-test split (mean of 3)" and worst.startswith("every")
    rows = {(r.protocol, r.combination): r for r in result.rows}
    for name in ("Area", "Eccentricity", "Canny edges", "Combo D"):
        m, w, first = rows[mean, name], rows[worst, name], rows[protocols[2], name]
        assert w.single_view <= m.single_view and w.all_views_vote <= m.all_views_vote
        # the fixed train-test split (items 0 and 1) is one of the three
        assert w.all_views_summed <= first.all_views_summed
        assert w.all_views_rescaled <= first.all_views_rescaled
    # item confusions: 6 items leave-one-item-out, 2 per split x 3 splits; the separable
    # categories' items all on the diagonal by the rescaled rule, as its accuracy says
    assert result.categories == ("round", "tall")
    counts = {p: int(m["Combo D, summed"].sum()) for p, m in result.confusions.items()}
    assert list(counts.values()) == [6, 2, 6]
    for protocol, matrices in result.confusions.items():
        rescaled = rows[protocol.replace("3 together", "mean of 3"), "Combo B"].all_views_rescaled
        matrix = matrices["Combo B, rescaled"]
        assert 100.0 * np.trace(matrix) / matrix.sum() == pytest.approx(rescaled)
    path = tmp_path / "s.npz"
    silhouettes.save(path)
    loaded = SilhouetteSet.load(path)
    np.testing.assert_array_equal(loaded.masks, silhouettes.masks)
    assert list(loaded.items) == list(silhouettes.items)


def test_cli_reuses_saved_silhouettes(tmp_path, ellipse_silhouettes):
    ellipse_silhouettes(np.random.default_rng(1), **_SET).save(tmp_path / "s.npz")
    out = tmp_path / "out"
    code = main(
        [
            "experiment",
            "sorting",
            "--quick",
            "--silhouettes",
            str(tmp_path / "s.npz"),
            "--out",
            str(out),
        ]
    )
    assert code == 0
    result = json.loads((out / "result.json").read_text())
    assert result["views"] == 24 and len(result["rows"]) == 40
    assert {"all_views_rescaled", "all_views_vote"} <= set(result["rows"][-1])
    assert result["confusions"]["categories"] == ["round", "tall"]
    assert "62.83" in (out / "sorting.md").read_text()


def test_sizes_and_too_few_items_raise(ellipse_silhouettes):
    with pytest.raises(ValueError, match="train_items"):
        SortingSize(items_per_category=3, grasps=2, train_items=3)
    with pytest.raises(ValueError, match="beyond"):
        sorting_experiment(ellipse_silhouettes(np.random.default_rng(0), **_SET), train_items=3)


def test_mvgrl_embeddings_add_a_fifth_feature(ellipse_silhouettes):
    import torch

    from graphcloth.sorting.embedding import contour_embeddings

    torch.set_num_threads(1)
    silhouettes = ellipse_silhouettes(np.random.default_rng(2), **_SET)
    embeddings = contour_embeddings(silhouettes.masks, epochs=2, hidden=16, rng=0)
    assert embeddings.shape == (24, 16) and np.all(np.isfinite(embeddings))
    result = sorting_experiment(silhouettes, train_items=2, embeddings=embeddings)
    names = {r.combination for r in result.rows}
    assert {"MVGRL", "Combo B + MVGRL", "Combo B"} <= names
    with pytest.raises(ValueError, match="embeddings"):
        sorting_experiment(silhouettes, train_items=2, embeddings=embeddings[:3])
