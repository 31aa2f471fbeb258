"""Fragment joining by patch features, never across a depth step; edge pixels filled."""

import numpy as np
import pytest

from graphcloth.segment.interface import relabel_areas
from graphcloth.segment.joining import (
    fill_near,
    fragment_feature_sums,
    fragment_pairs,
    join_fragments,
    link_confidence,
)
from graphcloth.segment.metrics import score_image
from graphcloth.segment.regions import local_colours
from graphcloth.segment.step_fills import fill_lower_edges, fill_upper_edges
from robots.checks import ArgumentValueError


def _striped_item_beside_another() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fragments 1, 2 (stripes of item 1, 2-pixel edge between) and 3 (item 2), 32x48 px.

    Returns (fragments, instances, features (2, 2, 3) patch features: item 1's patches point
    one way, item 2's the other).
    """
    fragments = np.zeros((32, 48), np.int32)
    fragments[:, :14], fragments[:, 16:30], fragments[:, 34:] = 1, 2, 3
    instances = np.zeros_like(fragments)
    instances[:, :32], instances[:, 32:] = 1, 2
    features = np.zeros((2, 2, 3), np.float32)
    features[0, :, :2] = 1.0  # patches over columns 0-31
    features[1, :, 2] = 1.0  # patches over columns 32-47
    return fragments, instances, features


def test_fragments_of_one_look_join_and_the_other_item_stays_apart():
    fragments, instances, features = _striped_item_beside_another()
    depth = np.full(fragments.shape, 1.0)
    pairs, share, counts, _ = fragment_pairs(fragments, depth, step_m=0.004)
    assert {tuple(p) for p in pairs} == {(1, 2)}  # fragment 3 is 4 px away: no neighbour
    assert share.tolist() == [0.0]
    sums = fragment_feature_sums(fragments, features)
    group, _ = join_fragments(
        pairs, share, counts, sums, np.array([False, True, True, True]),
        min_similarity=0.9, max_step_share=0.05,
    )  # fmt: skip
    assert group[1] == group[2] != group[3]
    areas = fill_near(group[fragments], fragments > 0, reach_px=1)
    found = relabel_areas(areas, np.ones(areas.shape), min_area=1, method="t", split=False)
    scores = score_image(found.labels, instances)
    # the 2-px edge between the stripes lies off every fragment: not filled (not fillable)
    assert [s.fdr for s in scores.items] == [0.0, 0.0]
    assert scores.items[0].coverage == pytest.approx(28 / 32)


def test_no_join_across_a_depth_step_or_below_the_similarity():
    fragments, _, features = _striped_item_beside_another()
    depth = np.full(fragments.shape, 1.0)
    depth[:, 16:] = 0.99  # fragment 2 lies 1 cm over fragment 1
    pairs, share, counts, _ = fragment_pairs(fragments, depth, step_m=0.004)
    assert share[0] > 0.5
    sums = fragment_feature_sums(fragments, features)
    everything = np.ones(4, dtype=bool)
    lax = {"min_similarity": 0.9, "max_step_share": 0.05}
    kept, _ = join_fragments(pairs, share, counts, sums, everything, **lax)
    assert len(set(kept[1:].tolist())) == 3
    flat = np.full(fragments.shape, 1.0)
    pairs, share, counts, _ = fragment_pairs(fragments, flat, step_m=0.004)
    sums[2] = [0.0, 1.0]  # fragment 2 now looks like another fabric
    apart, _ = join_fragments(pairs, share, counts, sums, everything, **lax)
    assert apart[1] != apart[2]
    # a fragment that is not a candidate is never joined
    alone, _ = join_fragments(
        pairs, share, counts, fragment_feature_sums(fragments, features),
        np.array([False, True, False, True]), min_similarity=0.9, max_step_share=0.05,
    )  # fmt: skip
    assert alone[1] != alone[2]


def test_average_linkage_stops_a_chain_of_drifting_looks():
    # 1 ~ 2 and 2 ~ 3 alike, but 1 and 3 not: after 1 + 2 join, 3 is too far from their mean
    fragments = np.zeros((8, 30), np.int32)
    fragments[:, :8], fragments[:, 10:18], fragments[:, 20:28] = 1, 2, 3
    sums = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])  # cosines 0.71, 0.71, 0
    pairs, share, counts, _ = fragment_pairs(fragments, np.ones(fragments.shape), step_m=0.004)
    group, _ = join_fragments(
        pairs, share, counts, sums, np.ones(4, dtype=bool), min_similarity=0.7, max_step_share=0.05
    )
    assert len(set(group[1:].tolist())) == 2


def test_fill_near_takes_only_fillable_pixels_within_reach():
    labels = np.zeros((5, 9), np.int32)
    labels[:, :3] = 4
    fillable = np.ones(labels.shape, dtype=bool)
    fillable[0] = False
    out = fill_near(labels, fillable, reach_px=1)
    assert (out[1:, 3] == 4).all() and out[0, 3] == 0 and (out[:, 4:] == 0).all()
    assert (fill_near(labels, fillable, reach_px=0) == labels).all()
    with pytest.raises(ArgumentValueError, match="must be equal 2-D shapes"):
        fill_near(labels, fillable[:, :3], reach_px=1)


def test_unsplit_areas_keep_separated_parts_together():
    areas = np.zeros((6, 12), np.int32)
    areas[:, :3], areas[:, 6:9] = 7, 7
    split = relabel_areas(areas, np.ones(areas.shape), min_area=1, method="t")
    whole = relabel_areas(areas, np.ones(areas.shape), min_area=1, method="t", split=False)
    assert split.n_areas == 2 and whole.n_areas == 1


def test_weakest_link_is_the_least_similarity_a_group_was_joined_at():
    # 1-2 alike (cosine 1), 2-3 less (0.8 with the mean of 1 + 2); 4 apart from everything
    fragments = np.zeros((8, 40), np.int32)
    fragments[:, :8], fragments[:, 10:18], fragments[:, 20:28], fragments[:, 30:38] = 1, 2, 3, 4
    sums = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.8, 0.6, 0.0],
                     [0.0, 0.0, 1.0]])  # fmt: skip
    pairs, share, counts, _ = fragment_pairs(fragments, np.ones(fragments.shape), step_m=0.004)
    group, weakest = join_fragments(
        pairs, share, counts, sums, np.ones(5, dtype=bool), min_similarity=0.7, max_step_share=0.05
    )
    assert group[1] == group[2] == group[3] == 1 and group[4] == 4
    assert weakest[1] == pytest.approx(0.8)  # the 2-3 join, not the sure 1-2 one
    assert weakest[4] == 1.0  # joined nothing
    sure = link_confidence(weakest, 0.7)
    assert sure[1] == pytest.approx(0.5 + 0.5 * 0.1 / 0.3) and sure[4] == 1.0
    # a stricter joining stops before the doubtful link: 1 + 2 only, and sure
    group, weakest = join_fragments(
        pairs, share, counts, sums, np.ones(5, dtype=bool), min_similarity=0.9, max_step_share=0.05
    )
    assert group[3] == 3 and link_confidence(weakest, 0.9)[1] == pytest.approx(1.0)
    assert link_confidence(np.ones(3), 1.0).tolist() == [1.0, 1.0, 1.0]
    with pytest.raises(ArgumentValueError, match="weakest links must lie in"):
        link_confidence(np.array([0.5]), 0.7)


def test_a_joined_group_does_not_join_across_a_boundary_that_is_mostly_a_step():
    # fragment 3 (another item, one look with 1 and 2) lies over fragment 2 along its whole
    # length (a depth step) and touches fragment 1 only at one flat corner. Pair 1-3 alone is
    # flat; the boundary of the group 1 + 2 with 3 is mostly a step, so 3 stays apart.
    fragments = np.zeros((20, 20), np.int32)
    fragments[:10, :8], fragments[:10, 10:], fragments[12:, 10:] = 1, 2, 3
    depth = np.full(fragments.shape, 1.0)
    depth[10:, 8:] = 0.99  # 3 (and the edge zone beside it) 1 cm nearer the camera
    depth[10:12, :10] = 1.0
    fragments[12:, 4:8] = 3  # the corner of 3 that reaches 1 at one height
    depth[12:, 4:10] = 1.0
    pairs, share, counts, _ = fragment_pairs(fragments, depth, step_m=0.004)
    lookup = {tuple(p): (s, c) for p, s, c in zip(pairs.tolist(), share, counts, strict=True)}
    assert lookup[(1, 3)][0] <= 0.05 and lookup[(2, 3)][0] > 0.5 and lookup[(1, 2)][0] == 0.0
    sums = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    group, _ = join_fragments(
        pairs, share, counts, sums, np.ones(4, dtype=bool), min_similarity=0.9,
        max_step_share=0.05,
    )  # fmt: skip
    assert group[1] == group[2] == 1 and group[3] == 3
    # with a lax step share the whole boundary passes, and 3 joins too
    lax, _ = join_fragments(
        pairs, share, counts, sums, np.ones(4, dtype=bool), min_similarity=0.9,
        max_step_share=1.0,
    )  # fmt: skip
    assert lax[3] == 1


def _fold(step_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fragment 2 (a top layer) lies ``step_m`` over fragment 1 along half their boundary.

    Rows 0-7 are the top layer's free edge, lying on the lower one; along rows 8-15 (the fold
    edge) the depth does not jump. Returns (fragments, depth, feature sums: both one look).
    """
    fragments = np.zeros((16, 24), np.int32)
    fragments[:, :10], fragments[:, 12:] = 1, 2
    depth = np.full(fragments.shape, 1.0)
    depth[:8, 11:] = 1.0 - step_m
    return fragments, depth, np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.01]])


