"""Pick and place as one continuous trajectory: transits, straight moves, gripper events."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.motion.planner import MotionPlan, MotionPlanner
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate

UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class PickAndPlace:
    """The result of :func:`pick_and_place`.

    Attributes
    ----------
    trajectory : JointTrajectory
        The whole motion from ``start``, with a ``close`` event at the pick pose and an ``open``
        event at the place pose.
    transits : tuple of MotionPlan
        The two planned free-space moves (to above the pick, to above the place).
    pick_q, place_q : np.ndarray, shape (7,)
        Arm configurations at the grasp and at the release, radians.
    """

    trajectory: JointTrajectory
    transits: tuple[MotionPlan, MotionPlan]
    pick_q: np.ndarray
    place_q: np.ndarray


def _above(target: np.ndarray, height: float) -> np.ndarray:
    raised = np.array(target, dtype=np.float64, copy=True)
    if raised.shape == (3,):
        raised += height * UP
    else:
        raised[:3, 3] += height * UP
    return raised


def pick_and_place(
    planner: MotionPlanner,
    pick_pose: np.ndarray,
    place_pose: np.ndarray,
    *,
    start: np.ndarray | None = None,
    approach_height: float = 0.1,
    lift_height: float = 0.1,
    timeout_s: float = 1.0,
    seed: int = 1,
) -> PickAndPlace:
    """Pre-grasp above -> descend -> close -> lift -> transit -> descend -> open -> retreat.

    Parameters
    ----------
    planner : MotionPlanner
        Planner of the arm that picks, in its scene.
    pick_pose, place_pose : np.ndarray, shape (4, 4) or (3,)
        World poses of the grasp frame at the grasp and at the release, or positions reached
        top-down (gripper pointing down). Metres.
    start : np.ndarray, shape (7,), optional
        Where the arm starts (default: the ready pose).
    approach_height : float
        Straight vertical descent onto the pick and the place, metres.
    lift_height : float
        Straight vertical lift after grasping and retreat after releasing, metres.
    timeout_s : float
        Time limit of each transit plan, seconds.
    seed : int
        Seeds IK restarts, OMPL and shortcutting.

    Raises
    ------
    GoalUnreachable
        A pose (or a straight move) has no IK solution.
    StartInCollision, GoalInCollision, PlannerTimeout, InvalidPath
        As raised by the planner for the transits and straight moves.
    """
    for label, value in (("approach_height", approach_height), ("lift_height", lift_height)):
        if not value > 0.0:
            raise ValueError(f"{label} must be positive, got {value}")
    start = planner.robot.neutral() if start is None else planner.check_start(start)
    pre_pick = planner.solve_ik(_above(pick_pose, approach_height), q0=start, seed=seed)
    descend_pick = planner.cartesian_path(pre_pick, -approach_height * UP)
    pick_q = descend_pick[-1]
    lift = planner.cartesian_path(pick_q, lift_height * UP)
    pre_place = planner.solve_ik(_above(place_pose, approach_height), q0=lift[-1], seed=seed)
    descend_place = planner.cartesian_path(pre_place, -approach_height * UP)
    place_q = descend_place[-1]
    retreat = planner.cartesian_path(place_q, lift_height * UP)
    to_pick = planner.plan(start, pre_pick, timeout_s=timeout_s, seed=seed)
    to_place = planner.plan(lift[-1], pre_place, timeout_s=timeout_s, seed=seed + 1)
    parts = [
        to_pick.trajectory,
        planner.time_path(descend_pick),
        planner.time_path(lift),
        to_place.trajectory,
        planner.time_path(descend_place),
        planner.time_path(retreat),
    ]
    whole = concatenate(parts)
    close_time = sum(p.duration for p in parts[:2])
    open_time = sum(p.duration for p in parts[:5])
    events = (
        GripperEvent(close_time, planner.arm, "close"),
        GripperEvent(open_time, planner.arm, "open"),
    )
    trajectory = JointTrajectory(
        whole.joint_names, whole.times, whole.positions, whole.velocities, events
    )
    return PickAndPlace(trajectory, (to_pick, to_place), pick_q, place_q)
