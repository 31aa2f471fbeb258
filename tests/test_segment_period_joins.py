"""Period joins: a patterned group grows by the neighbours its own colour pair lies across."""

import numpy as np
import pytest

from graphcloth.segment.joining import fragment_pairs
from graphcloth.segment.methods import SegmenterConfig, vote_areas
from graphcloth.segment.metrics import score_image
from graphcloth.segment.mixtures import fragment_colours
from graphcloth.segment.period_joins import period_joins
from graphcloth.segment.regions import cielab, cloth_fragments

RED, BLUE, GREEN, YELLOW, GREY = (
    (200, 60, 60),
    (60, 60, 200),
    (60, 180, 60),
    (220, 200, 40),
    (90, 90, 90),
)


def _two_striped_items(step: bool = False):
    """Item 1 (columns 0-47: 8-px stripes red / blue) beside item 2 (48-95: green / yellow).

    Returns (rgb, depth, instances); with ``step`` item 1's right half lies 2 cm higher.
    """
    rgb = np.zeros((40, 96, 3), np.uint8)
    for k, colours in enumerate(((RED, BLUE), (GREEN, YELLOW))):
        for s in range(6):
            rgb[:, 48 * k + 8 * s : 48 * k + 8 * s + 8] = colours[s % 2]
    instances = np.zeros((40, 96), np.int32)
    instances[:, :48], instances[:, 48:] = 1, 2
    depth = np.full((40, 96), 0.93)
    if step:
        depth[:, 24:48] = 0.91
    return rgb, depth, instances


def _fragments(rgb, depth):
    fragments, _ = cloth_fragments(
        rgb, depth, np.ones(depth.shape, bool), step_m=0.004, delta_e=4.0, blur_px=0
    )
    pairs, share, counts, gaps = fragment_pairs(fragments, depth, step_m=0.004)
    n = int(fragments.max()) + 1
    colours = fragment_colours(fragments, cielab(rgb), n)
    return fragments, pairs, share, counts, gaps, colours, n


def _seeded(fragments, instances, n):
    """Each fragment its own group but the two leftmost stripes of a striped item: one group."""
    group = np.arange(n)
    for item in (1, 2):
        mine = [f for f in range(1, n) if (instances[fragments == f] == item).all()]
        left = sorted(mine, key=lambda f: np.nonzero(fragments == f)[1].min())[:2]
        if len(left) == 2:
            group[left[1]] = left[0]
    return group


def _groups_of(group, fragments, instances, item):
    mine = [f for f in range(1, len(group)) if (instances[fragments == f] == item).all()]
    return {int(group[f]) for f in mine}, len(mine)


def test_each_striped_items_stripes_join_and_the_two_items_stay_apart():
    rgb, depth, instances = _two_striped_items()
    fragments, pairs, share, counts, gaps, colours, n = _fragments(rgb, depth)
    seeded = _seeded(fragments, instances, n)
    group, joined = period_joins(
        seeded, pairs, share, counts, colours, np.ones(n, bool), delta_e=6.0,
        contrast_delta_e=4.0, max_step_share=0.05,
    )  # fmt: skip
    first, stripes = _groups_of(group, fragments, instances, 1)
    second, _ = _groups_of(group, fragments, instances, 2)
    assert stripes == 6 and len(first) == 1 and len(second) == 1 and first != second
    assert joined[list(first | second)].all() and joined.sum() == 2
    # before the seeds' pair exists nothing grows: no group has a pair of its own
    alone, none = period_joins(
        np.arange(n), pairs, share, counts, colours, np.ones(n, bool), delta_e=6.0,
        contrast_delta_e=4.0, max_step_share=0.05,
    )  # fmt: skip
    assert (alone == np.arange(n)).all() and not none.any()