def test_fragment_pairs_give_the_mean_depth_gap_across_the_boundary():
    fragments, depth, _ = _fold(0.006)
    pairs, share, counts, gaps = fragment_pairs(fragments, depth, step_m=0.004)
    # pixel pairs across the free edge differ by 6 mm, those across the fold edge by none
    assert pairs.tolist() == [[1, 2]] and 0.3 < share[0] < 0.7
    assert gaps[0] == pytest.approx(0.006 * share[0])


def test_a_fold_joins_across_a_small_step_but_a_layer_on_a_thick_pile_does_not():
    everything = np.ones(3, dtype=bool)
    rules = {"min_similarity": 0.9, "max_step_share": 0.05, "fold_gap_m": 0.005}
    for step_m, joins in ((0.006, True), (0.03, False)):
        fragments, depth, sums = _fold(step_m)
        pairs, share, counts, gaps = fragment_pairs(fragments, depth, step_m=0.004)
        assert share[0] > 0.05  # a step: never joined without the fold rule
        plain, _ = join_fragments(pairs, share, counts, sums, everything, **rules)
        assert plain[2] == 2
        fold, weakest = join_fragments(
            pairs, share, counts, sums, everything, gaps=gaps, fold_similarity=0.99, **rules
        )
        assert bool(fold[2] == 1) is joins, step_m
    # two looks at a small step stay apart: the fold needs its own (stricter) similarity
    fragments, depth, sums = _fold(0.006)
    pairs, share, counts, gaps = fragment_pairs(fragments, depth, step_m=0.004)
    sums[2] = [1.0, 0.3]  # cosine 0.96: enough for a flat join, not for a fold
    apart, _ = join_fragments(
        pairs, share, counts, sums, everything, gaps=gaps, fold_similarity=0.99, **rules
    )
    assert apart[2] == 2
    with pytest.raises(ArgumentValueError, match="needs the pairs' depth gaps"):
        join_fragments(pairs, share, counts, sums, everything, fold_similarity=0.99, **rules)


