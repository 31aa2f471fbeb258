"""Bobbing in the cart: a grasp planned above the cloth (as if it sank after the picture)
closes on nothing; lowering and closing again finds the item, and the arm goes back up."""

import numpy as np
import pytest

from graphcloth.pipeline.bin_config import BinPickConfig
from robots.checks import ArgumentValueError


def test_a_close_above_the_cloth_holds_nothing_and_bobbing_down_finds_the_item(middle_pick):
    from graphcloth.pipeline.bin_bob import bob_down
    from graphcloth.pipeline.bin_scene import ARM, BinScene
    from robots.pile_grasp import BAXTER_GRIPPER

    # one garment, small images, no wait for rest: the scene in a few seconds
    config = BinPickConfig(
        items=1, image_size=(160, 120), video_size=(96, 72), seed=0, rest_cap_s=0.0,
        motion="planner",
    )  # fmt: skip
    with BinScene(config) as scene:
        # the fingertips 2 cm above where the picture put them
        tip, approach, run, close, release = middle_pick(
            scene, lambda tip: tip + 0.02 + BAXTER_GRIPPER.pad_length / 2
        )
        assert np.isfinite(tip)
        assert approach.gripper_events[-1].action == "close"

        run(approach)
        first_z = float(scene.grasp_site()[2, 3])
        assert close() == ()  # nothing reaches the pads 2 cm up
        lowest = scene.cart.floor_z + config.lowest_grasp
        bob = bob_down(
            scene.planner, scene.arm_q, first_z, lowest, 0.006, run=run, close=close,
            release=release,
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
