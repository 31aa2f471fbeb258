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
