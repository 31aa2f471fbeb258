"""Bobbing in the cart: a grasp planned above the cloth (as if it sank after the picture)
closes on nothing; lowering and closing again finds the item, and the arm goes back up."""

import numpy as np
import pytest

from graphcloth.pipeline.bin_config import BinPickConfig
from robots.checks import ArgumentValueError


def test_a_close_above_the_cloth_holds_nothing_and_bobbing_down_finds_the_item():
    from graphcloth.pipeline.bin_bob import bob_down
    from graphcloth.pipeline.bin_chain import pinch_descent
    from graphcloth.pipeline.bin_motion import plan_pick_motion
    from graphcloth.pipeline.bin_scene import ARM, BinScene
    from planners.motion import execute_trajectory
    from robots.pile_grasp import BAXTER_GRIPPER, close_gripper, open_gripper

    # one garment, small images, no wait for rest: the scene in a few seconds
    config = BinPickConfig(
        items=1, image_size=(160, 120), video_size=(96, 72), seed=0, rest_cap_s=0.0,
        motion="planner",
    )  # fmt: skip
    with BinScene(config) as scene:
        view = scene.view()
        descent = pinch_descent(scene, view)
        own = view.labels > 0
        rows, cols = np.nonzero(own)
        xy = np.array([[np.median(cols), np.median(rows)]])
        tip = float(descent.tips(xy, own)[0])
        assert np.isfinite(tip)
        surface = view.camera.pixel_to_world(
            xy[0, 0], xy[0, 1], view.depth[int(xy[0, 1]), int(xy[0, 0])]
        )
        # the fingertips 2 cm above where the picture put them
        grasp = np.array([surface[0], surface[1], tip + 0.02 + BAXTER_GRIPPER.pad_length / 2])
        release = np.array([*scene.drop_off.center_xy, scene.workcell.table.top_z + 0.2])
        motion = plan_pick_motion(
            scene.planner, grasp, release, start=scene.arm_q(), home=scene.home,
            mode="planner", rng=1,
        )  # fmt: skip
        approach, _ = motion.split_at_close()
        assert approach.gripper_events[-1].action == "close"

        def run(trajectory):
            execute_trajectory(trajectory, scene.simulation)

        def close():
            return close_gripper(scene.pile, ARM, scene.grasp_site(), depth=None).items

        run(approach)
        first_z = float(scene.grasp_site()[2, 3])
        assert close() == ()  # nothing reaches the pads 2 cm up
        lowest = scene.cart.floor_z + config.lowest_grasp
        bob = bob_down(
            scene.planner, scene.arm_q, first_z, lowest, 0.006, run=run, close=close,
            release=lambda: open_gripper(scene.pile, ARM),
        )  # fmt: skip
        assert bob.items == (0,)
        # it took the 2 cm less the 3 mm a vertex may lie under the pads (3 closes of 6 mm at
        # least), not more than a layer past them
        assert bob.closes >= 3 and 0.017 <= bob.depth_m <= 0.026
        # back up where the first close was, the item held
        assert abs(float(scene.grasp_site()[2, 3]) - first_z) < 0.003
        assert scene.pile.clothes[0].grasped(ARM)


def test_bob_step_must_be_positive():
    with pytest.raises(ArgumentValueError, match="bob_step"):
        BinPickConfig(bob_step=0.0)
    assert BinPickConfig(bob_step=0.006).bob_step == 0.006