def test_fill_upper_edges_gives_a_step_only_its_nearer_side_and_only_its_own_layer():
    # an upper item (left, 0.90 m) on a lower one (right, 0.91 m): columns 4 and 5 are the
    # step's two sides; the lower side keeps 0, and so does an upper pixel whose own layer
    # has no area (row 0's left part is unlabelled)
    depth = np.where(np.arange(10)[None, :] < 5, 0.90, 0.91) * np.ones((4, 1))
    labels = np.zeros((4, 10), np.int32)
    labels[:, :4], labels[:, 6:] = 1, 2
    labels[0, :4] = 0
    step = np.zeros(labels.shape, dtype=bool)
    step[:, 4:6] = True
    out = fill_upper_edges(labels, depth, step, step_m=0.004)
    assert (out[1:, 4] == 1).all() and (out[:, 5] == 0).all() and out[0, 4] == 0
    assert (out[~step] == labels[~step]).all()
    # only fillable pixels change, and a neighbour of another layer is never taken
    assert (fill_upper_edges(labels, depth, np.zeros_like(step), step_m=0.004) == labels).all()
    flat = fill_upper_edges(labels, np.full(depth.shape, 0.90), step, step_m=0.004)
    assert (flat[1:, 4] == 1).all() and (flat[1:, 5] == 2).all()  # no step: both sides fill
    with pytest.raises(ArgumentValueError, match="must be equal 2-D shapes"):
        fill_upper_edges(labels, depth[:, :3], step, step_m=0.004)


