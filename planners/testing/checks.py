"""Assertions on a :class:`JointTrajectory` of one Baxter arm: collisions, limits, goal, and
execution in MuJoCo.

Each raises ``AssertionError`` with a message that says where (time, joint, pair) the check
failed, so that they read naturally in pytest.
"""

from __future__ import annotations

import math
import os
from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from planners.motion.collision import DEFAULT_RESOLUTION, CollisionChecker
from planners.motion.execute import ExecutionResult, GripperCallback, execute_in_scene
from planners.motion.time_parameterisation import default_acceleration_limit
from planners.motion.trajectory import JointTrajectory
from robots.baxter import BaxterModel
from robots.checks import ArgumentValueError


def _check_joints(trajectory: JointTrajectory, robot: BaxterModel) -> None:
    if list(trajectory.joint_names) != list(robot.joint_names):
        raise AssertionError(
            f"trajectory joints {list(trajectory.joint_names)} differ from the model's "
            f"{robot.joint_names}"
        )


@dataclass(frozen=True)
class DenseSamples:
    """Configurations of a trajectory close enough together to check between.

    Attributes
    ----------
    times : np.ndarray, shape (K,)
        Seconds.
    positions : np.ndarray, shape (K, n)
        Radians.
    """

    times: np.ndarray
    positions: np.ndarray


def dense_samples(trajectory: JointTrajectory, resolution: float) -> DenseSamples:
    """Times and positions no more than ``resolution`` apart in joint space (Euclidean norm).

    Each knot interval is split evenly by its largest distance travelled (a bound on the
    joint-space distance between any two of its points, radians).
    """
    times = [trajectory.times[:1]]
    for k in range(len(trajectory.times) - 1):
        t0, t1 = trajectory.times[k], trajectory.times[k + 1]
        v0, v1 = trajectory.velocities[k], trajectory.velocities[k + 1]
        # Constant acceleration: |q(t) - q(t0)| <= max speed * dt per joint.
        speed_bound = np.linalg.norm(np.maximum(np.abs(v0), np.abs(v1)))
        distance_bound = max(
            speed_bound * (t1 - t0),
            float(np.linalg.norm(trajectory.positions[k + 1] - trajectory.positions[k])),
        )
        pieces = max(1, math.ceil(distance_bound / resolution))
        times.append(t0 + (t1 - t0) * np.arange(1, pieces + 1) / pieces)
    sample_times = np.concatenate(times)
    positions, _ = trajectory.sample(sample_times)
    return DenseSamples(sample_times, positions)


def assert_collision_free(
    trajectory: JointTrajectory, robot: BaxterModel, *, resolution: float = DEFAULT_RESOLUTION
) -> None:
    """Assert no configuration of the trajectory collides, sampled at ``resolution``.

    Parameters
    ----------
    trajectory : JointTrajectory
    robot : BaxterModel
        The arm model in its scene (obstacles added).
    resolution : float
        Largest joint-space distance between checked configurations, radians.
    """
    _check_joints(trajectory, robot)
    checker = CollisionChecker.for_robot(robot, resolution=resolution)
    samples = dense_samples(trajectory, resolution)
    times, positions = samples.times, samples.positions
    flags = checker.collisions(positions)
    if flags.any():
        first = int(np.argmax(flags))
        pairs = robot.colliding_pairs(positions[first])
        raise AssertionError(
            f"trajectory collides at t = {times[first]:.4f} s ({int(flags.sum())} of "
            f"{len(flags)} sampled configurations): {pairs}"
        )


def assert_within_limits(
    trajectory: JointTrajectory,
    robot: BaxterModel,
    *,
    acceleration_limit: np.ndarray | None = None,
    tolerance: float = 1e-9,
) -> None:
    """Assert positions, velocities and accelerations respect the arm's limits.

    Parameters
    ----------
    trajectory : JointTrajectory
    robot : BaxterModel
        Supplies position and velocity limits.
    acceleration_limit : np.ndarray, shape (7,), optional
        rad/s^2; default: velocity limit / 0.5 s, as the planner uses.
    tolerance : float
        Allowed excess, in the unit of each limit.
    """
    _check_joints(trajectory, robot)
    names = robot.joint_names
    accel_limit = (
        default_acceleration_limit(robot.velocity_limit)
        if acceleration_limit is None
        else np.asarray(acceleration_limit, dtype=np.float64)
    )
    # Velocity is linear between knots, so knots bound it; position is quadratic, and its
    # extreme inside an interval lies where the velocity crosses zero — dense samples catch it.
    positions = dense_samples(trajectory, 0.01).positions
    positions = np.vstack([positions, trajectory.positions])
    for label, values, low, high in (
        ("position", positions, robot.lower, robot.upper),
        ("velocity", trajectory.velocities, -robot.velocity_limit, robot.velocity_limit),
    ):
        excess = np.maximum(values - high, low - values)
        if np.any(excess > tolerance):
            row, joint = np.unravel_index(int(np.argmax(excess)), excess.shape)
            raise AssertionError(
                f"{label} of {names[joint]} exceeds its limit by {excess[row, joint]:.3g}"
            )
    if len(trajectory.times) > 1:
        accelerations = np.abs(trajectory.accelerations())
        excess = accelerations - accel_limit
        if np.any(excess > tolerance):
            row, joint = np.unravel_index(int(np.argmax(excess)), excess.shape)
            raise AssertionError(
                f"acceleration of {names[joint]} on [{trajectory.times[row]:.4f}, "
                f"{trajectory.times[row + 1]:.4f}] s exceeds its limit by {excess[row, joint]:.3g}"
            )


