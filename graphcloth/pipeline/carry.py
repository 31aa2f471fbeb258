"""Pick and place with a Cartesian carry: the held cloth follows a line or an arc, not a detour.

:func:`planners.motion.pick_and_place` plans the move between lift and place with OMPL in
joint space; such a path is collision-free but its grasp point wanders (in a flattening step
it swung 8 cm sideways and back before heading for the target), and held cloth follows every
centimetre of it, dragging the whole garment over the table. Here the arm travels to the pick
with OMPL (empty-handed, the detour does no harm), descends and closes; then it carries the
cloth by Cartesian moves in one of two ways:

- ``"line"``: lift, carry along the straight line to above the place point, lower (flattening:
  the part slides low over the table);
- ``"arc"``: a half circle in the vertical plane through pick and place, centred on the fold
  line halfway between them (folding). The held part turns over about the fold line at a
  constant distance from it, so it neither hangs onto the rest of the garment nor pulls it
  along; a straight carry at a fixed height drags the hanging part over the body. Long folds
  flatten the circle into a half ellipse no higher than the lift height: a 13 cm high arc
  over a long sleeve top raised Baxter's elbow into its head.

Then the gripper opens and retreats straight up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.motion import GripperEvent, JointTrajectory, MotionPlanner, concatenate

__all__ = ["CARRIES", "CarryMotion", "arc_waypoints", "pick_carry_place"]

UP = np.array([0.0, 0.0, 1.0])
#: Shapes of the loaded move, see the module docstring.
CARRIES = ("line", "arc")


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


def arc_waypoints(
    pick: np.ndarray, place: np.ndarray, *, height: float | None = None, step: float = 0.01
) -> np.ndarray:
    """Points of the half circle that turns ``pick`` over onto ``place`` about their midpoint.

    The circle stands in the vertical plane through both points, its centre halfway between
    them and its radius half their horizontal distance; the height also blends from the
    pick's to the place's (as the horizontal progress does), so that the ends are exact.

    Parameters
    ----------
    pick, place : np.ndarray, shape (3,)
        World positions, metres; at least 1 cm apart horizontally.
    height : float, optional
        Highest rise above the blended height, metres (> 0): the circle becomes a half
        ellipse of this vertical semi-axis where it is less than the radius.
    step : float
        Longest distance between consecutive points along the arc, metres (> 0).

    Returns
    -------
    np.ndarray, shape (K, 3)
        From just after ``pick`` to ``place`` inclusive.
    """
    pick = np.asarray(pick, dtype=float)
    place = np.asarray(place, dtype=float)
    if pick.shape != (3,) or place.shape != (3,):
        raise ValueError(f"pick and place must be 3-vectors, got {pick.shape} and {place.shape}")
    if not step > 0.0:
        raise ValueError(f"step must be positive, got {step}")
    if height is not None and not height > 0.0:
        raise ValueError(f"arc height must be positive, got {height}")
    across = place[:2] - pick[:2]
    radius = 0.5 * float(np.hypot(*across))
    if radius < 0.005:
        raise ValueError(
            f"pick and place are {2 * radius:.4f} m apart horizontally: too close to fold over"
        )
    rise = radius if height is None else min(radius, height)
    # the point moves at most this fast per radian of the angle: the count keeps chords <= step
    speed = np.hypot(radius, 0.5 * abs(place[2] - pick[2]) + rise)
    count = max(2, int(np.ceil(np.pi * speed / step)))
    angle = np.linspace(0.0, np.pi, count + 1)[1:]
    blend = 0.5 * (1.0 - np.cos(angle))
    xy = pick[:2] + np.outer(blend, across)
    z = pick[2] + blend * (place[2] - pick[2]) + rise * np.sin(angle)
    return np.column_stack([xy, z])


def pick_carry_place(
    planner: MotionPlanner,
    pick: np.ndarray,
    place: np.ndarray,
    *,
    start: np.ndarray,
    carry: str = "line",
    lift_height: float = 0.1,
    approach_height: float = 0.1,
    timeout_s: float = 1.0,
    seed: int = 1,
) -> CarryMotion:
    """Transit to above ``pick``, grasp there, carry by a Cartesian move and release at ``place``.

    Parameters
    ----------
    planner : MotionPlanner
        Planner of the arm that picks.
    pick, place : np.ndarray, shape (3,)
        World positions of the grasp frame at the grasp and at the release (reached top-down),
        metres.
    start : np.ndarray, shape (7,)
        Where the arm starts, radians.
    carry : str
        ``"line"`` (lift, straight carry, lower) or ``"arc"`` (:func:`arc_waypoints`, for folds).
    lift_height : float
        Line carries: the grasp point rises this far above the pick before the carry and
        descends as far onto the place; arc carries rise at most this far, metres (> 0).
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
        A pose or a Cartesian move has no IK solution or collides, or the transit timed out.
    """
    if carry not in CARRIES:
        raise ValueError(f"carry must be one of {CARRIES}, got {carry!r}")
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
    if carry == "arc":
        loaded = [
            planner.cartesian_waypoints(descend[-1], arc_waypoints(pick, place, height=lift_height))
        ]
    else:
        lift = planner.cartesian_path(descend[-1], lift_height * UP)
        across = planner.cartesian_path(lift[-1], place - pick)
        loaded = [lift, across, planner.cartesian_path(across[-1], -lift_height * UP)]
    retreat = planner.cartesian_path(loaded[-1][-1], approach_height * UP)
    to_pick = planner.plan(start, pre_pick, timeout_s=timeout_s, seed=seed)
    # each Cartesian move is timed alone, so that the arm stops at the corners of the carry
    parts = [to_pick.trajectory] + [planner.time_path(path) for path in (descend, *loaded, retreat)]
    whole = concatenate(parts)
    close_time = sum(part.duration for part in parts[:2])
    open_time = sum(part.duration for part in parts[:-1])
    events = (
        GripperEvent(close_time, planner.arm, "close"),
        GripperEvent(open_time, planner.arm, "open"),
    )
    return CarryMotion(
        JointTrajectory(whole.joint_names, whole.times, whole.positions, whole.velocities, events)
    )
