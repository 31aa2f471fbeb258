"""Pick corrections in a garment's frame: leaves joined across the garment, legs told apart
along the skeleton, cap sleeves' cuffs, long sleeves' forks."""

import networkx as nx
import numpy as np

from graphcloth.frame_geometry import add_leaf
from graphcloth.graphs import skeleton_graph
from graphcloth.limb_picks import sleeves_at_cuffs
from planners.task import fold_plan
from planners.task.fold_bottoms import _legs, legs_fold_plan
from planners.task.plan import Plan, Step, Target


def _graph(nodes: dict[int, tuple[tuple[float, float], str]], edges) -> nx.Graph:
    graph = nx.Graph(image_size=(200, 200), kind="skeleton")
    for n, (pos, kind) in nodes.items():
        graph.add_node(n, pos=pos, kind=kind)
    for a, b in edges:
        pa, pb = np.asarray(nodes[a][0]), np.asarray(nodes[b][0])
        graph.add_edge(
            a,
            b,
            path=[pa.astype(int).tolist(), pb.astype(int).tolist()],
            length=float(np.linalg.norm(pa - pb)),
        )
    return graph


def test_an_added_leaf_joins_a_node_it_reaches_across_the_garment_not_one_across_a_gap():
    # Two bars joined on the left: the top bar's end (node 1) is nearest the new leaf's
    # point on the bottom bar, but the straight line to it crosses the gap between them.
    mask = np.zeros((100, 100), bool)
    mask[10:30, 10:90] = mask[50:70, 10:90] = mask[10:70, 10:30] = True
    nodes = {
        0: ((20.0, 40.0), "junction"),
        1: ((85.0, 20.0), "leaf"),
        2: ((40.0, 60.0), "inner"),
        3: ((20.0, 15.0), "leaf"),
    }
    graph = _graph(nodes, [(0, 1), (0, 2), (0, 3)])
    new = add_leaf(graph, np.array([85.0, 55.0]), mask)
    assert list(graph.neighbors(new)) == [2]
    assert graph.nodes[1]["kind"] == "leaf"  # the top bar's end is still a leaf


def test_a_leg_swung_across_the_middle_keeps_its_fork_with_its_leg():
    # Up is -y; the crotch junction is at (100, 100). The left leg's cuff fork (20, 190),
    # (60, 190) hangs from (40, 170); the right leg swung in ends at (105, 195) alone. By
    # the middle of the span (62.5) the fork's inner corner would join the right leg.
    nodes = {
        0: ((100.0, 20.0), "leaf"),
        1: ((100.0, 100.0), "junction"),
        2: ((40.0, 170.0), "junction"),
        3: ((20.0, 190.0), "leaf"),
        4: ((63.0, 190.0), "leaf"),
        5: ((105.0, 195.0), "leaf"),
        6: ((140.0, 20.0), "leaf"),
        7: ((100.0, 40.0), "junction"),
    }
    graph = _graph(nodes, [(0, 7), (6, 7), (7, 1), (1, 2), (2, 3), (2, 4), (1, 5)])
    frame = {n: np.asarray(graph.nodes[n]["pos"]) for n in graph}
    assert _legs(graph, frame) == ([3, 4], [5])
    plan = legs_fold_plan(graph, "trousers")
    assert [plan.steps[0].pick.node, plan.steps[0].place.node] == [3, 5]


def test_a_cap_sleeve_picked_at_its_stubs_corner_moves_to_the_cuffs_middle():
    # Up is -y. A body 60-140 x 40-180 with a cap sleeve 40-60 x 40-70 on the left: its
    # cuff is the edge x = 40, middle (40, 55). The pick sits at the stub's neck-side
    # corner (58, 41); the right sleeve's pick is its cuff's middle already.
    mask = np.zeros((200, 200), bool)
    mask[40:180, 60:140] = True
    mask[40:70, 40:60] = mask[40:70, 140:160] = True
    skeleton = skeleton_graph(mask)
    step = Step(Target(0, (58.0, 41.0)), Target(1, (100.0, 60.0)))
    right = Step(Target(0, (159.0, 55.0)), Target(1, (100.0, 60.0)))
    hems = (Step(Target(0, (61.0, 178.0)), Target(1, (100, 60))),) * 2
    plan = Plan("fold", "short-sleeve-top", (200, 200), (step, right, *hems))
    graph, moved = sleeves_at_cuffs(skeleton, plan, mask, (0.0, -1.0))
    pick = moved.steps[0].pick
    assert abs(pick.xy[0] - 40) <= 1.5 and abs(pick.xy[1] - 55) <= 3.0
    assert graph.nodes[pick.node]["kind"] == "leaf" and moved.steps[0].place == step.place
    assert moved.steps[1] == right and moved.steps[2:] == plan.steps[2:]


def test_a_long_sleeve_swung_past_the_hem_leaves_its_fork_corner_out_of_the_hem():
    # Up is -y. The left sleeve hangs down past the hem: its cuff fork ends at (30, 195)
    # (the sleeve's end, lowest) and (42, 188); the hem corner on the left is (60, 170).
    nodes = {
        0: ((100.0, 30.0), "leaf"),
        1: ((100.0, 100.0), "junction"),
        2: ((36.0, 180.0), "junction"),
        3: ((30.0, 195.0), "leaf"),
        4: ((42.0, 188.0), "leaf"),
        5: ((60.0, 170.0), "leaf"),
        6: ((180.0, 60.0), "leaf"),
        7: ((140.0, 170.0), "leaf"),
        8: ((70.0, 40.0), "leaf"),
    }
    edges = [(0, 1), (1, 2), (2, 3), (2, 4), (1, 5), (1, 6), (1, 7), (1, 8)]
    plan = fold_plan(_graph(nodes, edges), category="long-sleeve-top")
    assert plan.steps[0].pick.node == 3
    assert plan.steps[2].pick.node == 5
