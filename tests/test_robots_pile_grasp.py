"""The pile grasp model: the fingers hold every item squeezed between them, none above."""

import numpy as np
import pytest

from graphcloth.datasets.piles import PileConfig, build_pile_world
from robots.pile_grasp import BAXTER_GRIPPER, close_gripper, fingers_volume, open_gripper


@pytest.fixture(scope="module")
def flat_stack():
    """Two towels dropped flat (no folds, no tilt) on the same spot, not yet settled."""
    config = PileConfig(
        items=("towel", "towel"), image_size=(64, 48), edge_length=0.08, spread=0.0,
        max_folds=0, max_tilt_deg=0.0,
    )  # fmt: skip
    return build_pile_world(config, 0, 0).pile


def _down_pose(point):
    """Grasp frame at ``point`` pointing down (z = -world z), closing along world y."""
    pose = np.eye(4)
    pose[:3, :3] = np.diag([-1.0, 1.0, -1.0])
    pose[:3, 3] = point
    return pose


def _centre(pile):
    vertices = np.concatenate(pile.vertices())
    return vertices[:, :2].mean(axis=0), [v[:, 2].max() for v in pile.vertices()]


def test_baxter_gripper_opens_wider_than_closed_gap():
    assert BAXTER_GRIPPER.opening == pytest.approx(0.019 + 2 * 0.020833)
    pose = _down_pose([0.0, 0.0, 0.0])
    points = np.array([[0.0, 0.03, 0.0], [0.0, 0.031, 0.0], [0.02, 0.0, -0.018], [0.0, 0.0, 0.02]])
    assert fingers_volume(points, pose).tolist() == [True, False, True, False]


def test_fingers_across_both_items_lift_both(flat_stack):
    pile = flat_stack
    xy, tops = _centre(pile)
    top = max(tops)
    gap = abs(tops[1] - tops[0])
    grasp = close_gripper(pile, "right", _down_pose([*xy, top - 0.005]), depth=gap + 0.005)
    try:
        assert grasp.items == (0, 1)
        assert grasp.double
        for k in (0, 1):
            assert len(pile.clothes[k].grasped("right")) == len(grasp.vertices[k]) > 0
    finally:
        assert open_gripper(pile, "right") == (0, 1)
    assert all(not c.grasped("right") for c in pile.clothes)


def test_shallow_pinch_holds_only_the_top_item(flat_stack):
    pile = flat_stack
    xy, tops = _centre(pile)
    grasp = close_gripper(pile, "right", _down_pose([*xy, max(tops) - 0.005]), depth=0.002)
    open_gripper(pile, "right")
    assert grasp.items == (int(np.argmax(tops)),)
    assert set(grasp.between) == {0, 1}


def test_closed_above_the_pile_holds_nothing(flat_stack):
    pile = flat_stack
    xy, tops = _centre(pile)
    grasp = close_gripper(pile, "right", _down_pose([*xy, max(tops) + 0.03]))
    assert grasp.empty and grasp.items == () and grasp.top_z is None
    assert all(not c.grasped("right") for c in pile.clothes)


def test_bad_depth_is_refused(flat_stack):
    with pytest.raises(ValueError, match="depth"):
        close_gripper(flat_stack, "right", _down_pose([0.7, 0.0, 0.8]), depth=0.0)


@pytest.fixture(scope="module")
def touching_layers():
    """Two flat towels, the top one's mesh moved to exactly two cloth radii (6 mm) above the
    bottom one's: layers in contact. Returns the pile, the centre (x, y) and the seen top
    surface height (the top mesh plus the cloth's radius, as the renderer draws it)."""
    config = PileConfig(
        items=("towel", "towel"), image_size=(64, 48), edge_length=0.08, spread=0.0,
        max_folds=0, max_tilt_deg=0.0,
    )  # fmt: skip
    pile = build_pile_world(config, 0, 0).pile
    radius = pile.clothes[0].garment.fabric.radius
    low, high = sorted(range(2), key=lambda k: pile.vertices()[k][:, 2].max())
    bottom = pile.vertices()[low][:, 2].max()
    bodies = np.asarray(pile.clothes[high].body_ids)
    # the top towel flat at bottom + 2 r: each vertex body's z slide (its third joint) set
    # from the body's origin
    z_slides = pile.model.jnt_qposadr[pile.model.body_jntadr[bodies]] + 2
    pile.data.qpos[z_slides] = bottom + 2 * radius - pile.model.body_pos[bodies, 2]
    assert np.allclose(pile.vertices()[high][:, 2], bottom + 2 * radius)
    xy, _ = _centre(pile)
    return pile, xy, bottom + 2 * radius + radius, high, radius


def test_fingertip_depth_is_half_the_spacing_of_touching_layers():
    from robots.cloth import Fabric
    from robots.pile_grasp import fingertip_depth

    assert fingertip_depth(2 * Fabric().radius) == pytest.approx(0.003)
    with pytest.raises(ValueError, match="spacing"):
        fingertip_depth(0.0)


def test_fingertips_3_mm_into_the_top_of_two_touching_layers_hold_one_item(touching_layers):
    from robots.pile_grasp import fingertip_depth

    pile, xy, seen, top, radius = touching_layers
    # by hand: the lower layer's top lies 2 r = 6 mm under the seen surface; fingertips
    # 3 mm into the top layer are 3 mm above it
    tip = seen - fingertip_depth(2 * radius)
    half = BAXTER_GRIPPER.pad_length / 2
    grasp = close_gripper(pile, "right", _down_pose([*xy, tip + half]), depth=None)
    open_gripper(pile, "right")
    assert grasp.items == (top,)
    # 7 mm in, past the lower layer's top: both are between the pads and both are held
    grasp = close_gripper(pile, "right", _down_pose([*xy, seen - 0.007 + half]), depth=None)
    open_gripper(pile, "right")
    assert grasp.items == (0, 1)
    # 1 mm above the seen surface: nothing
    grasp = close_gripper(pile, "right", _down_pose([*xy, seen + 0.001 + half]), depth=None)
    assert grasp.empty
