"""Colour-edge pixels between two parts of one area (graphcloth.segment.edge_fills)."""

import numpy as np
import pytest

from graphcloth.segment.edge_fills import fill_between
from graphcloth.segment.methods import SegmenterConfig, vote_areas
from graphcloth.segment.metrics import score_image


def test_a_gap_between_one_areas_parts_closes_and_one_between_two_areas_does_not():
    labels = np.zeros((9, 20), np.int32)
    labels[:, 0:4] = 1
    labels[:, 7:11] = 1  # a 3-px gap (columns 4-6) between two parts of area 1
    labels[:, 14:20] = 2  # a 3-px gap (columns 11-13) between areas 1 and 2
    fillable = np.ones(labels.shape, bool)
    filled = fill_between(labels, fillable, reach_px=3)
    assert (filled[:, 4:7] == 1).all()
    assert (filled[:, 11:14] == 0).all()
    assert (filled[labels > 0] == labels[labels > 0]).all()
    # a gap wider than the reach closes in its middle only; a reach of 0 fills nothing
    narrow = fill_between(labels, fillable, reach_px=2)
    assert (narrow[:, [4, 6]] == 0).all() and (narrow[:, 5] == 1).all()
    assert fill_between(labels, fillable, reach_px=0) is labels
    # pixels that are not fillable (a depth step, the table) stay unlabelled
    fillable[4, 5] = False
    filled = fill_between(labels, fillable, reach_px=3)
    assert filled[4, 5] == 0 and filled[3, 5] == 1


def test_a_pixel_that_sees_two_areas_along_two_lines_stays_unlabelled():
    labels = np.zeros((7, 7), np.int32)
    labels[3, :3], labels[3, 4:] = 1, 1  # area 1 left and right of the centre
    labels[:3, 3], labels[4:, 3] = 2, 2  # area 2 above and below it
    filled = fill_between(labels, np.ones(labels.shape, bool), reach_px=3)
    assert filled[3, 3] == 0


def test_fill_between_refuses_bad_input():
    labels = np.zeros((4, 4), np.int32)
    with pytest.raises(ValueError, match="equal 2-D shapes"):
        fill_between(labels, np.ones((4, 5), bool), reach_px=1)
    with pytest.raises(ValueError, match="non-negative integers"):
        fill_between(labels - 1, np.ones((4, 4), bool), reach_px=1)
    with pytest.raises(ValueError, match="non-negative integers"):
        fill_between(labels.astype(float), np.ones((4, 4), bool), reach_px=1)
    with pytest.raises(ValueError, match="reach_px"):
        fill_between(labels, np.ones((4, 4), bool), reach_px=-1)


def _checked_beside_plain() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A checked item (12-px checks, one-pixel soft boundaries) beside a plain green item.

    Every boundary, between two checks or between the two items, passes through one pixel of
    the two colours' mean, so it is three pixels of colour edge (Delta E 4), one more than the
    one-pixel fill closes;
    the features make the checks' patches alike and the plain item's orthogonal to them.
    """
    profile = np.array([0.0] * 11 + [0.5] + [1.0] * 11 + [0.5])  # one period, 24 px
    rows, cols = np.mgrid[0:32, 0:32]
    across, down = profile[cols % 24], profile[rows % 24]
    mix = (across * (1 - down) + (1 - across) * down)[..., None]
    rgb = np.full((32, 64, 3), 128, np.uint8)
    rgb[:, :32] = np.round((1 - mix) * (200, 60, 60) + mix * (60, 60, 200)).astype(np.uint8)
    rgb[:, 32:] = (60, 200, 60)
    # the boundary between the two items is soft too: a column of their mean colours
    rgb[:, 32] = (rgb[:, 31].astype(int) + rgb[:, 33]) // 2
    instances = np.zeros((32, 64), np.int32)
    instances[:, :32], instances[:, 32:] = 1, 2
    features = np.zeros((3, 2, 4), np.float32)
    features[0, :, :2], features[1, :, :2] = 1.0, 0.2  # the checks' patches
    features[2, :, 2:] = 1.0  # the plain item's
    return rgb, instances, np.where(instances > 0, 0.93, 0.95), features


def test_vote_areas_claims_the_edges_inside_a_checked_item_and_not_those_between_items():
    rgb, instances, depth, features = _checked_beside_plain()
    on_cloth = instances > 0
    base = dict(
        fragment_delta_e=4.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.9, fragment_fill_px=1,
    )  # fmt: skip
    classes = np.where(on_cloth, 1, 0)
    before, _ = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base), features=features
    )
    after, _ = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base, fragment_between_px=3),
        features=features,
    )  # fmt: skip
    # the checks are one area; edges wider than the one-pixel fill are left inside it before
    checked = after[instances == 1]
    area = np.bincount(checked[checked > 0]).argmax()
    inner = (instances == 1) & (np.arange(64) < 32)[None]
    assert (before[inner] == 0).sum() > 50
    # all of them but the centres of the checks' corners, whose row and column are edge
    # within the reach on both sides
    left = {(int(r), int(c)) for r, c in zip(*np.nonzero(inner & (after != area)), strict=True)}
    assert left == {(11, 11), (11, 23), (23, 11), (23, 23)}
    # the middle of the boundary between the two items has an area on each side: unclaimed
    assert (before[:, 32] == 0).all() and (after[:, 32] == 0).all()
    old, new = score_image(before, instances), score_image(after, instances)
    assert new.items[0].coverage > old.items[0].coverage + 0.1
    assert new.items[1].coverage == old.items[1].coverage
    assert [s.fdr for s in new.items] == [0.0, 0.0]


def test_between_fill_setting_is_checked():
    with pytest.raises(ValueError, match="fragment_between_px"):
        SegmenterConfig(fragment_areas=True, fragment_between_px=-1)
    with pytest.raises(ValueError, match="fragment_between_px needs fragment_areas"):
        SegmenterConfig(fragment_between_px=2)
