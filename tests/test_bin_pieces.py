"""One garment segmented into pieces: the pieces meet without a height step and the filter
chain's ``others`` filter no longer empties them; an item lying on another stays apart."""

import numpy as np
import pytest

from graphcloth.grasp.base import GraspError
from graphcloth.grasp.box_grasps import grasp_boxes
from graphcloth.grasp.filter_chain import Box
from graphcloth.pipeline.bin_pieces import border_steps, piece_groups
from robots.checks import ArgumentValueError

SHAPE = (40, 90)


def _strips(heights: np.ndarray, edges=(0, 30, 60, 90)) -> list[Box]:
    """Boxes over column strips [edges[k], edges[k+1]) of every row."""
    boxes = []
    for k, (a, b) in enumerate(zip(edges[:-1], edges[1:], strict=True)):
        mask = np.zeros(SHAPE, bool)
        mask[:, a:b] = True
        boxes.append(Box.around(mask, label=k + 1))
    return boxes


def _garment_in_pieces():
    """A garment (columns 0-59) sloping gently from 10 to 16 mm, split into two boxes at
    column 30; a second garment (columns 60-89) lying a layer (6 mm) above it."""
    heights = np.empty(SHAPE)
    heights[:, :60] = np.linspace(0.010, 0.016, 60)
    heights[:, 60:] = 0.022
    return heights, _strips(heights)


def test_pieces_without_a_step_are_one_group_and_a_covering_item_is_another():
    heights, boxes = _garment_in_pieces()
    groups = piece_groups(boxes, heights, step=0.003)
    assert groups[0] == groups[1] != groups[2]
    contact, stepped = border_steps(boxes, heights, step=0.003, reach=2)
    # boxes 0 and 2 do not touch; 1 and 2 meet along a step (every border pixel)
    assert contact[0, 2] == contact[2, 0] == 0
    assert contact[1, 2] > 0 and stepped[1, 2] == contact[1, 2]
    assert contact[0, 1] > 0 and stepped[0, 1] == 0
    # a wrinkle (2 mm) is no step; a layer's step (6 mm) between the pieces parts them
    # (box 1 then meets box 2 level: the two join there)
    heights[:, 30:60] += 0.002
    groups = piece_groups(boxes, heights, step=0.003)
    assert groups[0] == groups[1]
    heights[:, 30:60] += 0.004
    groups = piece_groups(boxes, heights, step=0.003)
    assert groups[0] != groups[1] == groups[2]
    # a border shorter than min_pixels does not join
    heights, boxes = _garment_in_pieces()
    assert len(set(piece_groups(boxes, heights, step=0.003, min_pixels=10_000))) == 3


def test_grouped_pieces_keep_grasp_points_that_the_others_filter_took():
    # the last garment in the cart, Felzenszwalb's three narrow pieces of it (as on held-out
    # cart 110): every piece point is within other_margin of another piece
    heights = np.full(SHAPE, 0.012)
    boxes = _strips(heights, edges=(30, 36, 42, 48))
    depth = 1.0 - heights
    filters = dict(other_margin=8.0, edge_margin=0.0)
    with pytest.raises(GraspError, match="'others' removed every remaining point"):
        grasp_boxes(boxes, depth, heights=heights, **filters)
    groups = piece_groups(boxes, heights, step=0.003)
    assert len(set(groups)) == 1
    chosen = grasp_boxes(boxes, depth, heights=heights, groups=groups, **filters)
    assert chosen.skipped == ()
    # a piece of another item beside them still keeps its margin
    heights[:, 48:54] = 0.020
    boxes = _strips(heights, edges=(30, 36, 42, 48, 54))
    depth = 1.0 - heights
    groups = piece_groups(boxes, heights, step=0.003)
    assert groups[3] != groups[2]
    chosen = grasp_boxes(
        boxes, depth, heights=heights, groups=groups, order=[3, 0, 1, 2], **filters
    )
    assert chosen.box == 0 and chosen.skipped[0][0] == 3 and "'others'" in chosen.skipped[0][1]


def test_bad_inputs_are_refused():
    heights, boxes = _garment_in_pieces()
    with pytest.raises(ArgumentValueError, match="heights"):
        piece_groups(boxes, heights[0], step=0.003)
    with pytest.raises(ArgumentValueError, match="step_share"):
        piece_groups(boxes, heights, step=0.003, step_share=1.5)
    with pytest.raises(ArgumentValueError, match="mask"):
        piece_groups([Box(0, 0, 3, 3)], heights, step=0.003)
    with pytest.raises(GraspError, match="groups"):
        grasp_boxes(boxes, 1.0 - heights, heights=heights, groups=[0, 0])
    assert piece_groups([], heights, step=0.003).shape == (0,)


class _Strips:
    """A segmentation that cuts the image into 6-pixel columns: one garment in pieces."""

    name = "strips"

    def segment(self, rgb, depth):
        from graphcloth.segment.interface import Segmentation

        columns = np.arange(rgb.shape[1]) // 6 + 1
        labels = np.broadcast_to(columns, rgb.shape[:2]).astype(np.int32)
        count = int(labels.max())
        return Segmentation(labels, np.ones(count), "strips")


def test_join_pieces_picks_the_last_garment_its_pieces_would_have_left():
    """One garment cut into strips narrower than the others margin: without join_pieces no
    box keeps a point and the episode stops before a pick; with it the garment is picked
    (one scene, one pick)."""
    from dataclasses import replace

    from graphcloth.pipeline.bin_config import BinPickConfig
    from graphcloth.pipeline.bin_picking import run_bin_pick_episode
    from graphcloth.pipeline.bin_scene import BinScene

    config = BinPickConfig(
        items=1, image_size=(160, 120), video_size=(96, 72), max_picks=1, seed=0,
        rest_cap_s=1.5, motion="planner", min_box_px=20, join_pieces=False,
    )  # fmt: skip
    with BinScene(config) as scene:
        stopped = run_bin_pick_episode(scene, segmenter=_Strips(), rng=1)
        assert stopped.picks == [] and "'others' removed every" in stopped.episode.stopped
        assert scene.in_cart().all()
        scene.config = replace(config, join_pieces=True)
        result = run_bin_pick_episode(scene, segmenter=_Strips(), rng=1)
    (pick,) = result.picks
    assert pick.pieces is not None and len(set(pick.pieces)) < pick.boxes
    assert pick.success and result.items_left == 0
    assert result.scores()["pieces_choices"] == 1 and stopped.scores()["pieces_choices"] == 0