def test_fill_lower_edges_takes_the_own_layer_where_the_colour_agrees_with_it_not_the_top():
    # an upper item (left, 0.90 m, grey L 40) on a lower one (right, 0.91 m, L 60): columns 4
    # and 5 are the step's sides; column 5 (the farther side) is the lower item's colour in
    # rows 0-1, the upper item's in row 2 (its outline beyond the step), between in row 3
    depth = np.where(np.arange(10)[None, :] < 5, 0.90, 0.91) * np.ones((4, 1))
    lab = np.zeros((4, 10, 3))
    lab[:, :5, 0], lab[:, 5:, 0] = 40.0, 60.0
    lab[2, 5, 0], lab[3, 5, 0] = 40.0, 52.0
    labels = np.zeros((4, 10), np.int32)
    labels[:, :4], labels[:, 6:] = 1, 2
    step = np.zeros(labels.shape, dtype=bool)
    step[:, 4:6] = True
    out = fill_lower_edges(labels, depth, lab, step, step_m=0.004, delta_e=6.0)
    assert out[:, 5].tolist() == [2, 2, 0, 0]
    assert (out[:, 4] == 0).all()  # the nearer side is fill_upper_edges' job
    assert (out[~step] == labels[~step]).all()
    wide = fill_lower_edges(labels, depth, lab, step, step_m=0.004, delta_e=15.0)
    assert wide[:, 5].tolist() == [2, 2, 0, 2]  # within 15 and nearer its own layer's colour
    flat = fill_lower_edges(
        labels, np.full(depth.shape, 0.90), lab, step, step_m=0.004, delta_e=6.0
    )
    assert (flat == labels).all()  # no step: no farther side
    with pytest.raises(ArgumentValueError, match="must share one 2-D shape"):
        fill_lower_edges(labels, depth, lab[:, :3], step, step_m=0.004, delta_e=6.0)


def test_textured_groups_join_at_the_texture_similarity_and_plain_ones_do_not():
    # fragments 1, 2 (the two colours of a checked fabric, cosine 0.98) and 3, 4 (two parts of
    # a plain item at the same cosine): only the textured pair joins at 0.97 under 0.99
    fragments = np.zeros((8, 40), np.int32)
    fragments[:, :8], fragments[:, 10:18], fragments[:, 22:30], fragments[:, 32:40] = 1, 2, 3, 4
    angle = np.arccos(0.98)
    sums = np.array([[0, 0], [1, 0], [np.cos(angle), np.sin(angle)], [1, 0], [0, 0]], float)
    sums[4] = [np.cos(angle), np.sin(angle)]
    pairs, share, counts, _ = fragment_pairs(fragments, np.ones(fragments.shape), step_m=0.004)
    sizes = np.bincount(fragments.ravel(), minlength=5).astype(float)
    density = np.array([0.0, 0.6, 0.5, 0.1, 0.1])  # mean edge density per fragment
    textured = np.stack([density * sizes, sizes], axis=1)
    every = np.ones(5, dtype=bool)
    strict = {"min_similarity": 0.99, "max_step_share": 0.05}
    plain, _ = join_fragments(pairs, share, counts, sums, every, **strict)
    assert len(set(plain[1:].tolist())) == 4
    group, weakest = join_fragments(
        pairs, share, counts, sums, every, **strict, textured=textured, texture_similarity=0.97
    )
    assert group[1] == group[2] and group[3] != group[4]
    assert weakest[1] == 0.99  # a texture join counts as made at the joining's similarity
    # the densities must both reach texture_density
    dense, _ = join_fragments(
        pairs, share, counts, sums, every, **strict, textured=textured,
        texture_similarity=0.97, texture_density=0.55,
    )  # fmt: skip
    assert dense[1] != dense[2]
    # a texture similarity above the joining's never makes a textured join stricter
    lax = {"min_similarity": 0.9, "max_step_share": 0.05}
    loose, _ = join_fragments(
        pairs, share, counts, sums, every, **lax, textured=textured, texture_similarity=0.99
    )
    assert loose[1] == loose[2] and loose[3] == loose[4]
    with pytest.raises(ArgumentValueError, match="needs"):
        join_fragments(pairs, share, counts, sums, every, **strict, texture_similarity=0.97)


