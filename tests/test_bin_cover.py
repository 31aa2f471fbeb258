"""The cover test of bin picking on hand-made height maps, the free-first order, and the
filter chain trying boxes in that order."""

import numpy as np
import pytest

from graphcloth.grasp.base import GraspError
from graphcloth.grasp.box_grasps import grasp_boxes
from graphcloth.grasp.filter_chain import Box
from graphcloth.pipeline.bin_cover import covered_boxes, free_first_order
from robots.checks import ArgumentValueError

SHAPE = (40, 60)


def _two_items(upper_step: float):
    """Item A fills the left 40 columns at 10 mm; item B overlaps its right end as columns
    30-59, ``upper_step`` m higher than A. What is seen of A is columns 0-29."""
    heights = np.full(SHAPE, 0.010)
    heights[:, 30:] += upper_step
    seen_a = np.zeros(SHAPE, bool)
    seen_a[:, :30] = True
    seen_b = ~seen_a
    return heights, [Box.around(seen_a, label=1), Box.around(seen_b, label=2)]


def test_an_item_another_lies_on_is_covered_and_tried_last():
    # B lies on A one layer (6 mm) higher: A is covered, B is not
    heights, boxes = _two_items(0.006)
    cloth = np.ones(SHAPE, bool)
    covered = covered_boxes(boxes, cloth, heights, step=0.003)
    assert covered.tolist() == [True, False]
    # A's mean height is the lower, so B is first either way; flip the heights: A on top of
    # everything except along its border with B, where B is higher
    heights[:, :28] = 0.030
    assert covered_boxes(boxes, cloth, heights, step=0.003).tolist() == [True, False]
    assert free_first_order(boxes, heights, np.array([True, False])) == [1, 0]
    assert free_first_order(boxes, heights, np.array([False, False])) == [0, 1]


def test_level_neighbours_and_short_borders_are_not_covers():
    heights, boxes = _two_items(0.002)  # a step below half the layer spacing: a wrinkle
    cloth = np.ones(SHAPE, bool)
    assert not covered_boxes(boxes, cloth, heights, step=0.003).any()
    # a higher neighbour along 3 pixels of border only, with 5 needed
    heights, boxes = _two_items(0.0)
    heights[:3, 30:] += 0.006
    assert not covered_boxes(boxes, cloth, heights, step=0.003, reach=1, min_pixels=5).any()
    assert covered_boxes(boxes, cloth, heights, step=0.003, reach=1, min_pixels=3)[0]
    # the higher pixels do not count where they are no cloth (a wall)
    heights, boxes = _two_items(0.006)
    cloth = np.zeros(SHAPE, bool)
    cloth[:, :30] = True
    assert not covered_boxes(boxes, cloth, heights, step=0.003).any()


def test_covered_boxes_refuses_bad_inputs():
    heights, boxes = _two_items(0.006)
    with pytest.raises(ArgumentValueError, match="heights"):
        covered_boxes(boxes, np.ones((3, 3), bool), heights, step=0.003)
    with pytest.raises(ArgumentValueError, match="step"):
        covered_boxes(boxes, np.ones(SHAPE, bool), heights, step=0.0)
    with pytest.raises(ArgumentValueError, match="no mask"):
        covered_boxes([Box(0, 0, 5, 5)], np.ones(SHAPE, bool), heights, step=0.003)
    with pytest.raises(ArgumentValueError, match="one flag per box"):
        free_first_order(boxes, heights, np.array([True]))


def test_grasp_boxes_tries_the_boxes_in_the_order_given():
    heights, boxes = _two_items(0.006)
    depth = 1.0 - heights
    options = dict(heights=heights, other_margin=2.0, failed=[])
    assert grasp_boxes(boxes, depth, **options).box == 1  # topmost first
    chosen = grasp_boxes(boxes, depth, order=[0, 1], **options)
    assert chosen.box == 0 and chosen.order == (0, 1)
    with pytest.raises(GraspError, match="each of the 2 boxes once"):
        grasp_boxes(boxes, depth, order=[0, 0], **options)
