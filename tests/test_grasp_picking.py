"""plan_picks: a label image and its depth to an ordered pick plan."""

import numpy as np
import pytest

from graphcloth.grasp import GraspError, plan_picks
from planners.task.pick import Place
from robots.camera import overhead_camera

PLACE = Place((0.7, -0.6, 0.2))


def _view():
    labels = np.zeros((120, 160), np.int32)
    labels[10:60, 10:70] = 3
    labels[40:110, 80:150] = 5
    labels[100:104, 10:14] = 7  # 16 px: below min_pixels
    depth = np.full((120, 160), 1.30, np.float32)
    depth[labels == 3], depth[labels == 5] = 1.27, 1.24
    return labels, depth, overhead_camera((0.8, 0.0, 0.0), 1.3, width=160, height=120)


@pytest.mark.parametrize("graph", ["skeleton", "contour", "none"])
def test_plan_picks_orders_areas_and_attaches_nodes(graph):
    labels, depth, camera = _view()
    result = plan_picks(
        labels, depth, camera=camera, place=PLACE, strategy="chamfer", graph=graph, min_pixels=50
    )
    assert [step.area for step in result.plan.steps] == [5, 3]
    for step in result.plan.steps:
        x, y = (int(c) for c in step.pick.xy)
        assert labels[y, x] == step.area
        if graph == "none":
            assert step.pick.node == -1 and not result.graphs
        else:
            pos = result.graphs[step.area].nodes[step.pick.node]["pos"]
            assert np.hypot(pos[0] - x, pos[1] - y) <= 5.0


def test_an_area_in_two_pieces_gets_the_graph_of_the_piece_it_is_grasped_on():
    labels, depth, camera = _view()
    labels[10:60, 10:20] = 0
    labels[10:60, 38:42] = 0  # area 3 in two pieces: x 20..37 and the wider x 42..69
    result = plan_picks(labels, depth, camera=camera, place=PLACE, strategy="chamfer")
    graph = result.graphs[3]
    xs = [pos[0] for _, pos in graph.nodes(data="pos")]
    assert min(xs) >= 42 - 1e-9  # every node on the grasped piece
    step = next(step for step in result.plan.steps if step.area == 3)
    assert step.pick.xy[0] >= 42


def test_plan_picks_errors_name_what_is_wrong():
    labels, depth, camera = _view()
    with pytest.raises(ValueError, match="graph must be one of"):
        plan_picks(labels, depth, camera=camera, place=PLACE, graph="tree")
    with pytest.raises(ValueError, match="no area has 100000 pixels"):
        plan_picks(labels, depth, camera=camera, place=PLACE, min_pixels=100_000)
    with pytest.raises(GraspError, match="area 3"):  # flat areas: no wrinkle window
        plan_picks(labels, depth, camera=camera, place=PLACE, strategy="wrinkles")
