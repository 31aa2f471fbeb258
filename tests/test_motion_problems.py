import numpy as np
import pytest

from planners.motion import DEFAULT_CLEARANCE, PLANNER_NAMES, MotionPlanner, pick_and_place
from planners.motion.collision import CollisionChecker
from planners.problems import PROBLEM_SETS, MotionProblem, load_problem, load_problem_set
from planners.problems.generate import random_problems
from planners.problems.scene import TABLE_TOP_Z, table
from planners.testing import assert_collision_free, assert_reaches, assert_within_limits
from robots.baxter import load_baxter

ALL_PROBLEMS = load_problem_set("all")


def test_every_set_is_stored_and_non_empty():
    for name in PROBLEM_SETS:
        assert len(load_problem_set(name)) >= 4
    assert len({p.name for p in ALL_PROBLEMS}) == len(ALL_PROBLEMS)


@pytest.mark.parametrize("problem", ALL_PROBLEMS, ids=lambda p: p.name)
def test_suite_problem_is_solved_and_passes_the_checks(problem):
    robot = problem.build_robot()
    planner = MotionPlanner(robot)
    plan = planner.plan(problem.start, problem.goal, timeout_s=1.0, rng=7)
    assert_collision_free(plan.trajectory, robot, resolution=0.01)
    assert_within_limits(plan.trajectory, robot)
    assert_reaches(plan.trajectory, problem.goal)
    assert plan.path_length <= float(np.linalg.norm(np.diff(plan.raw_path, axis=0), axis=1).sum())


def test_checks_catch_a_trajectory_through_an_obstacle():
    problem = load_problem("box_obstacle/01")
    robot = problem.build_robot()
    planner = MotionPlanner(robot)
    straight = planner.time_path(np.vstack([problem.start, problem.goal]))
    assert not CollisionChecker.for_robot(robot).motion_valid(problem.start, problem.goal)
    with pytest.raises(AssertionError, match="collides"):
        assert_collision_free(straight, robot)
    with pytest.raises(AssertionError, match="from the goal"):
        assert_reaches(straight, problem.start)
    fast = planner.time_path(np.vstack([problem.start, problem.goal]))
    too_fast = type(fast)(fast.joint_names, fast.times * 0.5, fast.positions, fast.velocities * 2)
    with pytest.raises(AssertionError, match="exceeds"):
        assert_within_limits(too_fast, robot)


def test_problem_json_round_trip():
    for problem in ALL_PROBLEMS[:5]:
        assert MotionProblem.from_dict(problem.to_dict()) == problem


def test_random_problems_are_seeded_and_valid():
    first = random_problems(3, rng=11)
    again = random_problems(3, rng=11)
    other = random_problems(3, rng=12)
    assert [p.to_dict() for p in first] == [p.to_dict() for p in again]
    assert first[0].to_dict() != other[0].to_dict()
    for problem in first:
        checker = CollisionChecker.for_robot(problem.build_robot(), clearance=DEFAULT_CLEARANCE)
        assert checker.is_valid(problem.start) and checker.is_valid(problem.goal)
        # Only queries that need a search: the straight edge is blocked.
        assert not checker.motion_valid(problem.start, problem.goal)


def test_a_visible_goal_is_reached_by_the_direct_edge():
    problem = load_problem("table_pick_place/01")
    robot = problem.build_robot()
    planner = MotionPlanner(robot)
    assert planner.checker.motion_valid(problem.start, problem.goal)
    plan = planner.plan(problem.start, problem.goal)
    assert plan.statistics.status == "Direct edge"
    np.testing.assert_array_equal(plan.raw_path, np.vstack([problem.start, problem.goal]))
    blocked = load_problem("box_obstacle/01")
    searched = MotionPlanner(blocked.build_robot()).plan(blocked.start, blocked.goal)
    assert searched.statistics.status == "Exact solution"
    assert len(searched.raw_path) > 2


def test_same_seed_gives_the_same_plan():
    problem = load_problem("basket/03")
    planner = MotionPlanner(problem.build_robot())
    first = planner.plan(problem.start, problem.goal, rng=5)
    second = planner.plan(problem.start, problem.goal, rng=5)
    np.testing.assert_array_equal(first.path, second.path)


@pytest.mark.parametrize("name", PLANNER_NAMES)
def test_every_offered_planner_solves_an_easy_problem(name):
    problem = load_problem("table_pick_place/01")
    robot = problem.build_robot()
    planner = MotionPlanner(robot, planner=name, direct_first=False)
    # a generous limit (planning stops at the first exact solution): FMT* took over 5 s on
    # two cores shared with a dozen processes; speed is benchmarks/bench_motion.py's job
    plan = planner.plan(problem.start, problem.goal, timeout_s=30.0)
    assert plan.statistics.status == "Exact solution"
    assert_collision_free(plan.trajectory, robot)
    assert_reaches(plan.trajectory, problem.goal)


def test_pick_and_place_is_one_continuous_checked_trajectory():
    robot = load_baxter("left").add_obstacles([table()])
    planner = MotionPlanner(robot)
    pick = np.array([0.6, 0.1, TABLE_TOP_Z + 0.05])
    place = np.array([0.7, 0.35, TABLE_TOP_Z + 0.05])
    result = pick_and_place(planner, pick, place)
    trajectory = result.trajectory
    assert [e.action for e in trajectory.gripper_events] == ["close", "open"]
    close, release = (e.time for e in trajectory.gripper_events)
    q_close, v_close = trajectory.sample(close)
    q_open, _ = trajectory.sample(release)
    np.testing.assert_allclose(robot.forward_kinematics(q_close)[:3, 3], pick, atol=1e-3)
    np.testing.assert_allclose(robot.forward_kinematics(q_open)[:3, 3], place, atol=1e-3)
    np.testing.assert_allclose(v_close, 0.0, atol=1e-12)
    # Gripper pointing down at the grasp.
    assert robot.forward_kinematics(q_close)[2, 2] < -0.999
    assert_collision_free(trajectory, robot)
    assert_within_limits(trajectory, robot)
    assert_reaches(trajectory, place + np.array([0.0, 0.0, 0.1]), robot=robot, tolerance=1e-3)
