"""Limbs swung out of their mirror's place, long sleeves swung down along the body, hem picks."""

import networkx as nx
import numpy as np

from graphcloth.swung_limbs import swung_limbs
from planners.task import fold_plan


def _star(ends: dict[int, tuple[float, float]], centre=(100.0, 100.0)) -> nx.Graph:
    """A skeleton graph: a junction (node 0) at ``centre`` and one straight branch to each
    leaf of ``ends`` (node -> (x, y) pixels), plus a short stub so node 0 is a junction."""
    graph = nx.Graph(image_size=(200, 200), kind="skeleton")
    graph.add_node(0, pos=centre, kind="junction")
    for node, xy in ends.items():
        graph.add_node(node, pos=xy, kind="leaf")
        length = float(np.hypot(xy[0] - centre[0], xy[1] - centre[1]))
        graph.add_edge(0, node, path=[list(map(int, centre)), list(map(int, xy))], length=length)
    return graph


def test_two_limb_long_ends_off_their_mirrors_on_opposite_sides_are_swung():
    # Left sleeve end at (40, 90); the right one swung down to (150, 140). Each lies near
    # the other's mirror image across x = 100 (about 20 px), both branches ~60 px long.
    graph = _star({1: (40.0, 90.0), 2: (150.0, 140.0), 3: (100.0, 160.0)})
    off = {
        1: (np.array([160.0, 90.0]), np.array([150.0, 100.0]), 1.0),
        2: (np.array([50.0, 140.0]), np.array([60.0, 130.0]), -1.0),
    }
    assert swung_limbs(graph, off, size=100.0) == {1, 2}


def test_a_stub_folded_under_is_no_swung_limb():
    # The right sleeve folded under: a 12 px stub, whose branch is far shorter than the
    # left sleeve's, so the left end's missing mirror is a part folded under.
    graph = _star({1: (40.0, 90.0), 2: (112.0, 96.0), 3: (100.0, 160.0)})
    off = {
        1: (np.array([160.0, 90.0]), np.array([115.0, 95.0]), 1.0),
        2: (np.array([88.0, 96.0]), np.array([90.0, 96.0]), -1.0),
    }
    assert swung_limbs(graph, off, size=100.0) == set()


def test_a_long_sleeve_swung_down_is_picked_at_its_end_not_at_the_shoulder_corner():
    # Up is -y. The left sleeve sticks out at (20, 60); on the right the shoulder corner
    # (150, 22) is the most lateral leaf, high up, and the sleeve's end lies swung down
    # along the body at (147, 170), about as far out, beside the hem corner (130, 180).
    ends = {1: (20.0, 60.0), 2: (150.0, 22.0), 3: (147.0, 170.0), 4: (70.0, 180.0)}
    ends[5] = (130.0, 185.0)
    plan = fold_plan(_star(ends), category="long-sleeve-top")
    assert [step.pick.node for step in plan.steps[:2]] == [1, 3]


def test_a_long_sleeve_swung_down_past_a_fold_edge_leaf_is_picked_at_its_end():
    # Up is -y (garment height 20..185). On the right a leaf at a fold's edge (150, 120) is
    # the most lateral, below the shoulders; the swung sleeve's own end lies just below it,
    # about as far out, at (148, 140); the hem corner (128, 185) is farther in.
    ends = {1: (20.0, 60.0), 2: (150.0, 120.0), 3: (148.0, 140.0), 4: (70.0, 180.0)}
    ends.update({5: (128.0, 185.0), 6: (100.0, 20.0)})
    plan = fold_plan(_star(ends), category="long-sleeve-top")
    assert [step.pick.node for step in plan.steps[:2]] == [1, 3]


def test_a_sleeve_folded_under_is_picked_at_its_stub_not_at_the_hem_corner_below_it():
    # The right sleeve folded under leaves its stub's end (150, 90) the most lateral leaf;
    # the hem corner (147, 185) is as far out but half the garment's height lower.
    ends = {1: (20.0, 60.0), 2: (150.0, 90.0), 3: (147.0, 185.0), 4: (70.0, 180.0)}
    ends[5] = (100.0, 20.0)
    plan = fold_plan(_star(ends), category="long-sleeve-top")
    assert [step.pick.node for step in plan.steps[:2]] == [1, 2]