def test_a_plain_item_of_one_stripe_colour_beside_stripes_of_another_pair_stays_apart():
    rgb, depth, instances = _two_striped_items()
    rgb[:, 48:] = GREY  # item 2 plain: the pair across the items' boundary is (blue, grey)
    fragments, pairs, share, counts, gaps, colours, n = _fragments(rgb, depth)
    group, _ = period_joins(
        _seeded(fragments, instances, n), pairs, share, counts, colours, np.ones(n, bool),
        delta_e=6.0, contrast_delta_e=4.0, max_step_share=0.05,
    )  # fmt: skip
    first, _ = _groups_of(group, fragments, instances, 1)
    second, _ = _groups_of(group, fragments, instances, 2)
    assert len(first) == 1 and len(second) == 1 and first != second


def test_a_depth_step_stops_the_join():
    rgb, depth, instances = _two_striped_items(step=True)
    fragments, pairs, share, counts, gaps, colours, n = _fragments(rgb, depth)
    group, _ = period_joins(
        _seeded(fragments, instances, n), pairs, share, counts, colours, np.ones(n, bool),
        delta_e=6.0, contrast_delta_e=4.0, max_step_share=0.05,
    )  # fmt: skip
    parts, _ = _groups_of(group, fragments, instances, 1)
    # the seeded side's three stripes join; beyond the step the other three have no pair of
    # their own and stay apart
    assert len(parts) == 4
    flat, _ = period_joins(
        _seeded(fragments, instances, n), pairs, share, counts, colours, np.ones(n, bool),
        delta_e=6.0, contrast_delta_e=4.0, max_step_share=1.0,
    )  # fmt: skip
    assert len(_groups_of(flat, fragments, instances, 1)[0]) == 1


def test_period_joins_refuse_bad_input():
    rgb, depth, instances = _two_striped_items()
    fragments, pairs, share, counts, gaps, colours, n = _fragments(rgb, depth)
    kept = dict(delta_e=6.0, contrast_delta_e=4.0, max_step_share=0.05)
    with pytest.raises(ValueError, match="delta_e"):
        period_joins(np.arange(n), pairs, share, counts, colours, np.ones(n, bool),
                     **{**kept, "delta_e": 0.0})  # fmt: skip
    with pytest.raises(ValueError, match="do not agree"):
        period_joins(np.arange(n), pairs, share, counts, colours[:-1], np.ones(n, bool), **kept)
    with pytest.raises(ValueError, match="min_share"):
        period_joins(np.arange(n), pairs, share, counts, colours, np.ones(n, bool), **kept,
                     min_share=0.0)  # fmt: skip
    with pytest.raises(ValueError, match="fragment_period_delta_e needs fragment_areas"):
        SegmenterConfig(fragment_period_delta_e=6.0)
    with pytest.raises(ValueError, match="fragment_period_delta_e"):
        SegmenterConfig(fragment_areas=True, fragment_period_delta_e=-1.0)
    with pytest.raises(ValueError, match="fragment_period_share"):
        SegmenterConfig(fragment_period_share=0.0)


def test_vote_areas_makes_each_striped_item_one_area_and_keeps_the_two_apart():
    rgb, depth, instances = _two_striped_items()
    # one feature per pixel column (the grid is the image's): each item's two leftmost stripes
    # alike, every other stripe a look of its own, so the look joins make one pair per item
    features = np.zeros((12, 40, 96), np.float32)
    for column in range(96):
        item, stripe = divmod(column, 48)
        look = max(stripe // 8, 1)  # stripes 0 and 1 share look 1
        features[6 * item + look, :, column] = 1.0
    on_cloth = instances > 0
    base = dict(
        fragment_delta_e=4.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.9, fragment_fill_px=1,
    )  # fmt: skip
    classes = np.where(on_cloth, 1, 0)
    before, _ = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base), features=features
    )
    after, links = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base, fragment_period_delta_e=6.0),
        features=features,
    )  # fmt: skip
    old, new = score_image(before, instances), score_image(after, instances)
    assert all(s.coverage < 0.5 for s in old.items)
    assert all(s.coverage > 0.9 for s in new.items)
    assert [s.fdr for s in new.items] == [0.0, 0.0]
    assert new.items[0].area != new.items[1].area
    # a period join counts as made at the joining's similarity: its area's link is the least
    assert np.isclose(links[after == new.items[0].area], 0.5).all()
