"""Neck cuts: a fragment that two items share through a narrow neck is cut there."""

import numpy as np
import pytest

from graphcloth.segment.methods import SegmenterConfig, vote_areas
from graphcloth.segment.metrics import score_image
from graphcloth.segment.necks import cut_necks
from graphcloth.segment.regions import cielab, cloth_fragments

# two blues 6.3 ΔE apart (a colour edge at ΔE 4) and two between them, each within 2.2 of
# its neighbours: where the boundary runs through the two, it is no edge
BLUE, NAVY = (60, 80, 200), (46, 66, 186)
MID_BLUE, MID_NAVY = (55, 75, 195), (51, 71, 191)


def _squares(neck_rows: slice) -> np.ndarray:
    """Fragment 1: two 16 x 16 squares joined by a neck over ``neck_rows``; fragment 2 apart."""
    fragments = np.zeros((20, 40), np.int32)
    fragments[2:18, 2:18] = 1
    fragments[2:18, 22:38] = 1
    fragments[neck_rows, 18:22] = 1
    fragments[0, 0:3] = 2
    return fragments


def test_a_two_pixel_neck_is_cut_and_a_wide_one_is_not():
    fragments = _squares(slice(9, 11))
    cut = cut_necks(fragments, neck_px=1)
    left, right = cut[10, 10], cut[10, 30]
    assert left != right and left > 0 and right > 0
    assert set(np.unique(cut[fragments == 1])) == {left, right}
    # each neck pixel goes to the square it is nearer
    assert cut[10, 19] == left and cut[10, 21] == right
    # the small fragment that is not cut keeps its pixels, 0 stays 0
    assert len(np.unique(cut[fragments == 2])) == 1 and (cut[fragments == 0] == 0).all()
    wide = _squares(slice(8, 12))
    assert len(np.unique(cut_necks(wide, neck_px=1)[wide == 1])) == 1
    assert len(np.unique(cut_necks(wide, neck_px=2)[wide == 1])) == 2


def test_a_small_bulge_stays_with_its_fragment():
    fragments = np.zeros((20, 30), np.int32)
    fragments[2:18, 2:18] = 1
    fragments[9:11, 18:22] = 1  # a 2-px neck to a 4 x 4 bulge (4 core pixels)
    fragments[8:12, 22:26] = 1
    assert (cut_necks(fragments, neck_px=1)[fragments == 1] == 1).all()
    assert len(np.unique(cut_necks(fragments, neck_px=1, min_part_px=4)[fragments == 1])) == 2


def test_cut_necks_refuses_bad_input():
    fragments = _squares(slice(9, 11))
    with pytest.raises(ValueError, match="neck_px"):
        cut_necks(fragments, neck_px=0)
    with pytest.raises(ValueError, match="min_part_px"):
        cut_necks(fragments, neck_px=1, min_part_px=0)
    with pytest.raises(ValueError, match="integer"):
        cut_necks(fragments.astype(float), neck_px=1)
    with pytest.raises(ValueError, match=">= 0"):
        cut_necks(fragments - 3, neck_px=1)
    with pytest.raises(ValueError, match="fragment_neck_px needs fragment_areas"):
        SegmenterConfig(fragment_neck_px=1)
    with pytest.raises(ValueError, match="fragment_neck_px"):
        SegmenterConfig(fragment_areas=True, fragment_neck_px=-1)


def _two_items():
    """Item 1 (columns 0-31): two lobes joined by a 2-px neck; item 2 (32-63) beside it.

    The two items' blues are 7 ΔE apart, so their boundary is a colour edge, except over rows
    8-9, where it runs through two in-between blues and the two items are one fragment.
    Returns (rgb, depth, instances).
    """
    rgb = np.zeros((40, 64, 3), np.uint8)
    instances = np.zeros((40, 64), np.int32)
    rgb[:, :32], rgb[:, 32:] = BLUE, NAVY
    instances[:, :32], instances[:, 32:] = 1, 2
    instances[18:22, :32] = 0  # item 1's lobes, rows 0-17 and 22-39, meet at columns 14-15
    instances[18:22, 14:16] = 1
    # the gap between the lobes is off the cloth (a table of item 1's colour: no colour edge
    # narrows the neck)
    rgb[8:10, 31], rgb[8:10, 32] = MID_BLUE, MID_NAVY
    return rgb, np.full((40, 64), 0.93), instances


def test_the_neck_between_two_items_is_cut_and_an_items_own_lobes_still_join():
    rgb, depth, instances = _two_items()
    lab = cielab(rgb)
    assert np.linalg.norm(lab[0, 0] - lab[0, 63]) > 4.0
    on_cloth = instances > 0
    fragments, _ = cloth_fragments(rgb, depth, on_cloth, step_m=0.004, delta_e=4.0, blur_px=0)
    # the two items are one fragment through the in-between blues
    assert len(np.unique(fragments[fragments > 0])) == 1
    # one feature per item (the grid is the image's): the items' looks differ, the lobes' not
    features = np.zeros((2, 40, 64), np.float32)
    features[0, :, :32], features[1, :, 32:] = 1.0, 1.0
    base = dict(
        fragment_delta_e=4.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.99, fragment_fill_px=1,
    )  # fmt: skip
    classes = np.where(on_cloth, 1, 0)
    config = SegmenterConfig(**base)
    joined, _ = vote_areas(classes, rgb, depth, on_cloth, config, features=features)
    cut, _ = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base, fragment_neck_px=1),
        features=features,
    )  # fmt: skip
    before, after = score_image(joined, instances), score_image(cut, instances)
    # without the cut the two items are one area: the item matched to it holds the other
    assert max(s.fdr for s in before.items) > 0.3
    # with it they are two areas, and item 1's two lobes (cut apart at their own neck) are
    # joined again by look, across the neck's flat boundary
    assert [s.fdr for s in after.items] == [0.0, 0.0]
    assert after.items[0].area != after.items[1].area
    assert all(s.coverage > 0.9 for s in after.items)
    lobes = cut[instances == 1]
    assert len(np.unique(lobes[lobes > 0])) == 1