def test_a_long_sleeved_plans_hem_pick_moves_onto_the_corner_near_its_leaf():
    from graphcloth.graphs import skeleton_graph
    from graphcloth.limb_picks import hem_at_corner
    from planners.task.plan import Plan, Step, Target

    mask = np.zeros((200, 200), bool)
    mask[40:180, 60:140] = True  # the body; its lower right corner is pixel (139, 179)
    skeleton = skeleton_graph(mask)
    off_corner = Step(Target(0, (130.0, 170.0)), Target(1, (70.0, 50.0)))
    plan = Plan("fold", "long-sleeve-top", (200, 200), (off_corner,))
    graph, moved = hem_at_corner(skeleton, plan, mask, (0.0, -1.0))
    pick = moved.steps[-1].pick
    assert np.hypot(pick.xy[0] - 139, pick.xy[1] - 179) <= 1.5
    assert graph.nodes[pick.node]["kind"] == "leaf" and pick.node not in skeleton
    assert moved.steps[-1].place == off_corner.place
    # A pick already at the corner stays.
    at_corner = Step(Target(0, (138.0, 178.0)), off_corner.place)
    kept = Plan("fold", "long-sleeve-top", (200, 200), (at_corner,))
    assert hem_at_corner(skeleton, kept, mask, (0.0, -1.0))[1] is kept


def test_a_hem_pick_on_a_sleeve_swung_past_the_hem_corner_moves_along_the_hem():
    from graphcloth.graphs import skeleton_graph
    from graphcloth.limb_picks import hem_at_corner
    from planners.task.plan import Plan, Step, Target

    # Up is -y. A body 60-140 x 40-160 (its lower left corner is pixel (60, 159)) with a
    # left sleeve hanging from the shoulder down beside it, a slit apart, to y = 190: the
    # plan picks the sleeve's end for the sleeve and for the hem corner.
    mask = np.zeros((200, 200), bool)
    mask[40:160, 60:140] = True
    mask[40:55, 40:60] = True
    mask[40:190, 40:56] = True
    skeleton = skeleton_graph(mask)
    end = Target(0, (48.0, 189.0))
    sleeve = Step(end, Target(1, (70.0, 50.0)))
    other = Step(Target(2, (150.0, 60.0)), Target(1, (130.0, 50.0)))
    hem = Step(end, Target(3, (70.0, 45.0)))
    plan = Plan("fold", "long-sleeve-top", (200, 200), (sleeve, other, hem))
    _, moved = hem_at_corner(skeleton, plan, mask, (0.0, -1.0))
    pick = moved.steps[-1].pick.xy
    assert np.hypot(pick[0] - 60, pick[1] - 159) <= 2.0
    assert moved.steps[:2] == plan.steps[:2]


def test_a_long_sleeve_top_with_a_sleeve_swung_down_past_its_hem_is_folded_at_the_hem_corner(
    monkeypatch,
):
    from graphcloth import limb_picks
    from graphcloth.frame_evaluation import _plan_right
    from graphcloth.framed_fold import plan_in_frame
    from graphcloth.garments.states import sample_lying_garment
    from graphcloth.orientation import estimate_frame

    # Tuning seed 200136: the swung sleeve took the hem corner's leaf.
    garment = sample_lying_garment("long-sleeve-top", rng=200_136, state="sleeve_swing").garment
    frame = estimate_frame(garment.mask)
    area = float(garment.mask.sum())

    def right() -> bool:
        plan = plan_in_frame(garment.mask, frame.category.category, frame.orientation.up).plan
        return _plan_right(plan, garment.keypoints, "long-sleeve-top", area)

    assert right()
    monkeypatch.setattr(limb_picks, "_hem_edge_corner", lambda *args: None)
    assert not right()
