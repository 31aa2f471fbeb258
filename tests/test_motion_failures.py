import numpy as np
import pytest

from planners.motion import (
    GoalInCollision,
    GoalUnreachable,
    InvalidPath,
    MotionPlanner,
    PlannerTimeout,
    StartInCollision,
    UnknownPlanner,
)
from planners.problems import load_problem
from planners.problems.scene import table
from robots.baxter import load_baxter


@pytest.fixture(scope="module")
def planner():
    return MotionPlanner(load_baxter("left").add_obstacles([table()]))


def _through_table(planner):
    q = load_problem("table_pick_place/01").goal.copy()
    q[1] += 0.3  # gripper 5 cm above the table, shoulder pitched down: fingers in the table
    assert not planner.checker.is_valid(q)
    return q


def test_start_in_collision_names_the_pairs(planner):
    with pytest.raises(StartInCollision, match="table"):
        planner.plan(_through_table(planner), planner.robot.neutral())


def test_goal_in_collision(planner):
    with pytest.raises(GoalInCollision, match="in collision"):
        planner.plan(planner.robot.neutral(), _through_table(planner))


def test_goal_outside_limits(planner):
    goal = planner.robot.neutral().copy()
    goal[3] = planner.robot.upper[3] + 0.1
    with pytest.raises(GoalInCollision, match="joint limits"):
        planner.plan(planner.robot.neutral(), goal)


def test_unreachable_pose(planner):
    with pytest.raises(GoalUnreachable, match="reach"):
        planner.solve_ik(np.array([2.5, 0.2, 0.0]))


def test_straight_move_into_the_table_is_invalid(planner):
    with pytest.raises(InvalidPath, match="blocked"):
        planner.cartesian_path(planner.robot.neutral(), np.array([0.0, 0.0, -0.4]))


def test_timeout_carries_statistics():
    # Into a slot between two walls: the direct edge is blocked and the search takes tens of
    # milliseconds, far more than the 2 ms allowed.
    problem = load_problem("narrow_passage/01")
    robot = problem.build_robot()
    planner = MotionPlanner(robot)
    assert not planner.checker.motion_valid(problem.start, problem.goal)
    with pytest.raises(PlannerTimeout, match="no exact solution") as raised:
        planner.plan(problem.start, problem.goal, timeout_s=0.002)
    statistics = raised.value.statistics
    assert statistics.planner == "RRTConnect"
    assert statistics.plan_time_s >= 0.002
    assert statistics.motion_checks > 0


def test_bad_planner_settings(planner):
    with pytest.raises(UnknownPlanner, match="RRTConnect"):
        MotionPlanner(planner.robot, planner="NoSuchPlanner")
    with pytest.raises(ValueError, match="one-arm"):
        MotionPlanner(load_baxter())
    with pytest.raises(ValueError, match="shape"):
        planner.plan(np.zeros(6), planner.robot.neutral())


def test_cartesian_waypoints_pass_through_every_corner(planner):
    start = load_problem("table_pick_place/01").goal.copy()
    origin = planner.robot.forward_kinematics(start)
    corners = origin[:3, 3] + np.array([[0.0, 0.0, 0.05], [0.04, 0.03, 0.05], [0.04, 0.03, 0.0]])
    path = planner.cartesian_waypoints(start, corners, step=0.01)
    poses = [planner.robot.forward_kinematics(q) for q in path]
    positions = np.array([pose[:3, 3] for pose in poses])
    for corner in corners:
        assert np.min(np.linalg.norm(positions - corner, axis=1)) < 1e-3
    np.testing.assert_allclose(positions[-1], corners[-1], atol=1e-3)
    # 5 + 5 + 5 cm in steps of at most 1 cm, orientation kept all the way
    assert len(path) >= 1 + 5 + 5 + 5
    assert np.max(np.linalg.norm(np.diff(positions, axis=0), axis=1)) <= 0.01 + 1e-3
    for pose in poses:
        np.testing.assert_allclose(pose[:3, :3], origin[:3, :3], atol=1e-3)
    with pytest.raises(ValueError, match="shape"):
        planner.cartesian_waypoints(start, corners[:, :2])
    with pytest.raises(InvalidPath, match="blocked"):
        planner.cartesian_waypoints(start, corners[:1] - np.array([0.0, 0.0, 0.5]))


def test_a_slow_end_caps_the_grasp_frame_speed_over_the_last_centimetres(planner):
    start = load_problem("table_pick_place/01").goal.copy()
    origin = planner.robot.forward_kinematics(start)[:3, 3]
    path = planner.cartesian_waypoints(start, origin + np.array([[0.0, 0.2, 0.0]]), step=0.01)
    fast = planner.time_path(path, through=True, tool_speed=0.2, tool_acceleration=0.5)
    slow = planner.time_path(
        path, through=True, tool_speed=0.2, tool_acceleration=0.5, tool_end=(0.05, 0.03)
    )
    times = np.linspace(0.0, slow.duration, 2000)
    tool = np.array([planner.robot.forward_kinematics(q)[:3, 3] for q in
                     slow.sample(times).positions])  # fmt: skip
    speeds = np.linalg.norm(np.diff(tool, axis=0), axis=1) / np.diff(times)
    left = np.linalg.norm(tool[1:] - tool[-1], axis=1)
    # within 5 cm of the end at most 3 cm/s; before it the 20 cm/s of the rest of the carry
    assert speeds[left < 0.045].max() <= 0.03 * 1.05
    assert speeds[left > 0.1].max() > 0.15
    # the trajectories' own (planned) durations: 5 cm at 3 cm/s instead of 20 cm/s is
    # 0.05 / 0.03 - 0.05 / 0.2 = 1.42 s longer, less what the ramps between speeds take
    np.testing.assert_allclose(slow.duration - fast.duration, 0.05 / 0.03 - 0.05 / 0.2, rtol=0.3)
    np.testing.assert_allclose(slow.positions[-1], fast.positions[-1])
    with pytest.raises(ValueError, match="tool_end"):
        planner.time_path(path, through=True, tool_end=(0.05, 0.0))
    with pytest.raises(ValueError, match="need through"):
        planner.time_path(path, tool_end=(0.05, 0.03))
