"""Inverse kinematics of a Baxter arm: damped least squares within joint limits, with restarts.

Two kinds of targets for the grasp frame (see :meth:`robots.baxter.BaxterModel.grasp_frame`):

- ``mode="pose"``: position and full orientation;
- ``mode="top_down"``: position and the gripper's approach (z) axis along a given world axis
  (straight down by default), the rotation about that axis (yaw) left free.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from robots.baxter import BaxterModel, arm_joint_names
from robots.checks import (
    ArgumentTypeError,
    ArgumentValueError,
    as_generator,
    check_integer,
    check_number,
    check_vector,
)

IKMode = Literal["pose", "top_down"]
DOWN = np.array([0.0, 0.0, -1.0])


class IKError(ValueError):
    """No joint configuration reaches the target (out of reach, or no solution found)."""


@dataclass(frozen=True)
class IKSolution:
    """A configuration that reaches an IK target.

    Attributes
    ----------
    q : np.ndarray, shape (nq,)
        Configuration of the model given to :func:`solve_ik` (radians), within joint limits.
    position_error : float
        Distance between reached and target grasp point, metres.
    angle_error : float
        Orientation error, radians: full rotation angle (``"pose"``) or angle between approach
        axis and target axis (``"top_down"``).
    iterations : int
        Damped least-squares iterations over all attempts.
    attempts : int
        Starts tried (1 = the first start succeeded).
    """

    q: np.ndarray
    position_error: float
    angle_error: float
    iterations: int
    attempts: int


def _check_target(target: np.ndarray | Sequence, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """Return (position (3,), rotation (3, 3) or None-like identity) after validation."""
    if isinstance(target, str | bytes | dict):
        raise ArgumentTypeError(
            f"IK target must be an array of numbers, got {type(target).__name__}"
        )
    try:
        array = np.asarray(target, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ArgumentTypeError(f"IK target must be an array of numbers, got {target!r}") from error
    if not np.all(np.isfinite(array)):
        raise ArgumentValueError("IK target contains non-finite values")
    if array.shape == (3,) and mode == "top_down":
        return array.copy(), np.eye(3)
    if array.shape != (4, 4):
        expected = "(4, 4) pose or (3,) position" if mode == "top_down" else "(4, 4) pose"
        raise ArgumentValueError(f"IK target must be a {expected}, got shape {array.shape}")
    rotation = array[:3, :3]
    if not np.allclose(array[3], [0.0, 0.0, 0.0, 1.0], atol=1e-9):
        raise ArgumentValueError("IK target pose must have last row [0, 0, 0, 1]")
    if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) or np.linalg.det(rotation) < 0:
        raise ArgumentValueError("IK target pose rotation is not a proper rotation matrix")
    return array[:3, 3].copy(), rotation.copy()


def _reach_bound(model: pin.Model, arm: str, frame: int) -> tuple[int, float]:
    """Shoulder joint id and an upper bound of the shoulder-to-grasp-point distance (metres)."""
    names = arm_joint_names(arm)
    joint_ids = [model.getJointId(name) for name in names] if model.existJointName(names[0]) else []
    if not joint_ids:
        raise ArgumentValueError(f"the model has no joints of the {arm} arm")
    reach = sum(np.linalg.norm(model.jointPlacements[j].translation) for j in joint_ids[1:])
    grasp = model.frames[frame]
    reach += np.linalg.norm(grasp.placement.translation)
    return joint_ids[0], float(reach)


@dataclass(frozen=True)
class _Task:
    """Everything one IK solve needs, fixed for its duration."""

    robot: BaxterModel
    frame: int
    free: np.ndarray
    mode: str
    position: np.ndarray
    rotation: np.ndarray
    axis: np.ndarray


def _error_and_jacobian(task: _Task, data: pin.Data, q: np.ndarray):
    """Task error (world-aligned, 6,) and its Jacobian w.r.t. the free joints (6, n_free)."""
    model = task.robot.model
    pin.forwardKinematics(model, data, q)
    placement = pin.updateFramePlacement(model, data, task.frame)
    jacobian = pin.computeFrameJacobian(
        model, data, q, task.frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    )[:, task.free]
    error = np.empty(6)
    error[:3] = task.position - placement.translation
    if task.mode == "pose":
        error[3:] = pin.log3(task.rotation @ placement.rotation.T)
        return error, jacobian, placement
    approach = placement.rotation[:, 2]
    error[3:] = np.cross(approach, task.axis)
    # rotations about the approach axis do not change it: remove them from the task
    projector = np.eye(3) - np.outer(approach, approach)
    jacobian = jacobian.copy()
    jacobian[3:] = projector @ jacobian[3:]
    return error, jacobian, placement


def _errors(task: _Task, placement: pin.SE3) -> tuple[float, float]:
    position_error = float(np.linalg.norm(task.position - placement.translation))
    if task.mode == "pose":
        angle = float(np.linalg.norm(pin.log3(task.rotation.T @ placement.rotation)))
    else:
        cosine = float(np.clip(placement.rotation[:, 2] @ task.axis, -1.0, 1.0))
        angle = float(np.arccos(cosine))
    return position_error, angle


def _descend(
    task: _Task,
    data: pin.Data,
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    *,
    max_iterations: int,
    damping: float,
    position_tolerance: float,
    angle_tolerance: float,
) -> tuple[np.ndarray, float, float, int]:
    """Damped least squares from ``q``; returns (q, position error, angle error, iterations)."""
    weights = np.eye(6) * damping**2
    position_error = angle_error = np.inf
    for iteration in range(1, max_iterations + 1):
        error, jacobian, placement = _error_and_jacobian(task, data, q)
        position_error, angle_error = _errors(task, placement)
        if position_error < position_tolerance and angle_error < angle_tolerance:
            return q, position_error, angle_error, iteration - 1
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + weights, error)
        # keep each step small so that the linearisation holds far from the target
        largest = np.max(np.abs(step))
        if largest > 0.5:
            step *= 0.5 / largest
        # joint limits: project the iterate back onto the feasible box
        q = q.copy()
        q[task.free] = np.clip(q[task.free] + step, lower, upper)
    error, _, placement = _error_and_jacobian(task, data, q)
    position_error, angle_error = _errors(task, placement)
    return q, position_error, angle_error, max_iterations


def solve_ik(
    robot: BaxterModel,
    target: np.ndarray | Sequence,
    *,
    arm: str | None = None,
    mode: IKMode = "pose",
    axis: np.ndarray | Sequence[float] = DOWN,
    q0: np.ndarray | Sequence[float] | None = None,
    rng: np.random.Generator | int = 0,
    restarts: int = 60,
    max_iterations: int = 150,
    damping: float = 1e-2,
    position_tolerance: float = 1e-4,
    angle_tolerance: float = 1e-3,
    collision_free: bool = False,
) -> IKSolution:
    """Joint configuration of one arm that brings its grasp frame to a target.

    Parameters
    ----------
    robot : BaxterModel
        An arm model (``load_baxter("left")``) or the whole robot (then ``arm`` is required and
        only that arm's 7 joints move; the rest stay as in ``q0``). Obstacles added with
        ``add_obstacles`` count when ``collision_free`` is set.
    target : array_like
        ``mode="pose"``: (4, 4) world pose of the grasp frame. ``mode="top_down"``: (3,) world
        position, or a (4, 4) pose whose rotation is not used. Metres.
    arm : {"left", "right"}, optional
        Defaults to the arm of an arm model.
    mode : {"pose", "top_down"}
        Full orientation, or approach axis along ``axis`` with free yaw.
    axis : array_like, shape (3,)
        Target direction of the approach (z) axis for ``"top_down"``; straight down by default.
    q0 : array_like, shape (nq,), optional
        First start (default: ``robot.neutral()``), within the joint limits; later starts are
        drawn uniformly within the limits.
    rng : numpy.random.Generator or int
        Generator or non-negative seed for the restarts (see :func:`robots.checks.as_generator`).
    restarts : int
        Random starts tried after ``q0`` (>= 0).
    max_iterations : int
        Iterations per start (>= 1).
    damping : float
        Damping of the least-squares step (lambda, in the units of the task error; in
        (0, 1000]: beyond, steps vanish).
    position_tolerance : float
        Metres (> 0).
    angle_tolerance : float
        Radians (> 0).
    collision_free : bool
        Accept only solutions for which ``robot.in_collision`` is False.

    Returns
    -------
    IKSolution

    Raises
    ------
    IKError
        Target farther from the shoulder than the arm can reach, or no start converged within
        tolerance (and collision-free, when asked).
    ValueError
        Malformed target, unknown arm or mode, wrong ``q0`` length, ``q0`` outside the joint
        limits, a zero ``axis``, an option outside its range (the message names it).
    TypeError
        A target, ``axis``, ``q0`` or option that is not numbers, or a ``rng`` that is not a
        seed or Generator.
    """
    if not isinstance(robot, BaxterModel):
        raise ArgumentTypeError(f"robot must be a BaxterModel, got {type(robot).__name__}")
    if mode not in ("pose", "top_down"):
        raise ArgumentValueError(f"unknown IK mode {mode!r}; expected 'pose' or 'top_down'")
    restarts = check_integer(restarts, "restarts", minimum=0)
    max_iterations = check_integer(max_iterations, "max_iterations", minimum=1)
    damping = check_number(damping, "damping", minimum=0.0, maximum=1e3, low_open=True)
    position_tolerance = check_number(
        position_tolerance, "position_tolerance", minimum=0.0, low_open=True
    )
    angle_tolerance = check_number(angle_tolerance, "angle_tolerance", minimum=0.0, low_open=True)
    if not isinstance(collision_free, bool):
        raise ArgumentTypeError(f"collision_free must be a bool, got {collision_free!r}")
    generator = as_generator(rng, name="solve_ik")
    arm_name = robot.resolve_arm(arm)
    position, rotation = _check_target(target, mode)
    direction = check_vector(axis, "axis", length=3, nonzero=True)
    # scale first: the norm of a tiny axis (1e-300) underflows to 0
    direction = direction / np.abs(direction).max()
    direction = direction / np.linalg.norm(direction)
    frame = robot.grasp_frame(arm_name)
    model = robot.model
    shoulder, reach = _reach_bound(model, arm_name, frame)
    data = model.createData()
    start = robot.neutral() if q0 is None else robot.check_q(q0)
    outside = np.flatnonzero((start < robot.lower) | (start > robot.upper))
    if outside.size:
        joint = int(outside[0])
        raise ArgumentValueError(
            f"q0 is outside the joint limits: {robot.joint_names[joint]} = {start[joint]:.4f}"
            f" not in [{robot.lower[joint]:.4f}, {robot.upper[joint]:.4f}] rad"
            f" ({outside.size} joint(s) outside)"
        )
    pin.forwardKinematics(model, data, start)
    distance = float(np.linalg.norm(position - data.oMi[shoulder].translation))
    if distance > reach:
        raise IKError(
            f"target {np.round(position, 4).tolist()} is {distance:.3f} m from the {arm_name} "
            f"shoulder, beyond the arm's reach of {reach:.3f} m"
        )
    free = np.array([model.joints[model.getJointId(n)].idx_q for n in arm_joint_names(arm_name)])
    task = _Task(robot, frame, free, mode, position, rotation, direction)
    lower, upper = robot.lower[free], robot.upper[free]
    collision_data = robot.create_data() if collision_free else None
    total_iterations = 0
    in_collision = 0
    best = (np.inf, np.inf)
    for attempt in range(restarts + 1):
        q = start.copy()
        if attempt > 0:
            q[free] = generator.uniform(lower, upper)
        q, position_error, angle_error, used = _descend(
            task,
            data,
            q,
            lower,
            upper,
            max_iterations=max_iterations,
            damping=damping,
            position_tolerance=position_tolerance,
            angle_tolerance=angle_tolerance,
        )
        total_iterations += used
        converged = position_error < position_tolerance and angle_error < angle_tolerance
        if converged and (collision_data is None or not robot.in_collision(q, collision_data)):
            return IKSolution(q, position_error, angle_error, total_iterations, attempt + 1)
        if converged:
            in_collision += 1
        elif position_error + angle_error < sum(best):
            best = (position_error, angle_error)
    closest = (
        f"the others reached at best {best[0] * 1e3:.2f} mm / {np.degrees(best[1]):.2f} deg"
        if np.isfinite(sum(best))
        else "no other start came near"
    )
    raise IKError(
        f"IK for the {arm_name} arm ({mode}) failed after {restarts + 1} starts: "
        f"{in_collision} converged only into collision, {closest}"
    )
