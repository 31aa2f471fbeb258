"""Inverse kinematics: success and accuracy on reachable targets, clear failures otherwise."""

import numpy as np
import pinocchio as pin
import pytest

from robots.baxter import load_baxter
from robots.kinematics import IKError, solve_ik
from robots.obstacles import Obstacle


@pytest.fixture(scope="module")
def left():
    return load_baxter("left")


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(pin.log3(a.T @ b)))


def test_full_pose_targets_from_fk(left):
    rng = np.random.default_rng(7)
    successes = 0
    n = 100
    for i in range(n):
        target = left.forward_kinematics(left.random_configuration(rng))
        try:
            solution = solve_ik(left, target, rng=i)
        except IKError:
            continue
        reached = left.forward_kinematics(solution.q)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-3
        assert np.degrees(_angle(reached[:3, :3], target[:3, :3])) < 0.5
        assert left.within_limits(solution.q)
        successes += 1
    assert successes >= 99


def test_top_down_targets_leave_yaw_free(left):
    rng = np.random.default_rng(8)
    successes = 0
    n = 40
    for i in range(n):
        target = left.forward_kinematics(left.random_configuration(rng))
        axis = target[:3, 2]
        try:
            solution = solve_ik(left, target[:3, 3], mode="top_down", axis=axis, rng=i)
        except IKError:
            continue
        reached = left.forward_kinematics(solution.q)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-3
        assert np.degrees(np.arccos(np.clip(reached[:3, 2] @ axis, -1, 1))) < 0.5
        successes += 1
    assert successes >= 39


def test_top_down_over_table_points_gripper_down(left):
    solution = solve_ik(left, np.array([0.75, 0.2, -0.05]), mode="top_down", rng=0)
    reached = left.forward_kinematics(solution.q)
    np.testing.assert_allclose(reached[:3, 3], [0.75, 0.2, -0.05], atol=1e-3)
    assert reached[2, 2] < -0.9999


def test_whole_robot_moves_only_the_asked_arm():
    full = load_baxter()
    start = full.neutral()
    target = full.forward_kinematics(start, arm="right")
    target[:3, 3] += [0.05, -0.05, -0.1]
    solution = solve_ik(full, target, arm="right", rng=0)
    moved = np.flatnonzero(np.abs(solution.q - start) > 1e-12)
    assert {full.joint_names[i] for i in moved} <= {
        f"right_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
    }
    np.testing.assert_allclose(full.forward_kinematics(solution.q, arm="right"), target, atol=1e-3)


def test_out_of_reach_raises(left):
    far = np.eye(4)
    far[:3, 3] = [2.5, 0.3, 0.0]
    with pytest.raises(IKError, match="beyond the arm's reach"):
        solve_ik(left, far)


def test_unreachable_orientation_raises_not_best_effort(left):
    # inside the reach sphere but behind the shoulder against the torso, gripper pointing up
    target = np.eye(4)
    target[:3, 3] = [-0.3, 0.25, -0.3]
    with pytest.raises(IKError, match="failed after"):
        solve_ik(left, target, restarts=5, collision_free=True)


def test_collision_free_solution_avoids_obstacle(left):
    start = left.neutral()
    target = left.forward_kinematics(start)
    data = left.model.createData()
    pin.framesForwardKinematics(left.model, data, start)
    elbow = data.oMf[left.model.getFrameId("left_lower_elbow")].translation
    # a ball on the elbow: the 7th degree of freedom lets the elbow swing around it
    scene = left.add_obstacles([Obstacle("ball", "sphere", (0.04,), elbow)])
    assert scene.in_collision(start)
    solution = solve_ik(scene, target, collision_free=True, rng=1)
    assert not scene.in_collision(solution.q)
    reached = left.forward_kinematics(solution.q)
    assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < 1e-3
    with pytest.raises(IKError, match="converged only into collision"):
        solve_ik(scene, target, collision_free=True, restarts=0)


def test_bad_inputs(left):
    with pytest.raises(ValueError, match="shape"):
        solve_ik(left, np.zeros(3))
    with pytest.raises(ValueError, match="rotation"):
        solve_ik(left, np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="unknown IK mode"):
        solve_ik(left, np.eye(4), mode="sideways")
    with pytest.raises(ValueError, match="unknown arm"):
        solve_ik(left, np.eye(4), arm="middle")
    with pytest.raises(ValueError, match="non-finite"):
        solve_ik(left, np.full((4, 4), np.nan))
