"""Fragment votes bounded by colour edges and depth steps (graphcloth.segment.regions)."""

import numpy as np
import pytest

from graphcloth.segment.interface import relabel_areas
from graphcloth.segment.metrics import score_image
from graphcloth.segment.refine import split_areas
from graphcloth.segment.regions import (
    close_edges,
    cloth_fragments,
    colour_edges,
    vote_fragments,
)


def _two_items_touching() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A red item (left) and a blue one (right) touching at one height, on a grey table."""
    rgb = np.full((40, 60, 3), 128, np.uint8)
    instances = np.zeros((40, 60), np.int32)
    rgb[5:35, 5:30] = (200, 40, 40)
    instances[5:35, 5:30] = 1
    rgb[5:35, 30:55] = (40, 40, 200)
    instances[5:35, 30:55] = 2
    depth = np.where(instances > 0, 0.93, 0.95)
    return rgb, depth, instances


def test_colour_edges_lie_on_both_sides_of_a_colour_change_only():
    rgb, _, _ = _two_items_touching()
    edges = colour_edges(rgb, delta_e=10.0)
    assert edges[20, 29] and edges[20, 30]
    assert not edges[20, 15] and not edges[20, 45]
    # a change smaller than the threshold is no edge
    faint = np.full((20, 20, 3), 128, np.uint8)
    faint[:, 10:] += 12  # about 4.5 L units
    assert not colour_edges(faint, delta_e=10.0).any()
    assert colour_edges(faint, delta_e=2.0)[:, 9:11].all()
    with pytest.raises(ValueError, match="delta_e"):
        colour_edges(rgb, delta_e=0.0)


def test_votes_snap_a_blurred_class_map_to_the_items_outlines():
    rgb, depth, instances = _two_items_touching()
    on_cloth = instances > 0
    # The decoder's class change falls 3 px right of the true outline, and it spills 2 px
    # onto the table: every such pixel is a false discovery before the vote.
    classes = np.zeros(instances.shape, np.int32)
    classes[3:37, 3:33] = 1
    classes[3:37, 33:57] = 2
    before = score_image(
        relabel_areas(classes, np.ones(classes.shape), min_area=1, method="t").labels, instances
    )
    assert max(s.fdr for s in before.items) > 0.05
    fragments, steps = cloth_fragments(rgb, depth, on_cloth, step_m=0.004, delta_e=10.0)
    voted = vote_fragments(np.where(on_cloth, classes, 0), fragments, purity=0.8, support=0.3)
    voted = close_edges(voted, on_cloth & ~steps)
    areas = relabel_areas(split_areas(voted, depth, margin_px=1), np.ones(classes.shape),
                          min_area=1, method="t")  # fmt: skip
    after = score_image(areas.labels, instances)
    assert all(s.fdr == 0.0 for s in after.items)
    # everything farther than the bands (edge, step and 1-px margin: 3 px) from an outline
    for item in after.items:
        area = areas.labels == item.area
        inner = np.zeros_like(area)
        inner[8:32] = (instances[8:32] == item.item) & (
            np.abs(np.arange(60) - (17 if item.item == 1 else 42))[None] <= 9
        )
        assert area[inner].all()


def test_a_split_or_thin_vote_leaves_the_fragment_unclaimed():
    fragments = np.zeros((10, 10), np.int32)
    fragments[:, :5], fragments[:, 5:] = 1, 2
    classes = np.zeros((10, 10), np.int32)
    classes[:5, :5], classes[5:, :5] = 3, 4  # fragment 1: half 3, half 4
    classes[:2, 5:] = 3  # fragment 2: 20 % claimed
    out = vote_fragments(classes, fragments, purity=0.8, support=0.3)
    assert not out.any()
    out = vote_fragments(classes, fragments, purity=0.5, support=0.1)
    assert (out[:, 5:] == 3).all() and (out[:, :5] > 0).all()
    assert (vote_fragments(classes, fragments, purity=0.5, support=0.1, min_px=60) == 0).all()


def test_close_edges_fills_one_class_gaps_and_not_two_class_ones():
    classes = np.zeros((9, 12), np.int32)
    classes[:, :4], classes[:, 5:8] = 2, 2  # a 1-px gap inside class 2 (column 4)
    classes[:, 9:] = 5  # and one between class 2 and class 5 (column 8)
    fillable = np.ones(classes.shape, bool)
    out = close_edges(classes, fillable)
    assert (out[:, 4] == 2).all() and (out[:, 8] == 0).all()
    fillable[:, 4] = False  # a depth step is never filled
    assert (close_edges(classes, fillable)[:, 4] == 0).all()


def test_fragment_areas_part_items_that_one_class_covers():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    rgb, depth, instances = _two_items_touching()
    on_cloth = instances > 0
    collapsed = np.where(on_cloth, 1, 0)  # a decoder that calls all cloth one class
    by_class = SegmenterConfig(fragment_delta_e=10.0, margin_px=0)
    merged, _ = vote_areas(collapsed, rgb, depth, on_cloth, by_class)
    one = score_image(relabel_areas(merged, np.ones(merged.shape), min_area=1, method="t").labels,
                      instances)  # fmt: skip
    assert max(s.fdr for s in one.items) > 0.4  # one area over both items
    own = SegmenterConfig(fragment_delta_e=10.0, margin_px=0, fragment_areas=True)
    parted, _ = vote_areas(collapsed, rgb, depth, on_cloth, own)
    two = score_image(relabel_areas(parted, np.ones(parted.shape), min_area=1, method="t").labels,
                      instances)  # fmt: skip
    assert all(s.fdr == 0.0 and s.coverage > 0.8 for s in two.items)


def test_joined_areas_carry_their_weakest_link_and_single_fragments_are_sure():
    from graphcloth.segment.joining import fragment_feature_sums, link_confidence
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    rgb, depth, instances = _two_items_touching()
    rgb[5:35, 5:17] = (220, 120, 40)  # item 1 in two stripes: two fragments of one look
    on_cloth = instances > 0
    # patch features over 10x15-px cells: item 1's one way, item 2's another (the bilinear
    # upsampling blends them near column 30, so the stripes' means differ a little)
    features = np.zeros((2, 4, 4), np.float32)
    features[0, :, :2], features[1, :, :2] = 1.0, 0.3
    features[1, :, 2:] = 1.0
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.9, fragment_fill_px=1, fragment_link_confidence=True,
    )  # fmt: skip
    areas, links = vote_areas(
        np.where(on_cloth, 1, 0), rgb, depth, on_cloth, config, features=features
    )
    assert areas[20, 8] == areas[20, 25] != areas[20, 45]  # the stripes joined, item 2 apart
    fragments, _ = cloth_fragments(rgb, depth, on_cloth, step_m=0.004, delta_e=10.0, blur_px=0)
    sums = fragment_feature_sums(fragments, features)
    x, y = sums[fragments[20, 8]], sums[fragments[20, 25]]
    cosine = float(x @ y / np.linalg.norm(x) / np.linalg.norm(y))
    assert 0.9 <= cosine < 1.0
    # the joined area is as sure as its one join; item 2 joined nothing: sure
    expected = link_confidence(np.array([cosine]), 0.9)[0]
    assert links[20, 8] == links[20, 25] == pytest.approx(expected) and expected < 1.0
    assert links[20, 45] == 1.0


def test_step_fill_gives_the_upper_item_its_occluding_edge_and_nothing_of_the_lower():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    # item 1 (red) lies 8 mm above item 2 (blue) on a grey table; each one fragment
    rgb, _, instances = _two_items_touching()
    depth = np.where(instances == 1, 0.922, np.where(instances == 2, 0.93, 0.95))
    on_cloth = instances > 0
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
    )  # fmt: skip
    before, _ = vote_areas(np.where(on_cloth, 1, 0), rgb, depth, on_cloth, config)
    filled = SegmenterConfig(**{**config.__dict__, "fragment_step_fill": True})
    after, _ = vote_areas(np.where(on_cloth, 1, 0), rgb, depth, on_cloth, filled)
    upper, lower = after[20, 15], after[20, 45]
    assert before[20, 29] == 0 and before[20, 30] == 0  # the step's two sides cut
    assert after[20, 29] == upper and after[20, 30] == 0  # the upper side is item 1's
    assert after[20, 5] == upper and before[20, 5] == 0  # its edge on the table too
    assert not (after[:, 30] == lower).any()  # the step's lower side stays cut
    old, new = score_image(before, instances), score_image(after, instances)
    assert all(s.fdr == 0.0 for s in old.items + new.items)
    # both gain their edges on the table; item 1 its occluding edge as well
    gains = [b.coverage - a.coverage for a, b in zip(old.items, new.items, strict=True)]
    assert gains[0] > gains[1] > 0


def test_far_fill_gives_the_lower_item_its_side_of_the_step_where_the_colour_is_its_own():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    # item 1 (red) 8 mm above item 2 (blue): the step's farther side (column 30) is blue
    rgb, _, instances = _two_items_touching()
    depth = np.where(instances == 1, 0.922, np.where(instances == 2, 0.93, 0.95))
    on_cloth = instances > 0
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_step_fill=True,
    )  # fmt: skip
    before, _ = vote_areas(np.where(on_cloth, 1, 0), rgb, depth, on_cloth, config)
    far = SegmenterConfig(**{**config.__dict__, "fragment_far_fill": True})
    after, _ = vote_areas(np.where(on_cloth, 1, 0), rgb, depth, on_cloth, far)
    upper, lower = after[20, 15], after[20, 45]
    assert before[20, 30] == 0 and (after[5:35, 30] == lower).all()
    assert (after[:, 29] == before[:, 29]).all() and after[20, 29] == upper
    # the rendered outline of the item on top running a pixel beyond the step: red at a
    # farther-side pixel is the upper item's, and stays 0
    rgb[10:20, 30] = (200, 40, 40)
    outline, _ = vote_areas(np.where(on_cloth, 1, 0), rgb, depth, on_cloth, far)
    assert (outline[10:20, 30] == 0).all() and (outline[20:35, 30] == lower).all()
    old, new = score_image(before, instances), score_image(after, instances)
    assert all(s.fdr == 0.0 for s in old.items + new.items)
    assert new.items[1].coverage > old.items[1].coverage
    assert new.items[0].coverage == old.items[0].coverage
    with pytest.raises(ValueError, match="fragment_far_fill needs"):
        SegmenterConfig(fragment_far_fill=True)


def test_texture_join_joins_the_checks_of_a_checked_item_and_edge_density_finds_them():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas
    from graphcloth.segment.regions import edge_density

    # a checked item (4-px checks of two colours) beside a plain one, one height; features: the
    # checks' patches alike, the plain item's orthogonal to them, so that the checks next to it
    # (bilinear features) fall below the strict joining's 0.999 and stay apart without texture
    rgb = np.full((32, 64, 3), 128, np.uint8)
    instances = np.zeros((32, 64), np.int32)
    rows, cols = np.mgrid[0:32, 0:32]
    checks = ((rows // 4 + cols // 4) % 2).astype(bool)
    rgb[:, :32] = np.where(checks[..., None], (200, 60, 60), (60, 60, 200))
    instances[:, :32], instances[:, 32:] = 1, 2
    rgb[:, 34:] = (60, 200, 60)
    depth = np.where(instances > 0, 0.93, 0.95)
    on_cloth = instances > 0
    density = edge_density(rgb, on_cloth, delta_e=10.0)
    assert density[16, 8] >= 0.4 > density[16, 50]
    features = np.zeros((3, 2, 4), np.float32)
    features[0, :, :2], features[1, :, :2] = 1.0, 0.2  # the checks' patches
    features[2, :, 2:] = 1.0  # the plain item's
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.999, fragment_fill_px=1,
    )  # fmt: skip
    before, _ = vote_areas(
        np.where(on_cloth, 1, 0), rgb, depth, on_cloth, config, features=features
    )
    textured = SegmenterConfig(**{**config.__dict__, "fragment_texture_join": 0.9})
    after, _ = vote_areas(
        np.where(on_cloth, 1, 0), rgb, depth, on_cloth, textured, features=features
    )
    assert len(np.unique(after[instances == 1])) < len(np.unique(before[instances == 1]))
    old, new = score_image(before, instances), score_image(after, instances)
    assert new.items[0].coverage > old.items[0].coverage
    assert all(s.fdr == 0.0 for s in new.items)


def test_mixture_join_joins_checks_of_unlike_embeddings_and_its_settings_act():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    # the checked item of the test above, but every patch's features drawn apart (cosines far
    # below any joining): only the two colours' mixture around each check can join them
    rgb = np.full((32, 64, 3), 128, np.uint8)
    instances = np.zeros((32, 64), np.int32)
    rows, cols = np.mgrid[0:32, 0:32]
    checks = ((rows // 4 + cols // 4) % 2).astype(bool)
    rgb[:, :32] = np.where(checks[..., None], (200, 60, 60), (60, 60, 200))
    instances[:, :32], instances[:, 32:] = 1, 2
    rgb[:, 34:] = (60, 200, 60)
    depth = np.where(instances > 0, 0.93, 0.95)
    on_cloth = instances > 0
    features = np.random.default_rng(0).normal(size=(16, 4, 8)).astype(np.float32)
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.999, fragment_fill_px=1,
    )  # fmt: skip

    def areas(**change):
        chosen = SegmenterConfig(**{**config.__dict__, **change})
        found, _ = vote_areas(
            np.where(on_cloth, 1, 0), rgb, depth, on_cloth, chosen, features=features
        )
        return found

    def pieces(found):
        return len(np.unique(found[instances == 1]))

    before = areas()
    mixed = areas(fragment_texture_delta_e=6.0, fragment_texture_radius_px=4)
    assert pieces(mixed) < pieces(before) / 4
    old, new = score_image(before, instances), score_image(mixed, instances)
    assert new.items[0].coverage > old.items[0].coverage
    assert all(s.fdr == 0.0 for s in new.items)
    # a one-pixel square sees a check's own colour, not the mixture: far fewer joins
    own = areas(fragment_texture_delta_e=6.0, fragment_texture_radius_px=1)
    assert pieces(own) > 2 * pieces(mixed)
    # the checks' edge density (about 0.45 within 5 px) under the least asked for: none
    sparse = areas(fragment_texture_delta_e=6.0, fragment_texture_radius_px=4,
                   fragment_texture_density=0.9)  # fmt: skip
    assert pieces(sparse) == pieces(before)
    with pytest.raises(ValueError, match="fragment_texture_delta_e"):
        SegmenterConfig(fragment_texture_delta_e=0.0)


def test_mixture_joins_cross_a_patterned_items_own_depth_step_only_when_asked():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    # a checked item folded over itself: its right half 1 cm nearer, a step through it
    rgb = np.full((32, 64, 3), 128, np.uint8)
    rows, cols = np.mgrid[0:32, 0:64]
    checks = ((rows // 4 + cols // 4) % 2).astype(bool)
    rgb[:] = np.where(checks[..., None], (200, 60, 60), (60, 60, 200))
    depth = np.where(cols >= 32, 0.92, 0.93)
    on_cloth = np.ones((32, 64), dtype=bool)
    features = np.random.default_rng(1).normal(size=(16, 4, 8)).astype(np.float32)
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.999, fragment_fill_px=1, fragment_texture_delta_e=6.0,
        fragment_texture_radius_px=4,
    )  # fmt: skip

    def halves(**change):
        chosen = SegmenterConfig(**{**config.__dict__, **change})
        found, _ = vote_areas(np.ones((32, 64), int), rgb, depth, on_cloth, chosen,
                              features=features)  # fmt: skip
        left, right = set(found[:, 4:28].ravel()) - {0}, set(found[:, 36:60].ravel()) - {0}
        return left, right

    left, right = halves()
    assert not left & right  # each half joined on its own, the step kept
    left, right = halves(fragment_texture_steps=True)
    assert left == right and len(left) == 1


def test_piece_setting_keeps_a_small_far_coloured_item_out_of_a_plain_items_area():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas

    rgb = np.full((70, 80, 3), 128, np.uint8)
    instances = np.zeros((70, 80), np.int32)
    rgb[5:65, 5:60], instances[5:65, 5:60] = (60, 90, 170), 1  # plain blue, 3300 px
    rgb[20:40, 60:76], instances[20:40, 60:76] = (200, 60, 40), 2  # a red piece, 320 px
    depth = np.where(instances > 0, 0.93, 0.95)  # flat: no step between them
    on_cloth = instances > 0
    features = np.ones((4, 5, 5), np.float32)  # one look everywhere: the cosine joins all
    base = dict(
        fragment_delta_e=4.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.9, fragment_fill_px=1,
    )  # fmt: skip
    classes = np.where(on_cloth, 1, 0)
    merged, _ = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base), features=features
    )
    assert merged[30, 30] == merged[30, 70] > 0
    apart, _ = vote_areas(
        classes, rgb, depth, on_cloth, SegmenterConfig(**base, fragment_piece_px=1024),
        features=features,
    )  # fmt: skip
    assert apart[30, 30] > 0 and apart[30, 70] > 0 and apart[30, 30] != apart[30, 70]
    found = relabel_areas(apart, np.ones(apart.shape), min_area=1, method="t", split=False)
    assert [s.fdr for s in score_image(found.labels, instances).items] == [0.0, 0.0]
    with pytest.raises(Exception, match="fragment_piece_px"):
        SegmenterConfig(**base, fragment_piece_px=0)
    with pytest.raises(Exception, match="fragment_piece_delta_e"):
        SegmenterConfig(**base, fragment_piece_delta_e=0.0)