def test_textured_groups_of_one_colour_mixture_join_whatever_their_similarity():
    # 1, 2: the two colours' checks of one fabric (cosine 0.9, the same mixture around them);
    # 3, 4: two checked fabrics at the same cosine whose mixtures differ by Delta E 10
    fragments = np.zeros((8, 40), np.int32)
    fragments[:, :8], fragments[:, 10:18], fragments[:, 22:30], fragments[:, 32:40] = 1, 2, 3, 4
    angle = np.arccos(0.9)
    sums = np.array([[0, 0], [1, 0], [np.cos(angle), np.sin(angle)], [1, 0], [0, 0]], float)
    sums[4] = [np.cos(angle), np.sin(angle)]
    pairs, share, counts, _ = fragment_pairs(fragments, np.ones(fragments.shape), step_m=0.004)
    sizes = np.bincount(fragments.ravel(), minlength=5).astype(float)
    textured = np.stack([0.6 * sizes, sizes], axis=1)
    mix = np.array([[0, 0, 0], [50, 10, 10], [51, 10, 10], [50, 10, 10], [60, 10, 10]], float)
    mixtures = mix * sizes[:, None]
    every = np.ones(5, dtype=bool)
    strict = {"min_similarity": 0.99, "max_step_share": 0.05, "textured": textured}
    group, weakest = join_fragments(
        pairs, share, counts, sums, every, **strict, mixtures=mixtures, mixture_delta_e=6.0
    )
    assert group[1] == group[2] and group[3] != group[4]
    assert weakest[1] == 0.99  # counted as made at the joining's similarity
    none, _ = join_fragments(pairs, share, counts, sums, every, **strict)
    assert len(set(none[1:].tolist())) == 4
    # plain fragments (edge density under texture_density) never join on their mixture
    plain = {**strict, "textured": np.stack([0.1 * sizes, sizes], axis=1)}
    apart, _ = join_fragments(
        pairs, share, counts, sums, every, **plain, mixtures=mixtures, mixture_delta_e=6.0
    )
    assert len(set(apart[1:].tolist())) == 4
    with pytest.raises(ArgumentValueError, match="summed mixtures"):
        join_fragments(pairs, share, counts, sums, every, **strict, mixture_delta_e=6.0)