def assert_reaches(
    trajectory: JointTrajectory,
    goal: np.ndarray,
    *,
    robot: BaxterModel | None = None,
    tolerance: float = 1e-6,
    at_rest: bool = True,
) -> None:
    """Assert the trajectory ends at ``goal`` (and at rest).

    Parameters
    ----------
    trajectory : JointTrajectory
    goal : np.ndarray, shape (7,) or (4, 4) or (3,)
        Joint configuration (radians), or grasp-frame pose / position (metres; needs ``robot``).
    robot : BaxterModel, optional
        For pose goals: computes the grasp frame's pose at the last configuration.
    tolerance : float
        Radians for joint goals, metres (and radians of rotation) for pose goals.
    at_rest : bool
        Also require zero final velocity.
    """
    goal = np.asarray(goal, dtype=np.float64)
    final = trajectory.positions[-1]
    if goal.shape == final.shape:
        error = float(np.max(np.abs(final - goal)))
        if error > tolerance:
            raise AssertionError(f"trajectory ends {error:.3g} rad from the goal configuration")
    elif goal.shape in ((3,), (4, 4)):
        if robot is None:
            raise ArgumentValueError(
                "a pose goal needs robot= to compute the final grasp-frame pose"
            )
        reached = robot.forward_kinematics(final)
        target = goal if goal.shape == (3,) else goal[:3, 3]
        error = float(np.linalg.norm(reached[:3, 3] - target))
        if error > tolerance:
            raise AssertionError(f"trajectory ends {error:.3g} m from the goal position")
        if goal.shape == (4, 4):
            cosine = (np.trace(reached[:3, :3].T @ goal[:3, :3]) - 1.0) / 2.0
            angle = float(np.arccos(np.clip(cosine, -1.0, 1.0)))
            if angle > tolerance:
                raise AssertionError(f"trajectory ends {angle:.3g} rad from the goal orientation")
    else:
        raise ArgumentValueError(
            f"goal must have shape {final.shape}, (3,) or (4, 4), got {goal.shape}"
        )
    if at_rest:
        speed = float(np.max(np.abs(trajectory.velocities[-1])))
        if speed > tolerance:
            raise AssertionError(f"trajectory ends moving at {speed:.3g} rad/s")


def assert_executes(
    trajectory: JointTrajectory,
    scene: BaxterModel,
    *,
    max_tracking_error: float = 0.03,
    max_unexpected_contacts: int = 0,
    allowed_contacts: Collection[str] = (),
    on_gripper_event: GripperCallback | None = None,
    cache: os.PathLike | str | None = None,
) -> ExecutionResult:
    """Assert the trajectory runs in MuJoCo among the scene's obstacles as planned.

    The MuJoCo scene holds exactly the obstacles of ``scene`` (see
    :func:`robots.execution.scene_spec`); the arm starts at the trajectory's first knot
    and follows it, gripper events included.

    Parameters
    ----------
    trajectory : JointTrajectory
    scene : BaxterModel
        The arm model the trajectory was planned with, obstacles added.
    max_tracking_error : float
        Largest allowed joint error between commanded and simulated positions, radians.
    max_unexpected_contacts : int
        Largest allowed number of distinct (robot geom, scene element) contacts outside
        ``allowed_contacts``.
    allowed_contacts : collection of str
        Scene geoms, bodies or flexes the robot may touch.
    on_gripper_event : callable, optional
        See :func:`planners.motion.execute.execute_trajectory`.
    cache : path, optional
        Mesh cache folder.

    Returns
    -------
    ExecutionResult
        For further checks.
    """
    _check_joints(trajectory, scene)
    if max_tracking_error <= 0.0 or max_unexpected_contacts < 0:
        raise ArgumentValueError("max_tracking_error must be > 0 and max_unexpected_contacts >= 0")
    result = execute_in_scene(
        trajectory,
        scene,
        cache=cache,
        allowed_contacts=allowed_contacts,
        on_gripper_event=on_gripper_event,
    )
    if len(result.contacts) > max_unexpected_contacts:
        listed = "; ".join(c.describe() for c in result.contacts[:5])
        raise AssertionError(
            f"{len(result.contacts)} unexpected contacts in MuJoCo (at most "
            f"{max_unexpected_contacts} allowed): {listed}"
        )
    if result.max_tracking_error > max_tracking_error:
        worst = int(np.argmax(result.tracking_errors))
        joint = int(np.argmax(np.abs(result.actual[worst] - result.reference[worst])))
        raise AssertionError(
            f"MuJoCo tracking error {result.max_tracking_error:.4f} rad of "
            f"{result.joint_names[joint]} at t = {result.times[worst]:.3f} s exceeds "
            f"{max_tracking_error} rad"
        )
    return result
