"""Pick and place with a straight carry: the held cloth follows a line, not a planned detour.

:func:`planners.motion.pick_and_place` plans the move between lift and place with OMPL in
joint space; such a path is collision-free but its grasp point wanders (in a flattening step
it swung 8 cm sideways and back before heading for the target), and held cloth follows every
centimetre of it, dragging the whole garment over the table. Here the arm travels to the pick
with OMPL (empty-handed, the detour does no harm), then descends, closes, lifts, carries the
cloth along the straight line to above the place point, descends, opens and retreats, each of
those a Cartesian move.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.motion import GripperEvent, JointTrajectory, MotionPlanner, concatenate

__all__ = ["CarryMotion", "pick_carry_place"]

UP = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class CarryMotion:
    """The trajectory of :func:`pick_carry_place`.

    Attributes
    ----------
    trajectory : JointTrajectory
        From the start, with a ``close`` event at the pick and an ``open`` event at the place.
    """

    trajectory: JointTrajectory

    @property
    def end_q(self) -> np.ndarray:
        """Configuration after the retreat, radians (shape (7,))."""
        return np.array(self.trajectory.positions[-1], dtype=float)


def pick_carry_place(
    planner: MotionPlanner,
    pick: np.ndarray,
    place: np.ndarray,
    *,
    start: np.ndarray,
    lift_height: float = 0.1,
    approach_height: float = 0.1,
    timeout_s: float = 1.0,
    seed: int = 1,
) -> CarryMotion:
    """Transit to above ``pick``, grasp there, carry in a straight line and release at ``place``.

    Parameters
    ----------
    planner : MotionPlanner
        Planner of the arm that picks.
    pick, place : np.ndarray, shape (3,)
        World positions of the grasp frame at the grasp and at the release (reached top-down),
        metres.
    start : np.ndarray, shape (7,)
        Where the arm starts, radians.
    lift_height : float
        The grasp point rises this far above the pick before the carry and descends as far
        onto the place, metres (> 0). Low for flattening (the cloth slides over the table),
        high for folding (the part swings over the rest).
    approach_height : float
        Straight vertical descent onto the pick and retreat from the place, metres (> 0).
    timeout_s : float
        OMPL time limit of the transit, seconds.
    seed : int
        Seeds IK restarts and OMPL.

    Returns
    -------
    CarryMotion

    Raises
    ------
    planners.motion.MotionPlanningError
        A pose or a straight move has no IK solution or collides, or the transit timed out.
    """
    for label, value in (("lift_height", lift_height), ("approach_height", approach_height)):
        if not value > 0.0:
            raise ValueError(f"{label} must be positive, got {value}")
    pick = np.asarray(pick, dtype=float)
    place = np.asarray(place, dtype=float)
    if pick.shape != (3,) or place.shape != (3,):
        raise ValueError(f"pick and place must be 3-vectors, got {pick.shape} and {place.shape}")
    start = planner.check_start(start)
    pre_pick = planner.solve_ik(pick + approach_height * UP, q0=start, seed=seed)
    descend = planner.cartesian_path(pre_pick, -approach_height * UP)
    lift = planner.cartesian_path(descend[-1], lift_height * UP)
    carry = planner.cartesian_path(lift[-1], (place + lift_height * UP) - (pick + lift_height * UP))
    lower = planner.cartesian_path(carry[-1], -lift_height * UP)
    retreat = planner.cartesian_path(lower[-1], approach_height * UP)
    to_pick = planner.plan(start, pre_pick, timeout_s=timeout_s, seed=seed)
    # each straight move is timed alone, so that the arm stops at the corners of the carry
    parts = [to_pick.trajectory] + [
        planner.time_path(path) for path in (descend, lift, carry, lower, retreat)
    ]
    whole = concatenate(parts)
    close_time = sum(part.duration for part in parts[:2])
    open_time = sum(part.duration for part in parts[:5])
    events = (
        GripperEvent(close_time, planner.arm, "close"),
        GripperEvent(open_time, planner.arm, "open"),
    )
    return CarryMotion(
        JointTrajectory(whole.joint_names, whole.times, whole.positions, whole.velocities, events)
    )
