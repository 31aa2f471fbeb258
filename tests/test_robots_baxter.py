"""Baxter's Pinocchio model: joints, limits, grasp frames, collision pairs, obstacles."""

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from robots.assets import baxter_assets
from robots.baxter import ARMS, arm_joint_names, load_baxter
from robots.obstacles import Obstacle

TUCKED_LEFT = [-1.0, -2.07, 3.0, 2.55, 0.0, 0.01, 0.0]


@pytest.fixture(scope="module")
def left():
    return load_baxter("left")


def _disabled_link_pairs() -> set[frozenset[str]]:
    root = ET.parse(baxter_assets().srdf).getroot()
    return {frozenset((e.get("link1"), e.get("link2"))) for e in root.iter("disable_collisions")}


def test_arm_names():
    assert ARMS == ("left", "right")
    assert arm_joint_names("left") == [
        "left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"
    ]  # fmt: skip
    assert arm_joint_names("right")[0] == "right_s0"
    with pytest.raises(ValueError, match="unknown arm"):
        arm_joint_names("middle")
    with pytest.raises(ValueError, match="unknown arm"):
        load_baxter("middle")


def test_full_model_joints_and_urdf_limits(full):
    assert full.nq == 19
    assert "head_pan" in full.joint_names and "r_gripper_r_finger_joint" in full.joint_names
    i = full.joint_names.index("left_s1")
    assert full.lower[i] == pytest.approx(-2.147) and full.upper[i] == pytest.approx(1.047)
    assert full.velocity_limit[i] == pytest.approx(1.5)
    assert full.effort_limit[i] == pytest.approx(50.0)
    w = full.joint_names.index("right_w2")
    assert full.effort_limit[w] == pytest.approx(15.0)
    assert full.velocity_limit[w] == pytest.approx(4.0)


def test_arm_model_frees_only_that_arm(left):
    assert left.joint_names == arm_joint_names("left")
    assert left.nq == 7 and left.lower.shape == (7,)
    q = left.random_configuration(3)
    full_q = left.to_full_q(q)
    assert full_q.shape == (19,)
    np.testing.assert_array_equal(left.to_model_q(full_q), q)


def test_collision_pairs_respect_srdf_and_moving_arm(full, left):
    disabled = _disabled_link_pairs()
    for model in (full, left):
        objects = model.collision_model.geometryObjects
        for pair in model.collision_model.collisionPairs:
            links = frozenset(
                (
                    model.model.frames[objects[pair.first].parentFrame].name,
                    model.model.frames[objects[pair.second].parentFrame].name,
                )
            )
            assert links not in disabled
    objects = left.collision_model.geometryObjects
    for pair in left.collision_model.collisionPairs:
        assert objects[pair.first].parentJoint != 0 or objects[pair.second].parentJoint != 0
    assert 0 < len(left.collision_model.collisionPairs) < len(full.collision_model.collisionPairs)


def test_arm_fk_matches_whole_robot_fk(full, left):
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = left.random_configuration(rng)
        np.testing.assert_allclose(
            left.forward_kinematics(q), full.forward_kinematics(left.to_full_q(q), arm="left"),
            atol=1e-12,
        )  # fmt: skip
    with pytest.raises(ValueError, match="arm="):
        full.forward_kinematics(full.neutral())


def test_grasp_point_between_fingertip_pads(full):
    data = full.model.createData()
    pin.framesForwardKinematics(full.model, data, full.neutral())
    for arm, prefix in (("left", "l"), ("right", "r")):
        base = data.oMf[full.model.getFrameId(f"{arm}_gripper_base_link")]
        grasp = data.oMf[full.grasp_frame(arm)]
        local = base.actInv(grasp)
        # finger joint at 0.02 m, tip at +0.1127 m, pad centre 0.015 m before the tip frame
        np.testing.assert_allclose(local.translation, [0, 0, 0.02 + 0.1127 - 0.015], atol=1e-9)
        np.testing.assert_allclose(local.rotation, np.eye(3), atol=1e-9)
        tips = [data.oMf[full.model.getFrameId(f"{prefix}_gripper_{s}_finger_tip")] for s in "lr"]
        midpoint = 0.5 * (tips[0].translation + tips[1].translation)
        offset = grasp.rotation.T @ (midpoint - grasp.translation)
        np.testing.assert_allclose(offset[:2], [0.0, 0.0], atol=1e-9)


def test_neutral_is_free_and_tucked_arm_hits_head(full, left):
    assert not full.in_collision(full.neutral())
    assert not left.in_collision(left.neutral())
    assert full.within_limits(full.neutral())
    tucked = np.array(TUCKED_LEFT)
    assert left.in_collision(tucked)
    assert ("collision_head_link_2_0", "left_upper_elbow_visual_0") in left.colliding_pairs(tucked)


def test_locked_arm_stays_put(left):
    right_before = left.forward_kinematics(left.neutral(), arm="right")
    right_after = left.forward_kinematics(left.random_configuration(5), arm="right")
    np.testing.assert_allclose(right_before, right_after, atol=1e-12)


def test_locked_q_overrides_and_validation():
    model = load_baxter("left", locked_q={"right_s0": 0.3})
    assert model.reference_q[model.full_joint_names.index("right_s0")] == pytest.approx(0.3)
    with pytest.raises(ValueError, match="unknown joint"):
        load_baxter("left", locked_q={"right_elbow": 0.3})
    with pytest.raises(ValueError, match="outside the joint limits"):
        load_baxter("left", locked_q={"right_e1": 3.0})
    with pytest.raises(ValueError, match="shape"):
        load_baxter("left", locked_q=np.zeros(7))


def test_bad_configurations_raise(left):
    with pytest.raises(ValueError, match="shape"):
        left.forward_kinematics(np.zeros(6))
    with pytest.raises(ValueError, match="non-finite"):
        left.in_collision(np.full(7, np.nan))


def test_obstacle_at_gripper_collides(left):
    q = left.neutral()
    pose = left.forward_kinematics(q)
    scene = left.add_obstacles([Obstacle("block", "box", (0.05, 0.05, 0.05), pose[:3, 3])])
    clear = left.add_obstacles([Obstacle("block", "box", (0.05, 0.05, 0.05), (3.0, 0.0, 0.0))])
    assert scene.in_collision(q)
    assert not clear.in_collision(q)
    assert not left.in_collision(q)
    assert scene.obstacle_names == ("block",)
    with pytest.raises(ValueError, match="already exists"):
        scene.add_obstacles([Obstacle("block", "sphere", (0.1,), (3.0, 0.0, 0.0))])
    with pytest.raises(ValueError, match="must be robots.obstacles.Obstacle"):
        left.add_obstacles([("block", None, None)])
