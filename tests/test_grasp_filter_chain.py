"""The bin-picking filter chain on hand-made depth maps."""

import numpy as np
import pytest

from graphcloth.grasp import GraspError, filter_points, grasp_filter_chain


def _square() -> tuple[np.ndarray, np.ndarray]:
    area = np.zeros((50, 50), bool)
    area[10:40, 10:40] = True
    rows, cols = np.mgrid[0:50, 0:50]
    depth = (1.0 - 0.0005 * cols).astype(np.float32)  # a gentle slope: distinct heights
    return area, depth


def test_box_edge_band_is_dropped():
    area, depth = _square()
    kept = filter_points(area, depth, edge_margin=0.2, height_percentiles=(0, 100)).kept
    assert not kept[10:16, :].any() and not kept[:, 10:16].any()  # 0.2 * 30 px = 6 px bands
    assert kept[16:34, 16:34].all()


def test_points_near_a_failed_grasp_and_other_areas_are_dropped():
    area, depth = _square()
    others = np.zeros_like(area)
    others[10:40, 40:45] = True
    result = filter_points(
        area,
        depth,
        edge_margin=0.0,
        height_percentiles=(0, 100),
        failed=[(25.0, 25.0)],
        failed_radius=5.0,
        others=others,
        other_margin=3.0,
    )
    assert not result.kept[20:31, 25].any() and result.kept[19, 25] and result.kept[31, 25]
    assert not result.kept[:, 37:40].any() and result.kept[25, 36]
    assert [name for name, _ in result.remaining] == [
        "depth",
        "box_edge",
        "height",
        "others",
        "failed",
        "obstacle",
    ]
    # The grasp moves off the failed point (the centre) but stays near it.
    best = grasp_filter_chain(area, depth, edge_margin=0.0, failed=[(24.5, 24.5)]).best
    assert 10.0 - 1e-9 <= np.hypot(best.xy[0] - 24.5, best.xy[1] - 24.5) <= 12.0


def test_height_percentiles_and_invalid_depth():
    area, depth = _square()
    depth[20, 20] = np.nan
    depth[30, 30] = 0.5  # a spike far above the rest
    kept = filter_points(area, depth, edge_margin=0.0, height_percentiles=(0, 99)).kept
    assert not kept[20, 20] and not kept[30, 30] and kept[25, 25]


def test_obstacle_as_mask_and_as_callable():
    area, depth = _square()
    wall = np.zeros_like(area)
    wall[:, :20] = True
    everything = {"edge_margin": 0.0, "height_percentiles": (0.0, 100.0)}
    kept = filter_points(area, depth, obstacle=wall, obstacle_margin=2.0, **everything).kept
    assert not kept[:, :22].any() and kept[25, 22]  # the wall ends at x = 19, plus 2 px

    def right_half_collides(xy, z):
        return xy[:, 0] >= 25

    kept = filter_points(area, depth, obstacle=right_half_collides, **everything).kept
    assert not kept[:, 25:].any() and kept[25, 24]


def test_a_filter_that_empties_the_area_is_named():
    area, depth = _square()
    with pytest.raises(GraspError, match="'failed' removed every remaining point"):
        grasp_filter_chain(area, depth, failed=[(25.0, 25.0)], failed_radius=100.0)
    with pytest.raises(GraspError, match="'obstacle'"):
        grasp_filter_chain(area, depth, obstacle=np.ones_like(area))
    with pytest.raises(GraspError, match="edge_margin"):
        filter_points(area, depth, edge_margin=0.5)
    with pytest.raises(GraspError, match="height_percentiles"):
        filter_points(area, depth, height_percentiles=(90, 10))


def _two_items() -> tuple[np.ndarray, np.ndarray, list]:
    """A hand-made cart: the floor at depth 1.0 m, a low item (left) and a high one (right)."""
    from graphcloth.grasp.filter_chain import Box

    depth = np.full((60, 80), 1.0, np.float32)
    low = np.zeros(depth.shape, bool)
    low[10:50, 5:35] = True
    high = np.zeros(depth.shape, bool)
    high[15:45, 40:75] = True
    depth[low] = 0.95
    depth[high] = 0.90
    return (
        depth,
        np.where(depth > 0, -depth, np.nan),
        [Box.around(low, label=1), Box.around(high, label=2)],
    )


def test_boxes_topmost_first_and_the_chain_drops_box_edges_and_the_failed_grasp():
    from graphcloth.grasp.box_grasps import box_heights, grasp_boxes, order_boxes
    from graphcloth.grasp.filter_chain import filter_points

    depth, heights, boxes = _two_items()
    assert np.allclose(box_heights(boxes, heights), [-0.95, -0.90])
    assert order_boxes(boxes, heights) == [1, 0]
    everything = {"height_percentiles": (0.0, 100.0), "other_margin": 0.0}
    box = boxes[1]  # columns 40..74, rows 15..44: 35 x 30 px
    kept = filter_points(
        box.pixels(depth.shape), depth, box=box, edge_margin=0.2, heights=heights,
        failed=[(57.0, 30.0)], failed_radius=4.0, **everything,
    ).kept  # fmt: skip
    # bands of 0.2 x 35 = 7 px left and right, 0.2 x 30 = 6 px top and bottom
    assert not kept[:, 40:47].any() and not kept[:, 68:75].any()
    assert not kept[15:21].any() and not kept[39:45].any()
    assert kept[25, 48] and kept[25, 67] and kept[21, 50] and kept[38, 50]
    # the failed grasp's disc is gone, its surroundings kept
    assert not kept[30, 54:61].any() and not kept[27:34, 57].any()
    assert kept[30, 52] and kept[30, 62] and kept[25, 57]
    chosen = grasp_boxes(boxes, depth, heights=heights, edge_margin=0.2, **everything)
    assert chosen.box == 1 and chosen.order == (1, 0) and chosen.skipped == ()
    x, y = chosen.points.best.xy
    assert 47 <= x <= 67 and 21 <= y <= 38


def test_a_box_emptied_by_a_filter_passes_to_the_next_box():
    from graphcloth.grasp.box_grasps import GraspError, grasp_boxes

    depth, heights, boxes = _two_items()
    # the top box's only point is its centre: a failed grasp there empties it
    chosen = grasp_boxes(
        boxes, depth, heights=heights, edge_margin=0.2, height_percentiles=(0.0, 100.0),
        failed=[(57.0, 30.0)], failed_radius=30.0,
    )  # fmt: skip
    assert chosen.box == 0 and chosen.order == (1, 0)
    assert chosen.skipped[0][0] == 1 and "'failed'" in chosen.skipped[0][1]
    assert chosen.points.best.xy[0] < 35
    with pytest.raises(GraspError, match="no box keeps a grasp point"):
        grasp_boxes(boxes, depth, heights=heights, failed=[(40.0, 30.0)], failed_radius=60.0)
    with pytest.raises(GraspError, match="sets 'others' itself"):
        grasp_boxes(boxes, depth, others=np.zeros(depth.shape, bool))
