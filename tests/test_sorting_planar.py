"""The planar width: a hanging sheet's row widths in its own plane, from its two views."""

import numpy as np
import pytest

from graphcloth.sorting.experiment import SilhouetteSet, sorting_experiment
from graphcloth.sorting.planar import grasp_planar_measures, planar_measures, planar_row_widths
from graphcloth.sorting.profile import PROFILE_NAMES, profile_features, view_profiles


def _seen(
    width: float, rows: int, turn: float, bulge: float = 0.0, size: int = 64
) -> tuple[np.ndarray, np.ndarray]:
    """A flat sheet ``width`` px across (``1 + bulge`` times that halfway down) and ``rows``
    tall, hanging in a vertical plane turned ``turn`` rad from the front camera: its front and
    side silhouettes."""
    views = []
    for share in (abs(np.cos(turn)), abs(np.sin(turn))):
        mask = np.zeros((size, size), dtype=bool)
        for k in range(rows):
            wide = width * (1.0 + bulge * np.sin(np.pi * k / max(rows - 1, 1)))
            across = max(1, int(round(wide * share)))
            mask[6 + k, 32 - across // 2 : 32 - across // 2 + across] = True
        views.append(mask)
    return views[0], views[1]


def test_the_planar_width_does_not_shrink_as_the_sheet_turns_edge_on():
    for turn in np.linspace(0.0, np.pi / 2, 7):
        front, side = _seen(20.0, 30, turn)
        # one view's width falls to nothing edge-on; both together keep the sheet's 20 px
        width, middle = planar_measures(front, side)
        assert width == pytest.approx(20.0, abs=1.0) and middle == pytest.approx(1.0, abs=0.06)
        np.testing.assert_allclose(planar_row_widths(front, side), 20.0, atol=1.0)
    front, side = _seen(20.0, 30, np.pi / 3)
    assert front.sum(axis=1).max() == 10
    # pixel sizes scale the widths and the heights alike (0.5 mm steps, 30 rows of 1 mm)
    rows = planar_row_widths(front, side, 1.0, 0.5)
    assert len(rows) == 59 and rows.max() == pytest.approx(np.hypot(10.0, 0.5 * 17.0))


def test_rows_are_matched_from_the_top_and_a_shorter_view_counts_zero_below():
    front, side = _seen(20.0, 30, np.pi / 4)
    shorter = np.roll(side, 12, axis=0)  # lower in its image: the top still aligns
    shorter[30:] = False  # 12 rows of the 30
    rows = planar_row_widths(front, shorter)
    assert len(rows) == 30
    np.testing.assert_allclose(rows[:12], np.hypot(14, 14))
    np.testing.assert_allclose(rows[12:], 14.0)


def test_the_planar_middle_widening_sees_a_band_widened_halfway_down():
    front, side = _seen(12.0, 40, 0.7)
    # rows 16-24 of the 40 twice as wide in the sheet, so in both views
    wide_front, wide_side = _seen(24.0, 9, 0.7)
    front[6 + 16 : 6 + 25] |= wide_front[6:15]
    side[6 + 16 : 6 + 25] |= wide_side[6:15]
    width, middle = planar_measures(front, side)
    assert middle > 1.7 and width == pytest.approx(12.0, abs=1.0)


def test_grasp_planar_measures_pair_front_and_side_views():
    narrow, wide = _seen(10.0, 30, 0.3), _seen(24.0, 30, 1.2)
    masks = np.stack([*narrow, *wide])
    out = grasp_planar_measures(masks, np.ones(4))
    assert out.shape == (4, 2)
    np.testing.assert_array_equal(out[0], out[1])
    np.testing.assert_array_equal(out[2], out[3])
    assert out[0, 0] == pytest.approx(10.0, abs=1.0) and out[2, 0] == pytest.approx(24.0, abs=1.0)
    with pytest.raises(ValueError, match="pairs"):
        grasp_planar_measures(masks[:3], np.ones(3))
    with pytest.raises(ValueError, match="pixel sizes"):
        grasp_planar_measures(masks, np.ones(3))
    with pytest.raises(ValueError, match="empty"):
        planar_measures(np.zeros((8, 8), dtype=bool), narrow[1])
    with pytest.raises(ValueError, match="pixel_size"):
        planar_measures(*narrow, front_pixel=0.0)


def test_the_planar_row_sorts_sheets_whose_single_views_are_alike():
    rng = np.random.default_rng(12)
    masks, categories, items = [], [], []
    for category, width in (("narrow", 11.0), ("wide", 19.0)):
        for k in range(3):
            for _ in range(3):  # three grasps, each turned anew
                turn, bulge = rng.uniform(0, np.pi / 2), rng.uniform(0.0, 0.2)
                masks += _seen(width + rng.uniform(-1, 1), int(rng.integers(28, 33)), turn, bulge)
                categories += [category] * 2
                items += [f"{category}/{k}"] * 2
    masks = np.stack(masks)
    views = view_profiles(masks, None)
    assert views.shape == (len(masks), len(PROFILE_NAMES))
    wide = np.array(categories) == "wide"
    # one view's widths overlap between the two (each grasp turned at random) ...
    assert views[wide, 0].min() < views[~wide, 0].max()
    # ... the planar width does not, nor its item values
    planar = PROFILE_NAMES.index("planar_width")
    assert views[~wide, planar].max() < 15.0 < 17.5 < views[wide, planar].min()
    feature = profile_features(views, items, views, items)[..., planar]
    across = wide[:, None] != wide[None, :]
    assert feature[across].min() > feature[~across].max()
    silhouettes = SilhouetteSet(
        masks=masks, greys=masks.astype(np.uint8) * 200, categories=np.array(categories),
        items=np.array(items), seconds_per_item=0.0,
    )  # fmt: skip
    result = sorting_experiment(silhouettes, train_items=2, profile=True)
    rows = {(r.protocol, r.combination): r for r in result.rows}
    name = "Combo B + profile + planar"
    assert rows["leave-one-item-out", name].all_views_rescaled == 100.0
    assert f"{name}, rescaled" in result.confusions["leave-one-item-out"]