def test_local_colours_mix_a_stripes_two_colours():
    lab = np.zeros((20, 40, 3), np.float32)
    lab[..., 0] = np.where((np.arange(40) // 4) % 2 == 0, 20.0, 80.0)[None, :]
    cloth = np.ones((20, 40), dtype=bool)
    cloth[:, 36:] = False
    mixed = local_colours(lab, cloth, radius_px=4)
    # a 9-px square over stripes 4 px wide: about half of each colour at every pixel
    inside = mixed[4:16, 8:28, 0]
    assert np.abs(inside - 50.0).max() <= 60.0 / 9 + 1e-4 and inside.std() > 0
    assert (np.abs(lab[4:16, 8:28, 0] - 50.0) == 30.0).all()  # the pixels themselves are not
    # pixels off the cloth are not averaged in: next to them only the cloth's stripe counts
    assert mixed[10, 35, 0] != local_colours(lab, np.ones_like(cloth), radius_px=4)[10, 35, 0]
    with pytest.raises(ArgumentValueError, match="must be"):
        local_colours(lab[:, :10], cloth, radius_px=4)


def test_mixture_joins_across_a_step_only_when_asked():
    fragments = np.zeros((8, 20), np.int32)
    fragments[:, :8], fragments[:, 10:18] = 1, 2
    depth = np.where(fragments == 2, 0.90, 0.92)  # a 2 cm step between them
    angle = np.arccos(0.5)
    sums = np.array([[0, 0], [1, 0], [np.cos(angle), np.sin(angle)]], float)
    pairs, share, counts, gaps = fragment_pairs(fragments, depth, step_m=0.004)
    sizes = np.bincount(fragments.ravel(), minlength=3).astype(float)
    mixture = {
        "textured": np.stack([0.6 * sizes, sizes], axis=1),
        "mixtures": np.array([[0, 0, 0], [50, 10, 10], [51, 10, 10]], float) * sizes[:, None],
        "mixture_delta_e": 6.0,
    }
    every = np.ones(3, dtype=bool)
    strict = {"min_similarity": 0.99, "max_step_share": 0.05, "gaps": gaps}
    flat_only, _ = join_fragments(pairs, share, counts, sums, every, **strict, **mixture)
    assert flat_only[1] != flat_only[2]
    across, _ = join_fragments(
        pairs, share, counts, sums, every, **strict, **mixture, mixture_steps=True
    )
    assert across[1] == across[2]


def test_fragment_pairs_reach_beyond_the_image_finds_what_lies_within_it():
    fragments = np.zeros((6, 40), np.int32)
    fragments[:, :8], fragments[:, 16:24] = 1, 2
    pairs, _, counts, _ = fragment_pairs(fragments, np.full(fragments.shape, 0.9), step_m=0.004,
                                         reach_px=12)  # fmt: skip
    assert pairs.tolist() == [[1, 2]] and counts[0] > 0


def _plain_item_and_a_piece(piece_rgb) -> tuple[np.ndarray, np.ndarray]:
    """Fragment 1: a plain item of 60 x 55 px (Lab of one blue); 2: a 20 x 15-px piece beside it.

    Returns (fragments, lab) with the piece in ``piece_rgb`` (uint8 triple).
    """
    from graphcloth.segment.regions import cielab

    rgb = np.zeros((70, 80, 3), np.uint8)
    fragments = np.zeros((70, 80), np.int32)
    rgb[5:65, 5:60], fragments[5:65, 5:60] = (60, 90, 170), 1
    rgb[20:40, 61:76], fragments[20:40, 61:76] = piece_rgb, 2
    return fragments, cielab(rgb)


def test_piece_mismatch_keeps_a_small_piece_of_another_colour_off_a_plain_item():
    from graphcloth.segment.mixtures import PIECE_PARTNER_PX, colour_moments, piece_mismatch

    fragments, lab = _plain_item_and_a_piece((200, 60, 40))  # a red piece: far in colour
    moments = colour_moments(fragments, lab, 3)
    assert moments[1, 3] == 3300 >= PIECE_PARTNER_PX and moments[2, 3] == 300
    # the squared norms are the sums of the pixels' own, not of their mean
    assert moments[1, 4] == pytest.approx(3300 * float(lab[30, 30] @ lab[30, 30]), rel=1e-9)
    assert piece_mismatch(moments[1], moments[2], piece_px=1024, delta_e=10.0)
    assert piece_mismatch(moments[2], moments[1], piece_px=1024, delta_e=10.0)  # either order
    assert not piece_mismatch(moments[1], moments[2], piece_px=300, delta_e=10.0)  # not small
    near, near_lab = _plain_item_and_a_piece((70, 100, 180))  # a shade of the item's blue
    close = colour_moments(near, near_lab, 3)
    assert not piece_mismatch(close[1], close[2], piece_px=1024, delta_e=10.0)
    # a large group of two colours (a pattern) is not single-coloured: no test
    striped = lab.copy()
    striped[5:65:4, 5:60] = lab[30, 68]
    two = colour_moments(fragments, striped, 3)
    assert not piece_mismatch(two[1], two[2], piece_px=1024, delta_e=10.0)
    # nor when the larger group is small itself
    assert not piece_mismatch(moments[2], moments[2], piece_px=1024, delta_e=10.0)


def test_piece_test_stops_only_the_look_join_of_a_far_coloured_piece():
    from graphcloth.segment.mixtures import colour_moments

    fragments, lab = _plain_item_and_a_piece((200, 60, 40))
    pairs, share, counts, _ = fragment_pairs(fragments, np.ones(fragments.shape), step_m=0.004)
    sums = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.01]])  # one look: cosine ~1
    everything = np.ones(3, dtype=bool)
    lax = {"min_similarity": 0.9, "max_step_share": 0.05}
    joined, _ = join_fragments(pairs, share, counts, sums, everything, **lax)
    assert joined[1] == joined[2]
    moments = colour_moments(fragments, lab, 3)
    kept, _ = join_fragments(
        pairs, share, counts, sums, everything, colours=moments, piece_px=1024, **lax
    )
    assert kept[1] != kept[2]
    # a piece of the item's own shade still joins
    near, near_lab = _plain_item_and_a_piece((70, 100, 180))
    shade, _ = join_fragments(
        pairs, share, counts, sums, everything, colours=colour_moments(near, near_lab, 3),
        piece_px=1024, **lax,
    )  # fmt: skip
    assert shade[1] == shade[2]
    # the same far piece joins where the test's colour distance is wider than the gap
    wide, _ = join_fragments(
        pairs, share, counts, sums, everything, colours=moments, piece_px=1024,
        piece_delta_e=200.0, **lax,
    )  # fmt: skip
    assert wide[1] == wide[2]
    with pytest.raises(ArgumentValueError, match="piece_px needs"):
        join_fragments(pairs, share, counts, sums, everything, piece_px=1024, **lax)
    with pytest.raises(ArgumentValueError, match="piece_px"):
        join_fragments(pairs, share, counts, sums, everything, colours=moments, piece_px=0, **lax)
