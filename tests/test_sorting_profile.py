"""The hanging profile: median row width and lower fill, compared between items."""

import numpy as np
import pytest

from graphcloth.sorting.experiment import SilhouetteSet, sorting_experiment
from graphcloth.sorting.extra import with_extra_features
from graphcloth.sorting.held_out import database_experiment
from graphcloth.sorting.profile import (
    ITEM_PERCENTILES,
    PAIR_WEIGHTS,
    PROFILE_COMBINATIONS,
    PROFILE_NAMES,
    item_medians,
    profile_features,
    view_profile,
    view_profiles,
)


def _triangle(size: int, widening: bool) -> np.ndarray:
    """A triangle 40 rows tall whose width grows (or shrinks) by 1 px per row down."""
    mask = np.zeros((size, size), dtype=bool)
    for k in range(40):
        width = k + 1 if widening else 40 - k
        mask[10 + k, 30 - width // 2 : 30 - width // 2 + width] = True
    return mask


def test_a_rectangle_is_as_wide_as_it_is_and_legs_fill_the_bottom():
    mask = np.zeros((64, 64), dtype=bool)
    mask[5:45, 20:32] = True  # 12 px wide
    mask[10:15, 32:40] = True  # a flap 8 px further right on 5 of the 40 rows
    extent, width, fill, aspect, middle, inscribed = view_profile(mask, pixel_size=2.5)
    assert extent == pytest.approx(20 * 2.5) and width == pytest.approx(12 * 2.5)
    # the largest disc inside is about as wide as the rectangle: the 5-row flap is thinner,
    # its joint lets a disc of ~13.4 px (one 6.7 px from the corners it passes) in
    assert 12 * 2.5 <= inscribed <= 14 * 2.5
    # 40 rows over 20 columns, whatever the pixel size
    assert aspect == pytest.approx(2.0) and view_profile(mask, pixel_size=1.0)[3] == aspect
    # the flap is above the middle band (rows 21-36), which is as wide as the median row
    assert middle == pytest.approx(1.0) and view_profile(mask, pixel_size=1.0)[4] == middle
    # a rectangle's lower band holds about its share of rows, 0.3 (the flap is above it)
    assert 0.28 <= fill <= 0.33
    # the same area hanging widening down (legs) fills the bottom more than narrowing (a top)
    down, up = view_profile(_triangle(64, True)), view_profile(_triangle(64, False))
    assert down[2] > fill > up[2] and down[5] == pytest.approx(up[5])
    assert down[:2] == up[:2] and down[3] == up[3]
    # a steady widening or narrowing is as wide halfway down as in its median row
    assert down[4] == pytest.approx(1.0, abs=0.06) and up[4] == pytest.approx(1.0, abs=0.06)


def test_item_medians_and_features_compare_items_not_views():
    profiles = np.array(
        [
            [5, 1.0, 0.1, 2.0, 1.0, 10.0, 100.0, 1.0],
            [4, 3.0, 0.3, 3.0, 1.2, 30.0, 120.0, 1.2],
            [6, 2.0, 0.9, 2.5, 1.1, 20.0, 110.0, 1.1],
            [20, 10.0, 0.5, 1.0, 1.3, 40.0, 200.0, 1.3],
            [30, 12.0, 0.5, 2.0, 1.5, 60.0, 300.0, 1.5],
        ]
    )
    items = ["a/0", "a/0", "a/0", "b/0", "b/0"]
    medians = item_medians(profiles, items)
    np.testing.assert_allclose(medians[:3], [[5.0, 2.0, 0.3, 2.5, 1.1, 20.0, 110.0, 1.1]] * 3)
    np.testing.assert_allclose(medians[3:], [[25.0, 11.0, 0.5, 1.5, 1.4, 50.0, 250.0, 1.4]] * 2)
    # the inscribed width's item value is its 75th percentile: a's 25, b's 55; the planar
    # width's its 90th: a's 118, b's 290
    upper = item_medians(profiles, items, ITEM_PERCENTILES)
    np.testing.assert_allclose(upper[:, [0, 1, 2, 3, 4, 7]], medians[:, [0, 1, 2, 3, 4, 7]])
    np.testing.assert_allclose(upper[:, 5], [25.0] * 3 + [55.0] * 2)
    np.testing.assert_allclose(upper[:, 6], [118.0] * 3 + [290.0] * 2)
    f = profile_features(profiles, items, profiles, items)
    assert f.shape == (5, 5, 8)
    assert np.all(f[:3, :3] == 0.0) and np.all(f[3:, 3:] == 0.0)
    np.testing.assert_allclose(f[0, 4], [20.0, 9.0, 0.2, 1.0, 0.3, 30.0, 172.0, 0.3])
    with pytest.raises(ValueError, match="percentiles"):
        item_medians(profiles, items, [50.0] * 7 + [101.0])
    with pytest.raises(ValueError, match="columns"):
        profile_features(profiles[:, :3], items, profiles[:, :3], items)


def test_bad_profiles_raise():
    with pytest.raises(ValueError, match="empty"):
        view_profile(np.zeros((8, 8), dtype=bool))
    with pytest.raises(ValueError, match="pixel_size"):
        view_profile(np.ones((8, 8), dtype=bool), pixel_size=0.0)
    with pytest.raises(ValueError, match="2-D bool"):
        view_profile(np.ones((8, 8)))
    with pytest.raises(ValueError, match="items"):
        item_medians(np.ones((3, 2)), ["a", "b"])
    with pytest.raises(ValueError, match="pixel sizes"):
        view_profiles(np.ones((2, 8, 8), dtype=bool), np.ones(3))


def test_extra_features_pad_the_old_combinations_and_place_the_new():
    features = np.ones((2, 3, 5))
    combos = {"Area": (1.0, 0.0, 0.0, 0.0, 0.0)}
    out, weights = with_extra_features(
        features, combos, np.zeros((2, 3, 2)), {"X": (0, 0, 0, 1, 2, 3)}
    )
    assert out.shape == (2, 3, 7)
    assert weights["Area"] == (1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # the fifth (e.g. MVGRL) feature gets 0 in the new vector
    assert weights["X"] == (0, 0, 0, 1, 0.0, 2, 3)
    with pytest.raises(ValueError, match="weights"):
        with_extra_features(features, combos, np.zeros((2, 3, 2)), {"Y": (1.0, 1.0)})
    with pytest.raises(ValueError, match="extra features"):
        with_extra_features(features, combos, np.zeros((3, 3, 2)), {})


def test_profile_rows_sort_items_of_different_widths(ellipse_silhouettes):
    # equal heights, widths 5 vs 9 px: the profile alone tells the items apart
    shapes = {"thin": (14.0, 5.0), "wide": (14.0, 9.0)}
    silhouettes = ellipse_silhouettes(
        np.random.default_rng(3), shapes=shapes, items=3, size=48, jitter=0.5, zoom=1.0
    )
    result = sorting_experiment(silhouettes, train_items=2, profile=True)
    rows = {(r.protocol, r.combination): r for r in result.rows}
    assert {name for _, name in rows} >= set(PROFILE_COMBINATIONS) | {"Combo D"}
    for rule in ("all_views_summed", "all_views_rescaled"):
        assert getattr(rows["leave-one-item-out", "Profile"], rule) == 100.0
    assert "Combo B + profile, rescaled" in result.confusions["leave-one-item-out"]
    # the pair-weighted row is computed with its pair weights (its socks / underwear pair is
    # not among these categories, so it decides as the rule without them)
    rule, paired = (
        rows["leave-one-item-out", name].all_views_rescaled
        for name in (
            "Combo B + profile + middle + inscribed",
            "Combo B + profile + middle + inscribed + pair",
        )
    )
    assert paired == rule
    weights = PROFILE_COMBINATIONS["Combo B + profile + middle + inscribed + pair"]
    ((pair, local),) = PAIR_WEIGHTS["Combo B + profile + middle + inscribed + pair"].items()
    assert pair == {"socks", "underwear"} and len(local) == len(weights)
    middle = 4 + PROFILE_NAMES.index("middle_widening")
    assert [k for k, (a, b) in enumerate(zip(weights, local, strict=True)) if a != b] == [middle]
    # the same against another capture
    queries = ellipse_silhouettes(
        np.random.default_rng(4), shapes=shapes, items=2, size=48, jitter=0.5, zoom=1.0
    )
    held = {r.combination: r for r in database_experiment(queries, silhouettes, profile=True).rows}
    assert held["Profile"].all_views_summed == 100.0
    assert "Combo D + profile" in held and "Combo D" in held


def test_one_item_is_classified_by_a_profile_combination(ellipse_silhouettes):
    from graphcloth.sorting.classify import classify_views
    from graphcloth.sorting.episode_config import SortConfig

    shapes = {"thin": (14.0, 5.0), "wide": (14.0, 9.0)}
    database = ellipse_silhouettes(
        np.random.default_rng(5), shapes=shapes, items=2, size=48, jitter=0.5, zoom=1.0
    )
    # an item not in the database
    query = ellipse_silhouettes(
        np.random.default_rng(6), shapes=shapes, items=1, size=48, jitter=0.5, zoom=1.0
    )
    wide = query.categories == "wide"
    found = classify_views(
        query.masks[wide], query.greys[wide], database,
        combination="Combo B + profile", rule="rescaled", pixel_size=0.004,
    )  # fmt: skip
    assert found.predicted == "wide" and found.combination == "Combo B + profile"
    assert SortConfig(seed=0, combination="Combo D + profile").combination == "Combo D + profile"
    with pytest.raises(ValueError, match="combination"):
        SortConfig(seed=0, combination="Combo Z")


def test_the_aspect_sorts_items_of_one_width_but_different_heights(ellipse_silhouettes):
    # the same width, 9 px: only the height (the aspect) tells a long item from a squat one
    shapes = {"long": (16.0, 9.0), "squat": (10.0, 9.0)}
    silhouettes = ellipse_silhouettes(
        np.random.default_rng(7), shapes=shapes, items=3, size=48, jitter=0.8, zoom=1.0
    )
    views = view_profiles(silhouettes.masks, silhouettes.pixel_sizes)
    long = silhouettes.categories == "long"
    assert views[long, 3].min() > views[~long, 3].max()
    # f8 compares the items' median aspects: larger across the categories than within one
    f8 = profile_features(views, silhouettes.items, views, silhouettes.items)[..., 3]
    across = long[:, None] != long[None, :]
    assert f8[across].min() > f8[~across].max()
    result = sorting_experiment(silhouettes, train_items=2, profile=True)
    rows = {(r.protocol, r.combination): r for r in result.rows}
    assert rows["leave-one-item-out", "Combo B + profile + aspect"].all_views_rescaled == 100.0
    assert "Combo B + profile + aspect, rescaled" in result.confusions["leave-one-item-out"]


def _hanging(rng, middle: bool) -> np.ndarray:
    """A strip 9-11 px wide and 36-44 rows tall with a stretch 15-17 px wide, a quarter of
    its height: a sock-like tube has it near its top (a flap by the grasp), an underwear-like
    band halfway down (from 40 % of its height)."""
    mask = np.zeros((64, 64), dtype=bool)
    rows, narrow, wide = (int(rng.integers(*span)) for span in ((36, 45), (9, 12), (15, 18)))
    mask[8 : 8 + rows, 32 - narrow // 2 : 32 - narrow // 2 + narrow] = True
    start = rows * 2 // 5 if middle else int(rng.integers(0, rows // 10))
    mask[8 + start : 8 + start + rows // 4, 32 - wide // 2 : 32 - wide // 2 + wide] = True
    return mask


def _drawn_items(draw, names: tuple[str, str]) -> tuple[np.ndarray, list[str], list[str]]:
    """Three items of each category in ``names``, four views each, ``draw(category)`` drawing
    one view: the masks, each view's category and item."""
    masks, categories, items = [], [], []
    for category in names:
        for k in range(3):
            for _ in range(4):
                masks.append(draw(category))
                categories.append(category)
                items.append(f"{category}/{k}")
    return np.stack(masks), categories, items


def _assert_apart(views: np.ndarray, items: list[str], member: np.ndarray, *, column: int) -> None:
    """Profile feature ``column`` between every two views: larger across the two categories
    (``member`` true against false) than within either."""
    feature = profile_features(views, items, views, items)[..., column]
    across = member[:, None] != member[None, :]
    assert feature[across].min() > feature[~across].max()


def _silhouette_set(masks: np.ndarray, categories: list[str], items: list[str]) -> SilhouetteSet:
    return SilhouetteSet(
        masks=masks, greys=masks.astype(np.uint8) * 200, categories=np.array(categories),
        items=np.array(items), seconds_per_item=0.0,
    )  # fmt: skip


def test_the_middle_widening_sorts_a_band_from_a_tube_of_one_width_and_height():
    rng = np.random.default_rng(8)
    masks, categories, items = _drawn_items(
        lambda name: _hanging(rng, name == "band"), ("tube", "band")
    )
    views = view_profiles(masks, None)
    band = np.array(categories) == "band"
    # widths and heights drawn alike, but the band's middle rows are the wide ones
    assert views[band, 4].min() > 1.3 > views[~band, 4].max()
    _assert_apart(views, items, band, column=4)  # f9
    result = sorting_experiment(
        _silhouette_set(masks, categories, items), train_items=2, profile=True
    )
    rows = {(r.protocol, r.combination): r for r in result.rows}
    assert rows["leave-one-item-out", "Combo B + profile + middle"].all_views_rescaled == 100.0
    assert "Combo B + profile + middle, rescaled" in result.confusions["leave-one-item-out"]


def _strips(rng, splayed: bool) -> np.ndarray:
    """A sheet 40-44 rows tall and 16-18 px across, widest in its middle: a sock-like strip
    whose two arms (4 px thick) splay apart below the grasp, or an underwear-like solid
    band."""
    mask = np.zeros((64, 64), dtype=bool)
    rows, across = int(rng.integers(40, 45)), int(rng.integers(16, 19))
    for k in range(rows):
        # wider in the middle rows: the same outline for both, as the middle widening sees it
        half = across // 2 if rows // 4 <= k < 3 * rows // 4 else across // 3
        left, right = 32 - half, 32 + half
        if splayed:
            mask[8 + k, left : left + 4] = mask[8 + k, right - 4 : right] = True
        else:
            mask[8 + k, left:right] = True
    return mask


def test_the_inscribed_width_sorts_splayed_strips_from_a_sheet_of_one_outline():
    rng = np.random.default_rng(9)
    masks, categories, items = _drawn_items(
        lambda name: _strips(rng, name == "strip"), ("strip", "sheet")
    )
    views = view_profiles(masks, None)
    strip = np.array(categories) == "strip"
    # the same extent and height; the strips' largest disc is an arm's 4 px
    assert views[strip, 5].max() <= 5.0 < 10.0 <= views[~strip, 5].min()
    _assert_apart(views, items, strip, column=5)  # f10
    result = sorting_experiment(
        _silhouette_set(masks, categories, items), train_items=2, profile=True
    )
    rows = {(r.protocol, r.combination): r for r in result.rows}
    name = "Combo B + profile + middle + inscribed"
    assert rows["leave-one-item-out", name].all_views_rescaled == 100.0
    assert f"{name}, rescaled" in result.confusions["leave-one-item-out"]
