"""Execution of planned trajectories in MuJoCo among the planning scene's obstacles."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from planners.motion import GoalInCollision, MotionPlanner, pick_and_place
from planners.motion.execute import (
    execute_in_scene,
    execute_trajectory,
    scene_simulation,
    scene_spec,
)
from planners.motion.trajectory import GripperEvent, JointTrajectory
from planners.problems import load_problem
from planners.problems.scene import TABLE_TOP_Z, table
from planners.testing import assert_executes
from robots.baxter import load_baxter
from robots.obstacles import WORLD_BODY, Obstacle, add_obstacles_to_spec

# A few problems of different kinds (the whole suite is planned in test_motion_problems).
# basket/03 with seed 3 and no clearance passes 2 mm from a basket wall, which the simulated
# fingertip, lagging up to 1 cm behind, then touches: planned with 1 cm clearance it does not.
EXECUTED = ("table_pick_place/04", "basket/03", "box_obstacle/01", "other_arm/00")
CLEARANCE = 0.01


@pytest.mark.parametrize("name", EXECUTED)
def test_planned_trajectory_executes_without_contacts(name):
    problem = load_problem(name)
    robot = problem.build_robot()
    planner = MotionPlanner(robot, clearance=CLEARANCE)
    plan = planner.plan(problem.start, problem.goal, rng=3)
    result = assert_executes(plan.trajectory, robot)
    assert result.contacts == ()
    assert result.max_tracking_error < 0.03
    # The run covers the whole trajectory, sample by sample.
    assert result.times[-1] == pytest.approx(plan.trajectory.duration, abs=0.003)
    np.testing.assert_allclose(result.reference[-1], problem.goal, atol=1e-9)
    np.testing.assert_allclose(result.actual[-1], problem.goal, atol=0.01)


def test_straight_line_through_a_box_is_caught_in_simulation():
    problem = load_problem("box_obstacle/01")
    robot = problem.build_robot()
    straight = MotionPlanner(robot).time_path(np.vstack([problem.start, problem.goal]))
    with pytest.raises(AssertionError, match="touches box/box"):
        assert_executes(straight, robot)
    result = execute_in_scene(straight, robot)
    assert [c.scene_body for c in result.contacts] == ["box"]
    assert result.contacts[0].max_normal_force > 10.0
    # Blocked by the box, the arm lags far behind its reference.
    assert result.max_tracking_error > 0.1
    allowed = execute_in_scene(straight, robot, allowed_contacts=["box"])
    assert allowed.contacts == () and allowed.allowed_contacts


def test_clearance_rejects_configurations_near_obstacles():
    problem = load_problem("table_pick_place/01")
    robot = problem.build_robot()
    data, geometry_data = robot.create_data()
    pin.computeDistances(robot.model, data, robot.collision_model, geometry_data, problem.goal)
    table_id = robot.collision_model.getGeometryId("table")
    gap = min(
        result.min_distance
        for pair, result in zip(
            robot.collision_model.collisionPairs, geometry_data.distanceResults, strict=True
        )
        if table_id in (pair.first, pair.second)
    )
    assert 0.005 < gap < 0.1
    assert MotionPlanner(robot, clearance=0.5 * gap).checker.is_valid(problem.goal)
    far = MotionPlanner(robot, clearance=1.5 * gap)
    assert not far.checker.is_valid(problem.goal)
    with pytest.raises(GoalInCollision, match="clearance"):
        far.plan(robot.neutral(), problem.goal)
    with pytest.raises(ValueError, match="clearance"):
        MotionPlanner(robot, clearance=-0.01)


def test_scene_obstacles_match_the_planning_geometry():
    obstacles = [
        Obstacle("crate", "box", (0.2, 0.1, 0.3), (0.7, 0.2, 0.0), (0.1, 0.2, 0.3)),
        Obstacle("ball", "sphere", (0.05,), (0.6, -0.2, 0.1)),
        Obstacle("post", "cylinder", (0.04, 0.5), (0.9, 0.4, 0.0), (0.0, 0.5, 0.0)),
    ]
    floor = Obstacle("floor", "plane", (3.0, 3.0), (0.0, 0.0, -0.9), body=WORLD_BODY)
    robot = load_baxter("left").add_obstacles([*obstacles, floor])
    model = scene_spec(robot).compile()
    crate = model.geom("crate")
    np.testing.assert_allclose(model.geom_size[crate.id], [0.1, 0.05, 0.15])
    np.testing.assert_allclose(model.geom_pos[crate.id], [0.7, 0.2, 0.0])
    rotation = np.zeros(9)
    pin_rotation = pin.rpy.rpyToMatrix(0.1, 0.2, 0.3)
    mujoco.mju_quat2Mat(rotation, model.geom_quat[crate.id])
    np.testing.assert_allclose(rotation.reshape(3, 3), pin_rotation, atol=1e-12)
    assert model.geom_size[model.geom("ball").id][0] == pytest.approx(0.05)
    np.testing.assert_allclose(model.geom_size[model.geom("post").id][:2], [0.04, 0.25])
    plane = model.geom("floor").id
    assert model.geom_type[plane] == mujoco.mjtGeom.mjGEOM_PLANE
    assert model.geom_pos[plane][2] == pytest.approx(-0.9)
    assert model.body(model.geom_bodyid[plane]).name == "world"
    with pytest.raises(ValueError, match="already has a geom named 'crate'"):
        add_obstacles_to_spec(scene_spec(robot), robot.obstacles)


def test_gripper_events_close_and_open_with_the_callback():
    robot = load_baxter("left").add_obstacles([table()])
    planner = MotionPlanner(robot, clearance=CLEARANCE)
    pick = np.array([0.6, 0.1, TABLE_TOP_Z + 0.05])
    place = np.array([0.7, 0.35, TABLE_TOP_Z + 0.05])
    trajectory = pick_and_place(planner, pick, place).trajectory
    seen = []

    def record(event, simulation):
        grasp = simulation.site_pose("left_grasp_point")[:3, 3]
        seen.append((event.action, simulation.time, simulation.gripper_opening("left"), grasp))

    result = assert_executes(trajectory, robot, on_gripper_event=record)
    assert [s[0] for s in seen] == ["close", "open"]
    close, release = trajectory.gripper_events
    # The close callback comes after its dwell (the fingers have shut), the open callback
    # before the command (they still hold), each delayed by the earlier dwells.
    assert seen[0][1] == pytest.approx(close.time + 0.5, abs=0.004)
    assert seen[1][1] == pytest.approx(release.time + 0.5, abs=0.004)
    assert seen[0][2] < 0.1  # the fingers had shut before the close callback
    assert seen[1][2] < 0.1  # and still held before the open callback
    np.testing.assert_allclose(seen[0][3], pick, atol=0.01)
    np.testing.assert_allclose(seen[1][3], place, atol=0.01)
    assert result.times[-1] == pytest.approx(trajectory.duration + 1.0, abs=0.004)


def test_execution_refuses_a_wrong_start_and_foreign_joints():
    robot = load_baxter("left")
    simulation = scene_simulation(robot)
    start = robot.neutral()
    trajectory = JointTrajectory(
        tuple(robot.joint_names),
        np.array([0.0, 1.0]),
        np.vstack([start + 0.1, start + 0.1]),
        np.zeros((2, 7)),
    )
    with pytest.raises(ValueError, match="from the motion's start"):
        execute_trajectory(trajectory, simulation)
    with pytest.raises(ValueError, match="from the motion's start"):
        execute_trajectory(trajectory, simulation, start_tolerance=0.09)
    with pytest.raises(ValueError, match="start_tolerance"):
        execute_trajectory(trajectory, simulation, start_tolerance=-0.1)
    # within a wider tolerance the arm is steered onto the trajectory from where it is
    steered = execute_trajectory(trajectory, simulation, start_tolerance=0.11)
    assert steered.tracking_errors[0] > 0.05
    assert steered.final_error < 0.01
    foreign = JointTrajectory(("elbow",), np.array([0.0, 1.0]), np.zeros((2, 1)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="not driven"):
        execute_trajectory(foreign, simulation)
    at_start = JointTrajectory(
        tuple(robot.joint_names),
        np.array([0.0, 1.0]),
        np.vstack([start, start]),
        np.zeros((2, 7)),
        (GripperEvent(0.5, "left", "close"),),
    )
    with pytest.raises(ValueError, match="gripper_dwell_s"):
        execute_trajectory(at_start, simulation, gripper_dwell_s=-1.0)
    with pytest.raises(ValueError, match="contact_period_s"):
        execute_trajectory(at_start, simulation, contact_period_s=0.0)
    with pytest.raises(ValueError, match="frame_period_s"):
        execute_trajectory(at_start, simulation, frame_period_s=0.001)
