"""Pick and place as one continuous trajectory: transit to the pick, grasp, carry, release.

The arm travels to above the pick with OMPL (empty-handed, a detour does no harm), descends
straight and closes; the held object then travels by one of the carries of
:mod:`planners.motion.carries`; the gripper opens and the arm retreats straight up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.motion.carries import TIMINGS, Carry, arc_waypoints, gravity_fold_waypoints
from planners.motion.motion_plan import MotionPlan
from planners.motion.ompl_planning import ompl_seed
from planners.motion.planner import MotionPlanner
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate
from robots.checks import ArgumentTypeError, ArgumentValueError
from robots.geometry import UP

__all__ = ["PickAndPlace", "pick_and_place"]


@dataclass(frozen=True, eq=False)
class PickAndPlace:
    """The result of :func:`pick_and_place`.

    Attributes
    ----------
    trajectory : JointTrajectory
        The whole motion from ``start``, with a ``close`` event at the pick and an ``open``
        event at the place.
    transits : tuple of MotionPlan
        The free-space moves planned by OMPL: to above the pick, and for a ``"transit"`` carry
        to above the place.
    pick_q, place_q : np.ndarray, shape (7,)
        Arm configurations at the grasp and at the release, radians.
    """

    trajectory: JointTrajectory
    transits: tuple[MotionPlan, ...]
    pick_q: np.ndarray
    place_q: np.ndarray

    @property
    def end_q(self) -> np.ndarray:
        """Configuration after the retreat, radians (shape (7,))."""
        return np.array(self.trajectory.positions[-1], dtype=float)


def _above(target: np.ndarray, height: float) -> np.ndarray:
    raised = np.array(target, dtype=np.float64, copy=True)
    if raised.shape == (3,):
        raised += height * UP
    else:
        raised[:3, 3] += height * UP
    return raised


def _horizontal_unit(offset: np.ndarray) -> np.ndarray:
    """The horizontal unit vector (3,) along ``offset`` (3,) (zero if it is vertical)."""
    flat = np.array([offset[0], offset[1], 0.0])
    length = float(np.linalg.norm(flat))
    return flat / length if length > 0.0 else flat


def _position(target: np.ndarray) -> np.ndarray:
    """The position (3,) of a pose (4, 4) or of a position (3,)."""
    target = np.asarray(target, dtype=np.float64)
    if target.shape == (3,):
        return target
    if target.shape == (4, 4):
        return target[:3, 3]
    raise ArgumentValueError(
        f"a pick or place must be a (3,) position or a (4, 4) pose, got {target.shape}"
    )


def pick_and_place(
    planner: MotionPlanner,
    pick_pose: np.ndarray,
    place_pose: np.ndarray,
    *,
    start: np.ndarray | None = None,
    carry: Carry | str = "transit",
    approach_height: float = 0.1,
    timeout_s: float = 1.0,
    rng: int | np.random.Generator = 1,
    timing: str = "stop",
    ik_start: np.ndarray | None = None,
) -> PickAndPlace:
    """Transit to above the pick -> descend -> close -> carry -> open -> retreat.

    Parameters
    ----------
    planner : MotionPlanner
        Planner of the arm that picks, in its scene.
    pick_pose, place_pose : np.ndarray, shape (4, 4) or (3,)
        World poses of the grasp frame at the grasp and at the release, or positions reached
        top-down (gripper pointing down). Metres.
    start : np.ndarray, shape (7,), optional
        Where the arm starts (default: the ready pose).
    carry : Carry or str
        How the held object travels (:class:`~planners.motion.carries.Carry`; a kind name
        stands for ``Carry(kind)``).
    approach_height : float
        Straight vertical descent onto the pick (and, for a transit, onto the place) and
        retreat after the release, metres (> 0).
    timeout_s : float
        Time limit of each OMPL transit, seconds.
    rng : int or numpy.random.Generator
        Seeds IK restarts, OMPL and shortcutting (an integer ``s``: the pick's transit uses
        ``s``, a transit carry ``s + 1``; a generator draws ``s``).
    timing : str
        How the Cartesian moves (descent, carry, retreat) are timed: ``"stop"`` (default) at
        rest at each of their IK waypoints, 1 cm apart; ``"through"``: through them at speed
        (:meth:`MotionPlanner.time_path` with ``through=True``), the Cartesian part of the
        carry within ``carry.speed`` and ``carry.acceleration``, and a line carry's lift,
        crossing and lowering as one path. The OMPL transits stop at their vertices either way.
    ik_start : np.ndarray, shape (7,), optional
        First IK start for the configuration above the pick (default ``start``). The
        Cartesian moves follow on from that configuration, so another start (another elbow
        or wrist branch) can unblock a carry that runs the elbow into the head.

    Returns
    -------
    PickAndPlace

    Raises
    ------
    GoalUnreachable
        A pose (or a straight move) has no IK solution.
    StartInCollision, GoalInCollision, PlannerTimeout, InvalidPath
        As raised by the planner for the transits and Cartesian moves.
    """
    carry = Carry(carry) if isinstance(carry, str) else carry
    if not isinstance(carry, Carry):
        raise ArgumentTypeError(
            f"carry must be a Carry or a carry kind name, got {type(carry).__name__}"
        )
    if not approach_height > 0.0:
        raise ArgumentValueError(f"approach_height must be positive, got {approach_height}")
    if timing not in TIMINGS:
        raise ArgumentValueError(f"timing must be one of {TIMINGS}, got {timing!r}")
    pick, place = _position(pick_pose), _position(place_pose)
    seed = ompl_seed(rng)
    start = planner.robot.neutral() if start is None else planner.check_start(start)
    first_ik = start if ik_start is None else planner.robot.check_q(ik_start)
    pre_pick = planner.solve_ik(_above(pick_pose, approach_height), q0=first_ik, rng=seed)
    descend = planner.cartesian_path(pre_pick, -approach_height * UP)
    through = timing == "through"

    def timed(move: np.ndarray, *, held: bool = False, last: bool = False):
        if not through:
            return planner.time_path(move)
        if not held:
            return planner.time_path(move, through=True)
        # only the move onto the place slows down at its end
        end = None if carry.end_speed is None or not last else (carry.end_length, carry.end_speed)
        return planner.time_path(
            move, through=True, tool_speed=carry.speed, tool_acceleration=carry.acceleration,
            tool_end=end,
        )  # fmt: skip

    # "stop": each Cartesian move is timed alone, so that the arm stops at the carry's corners
    transits: tuple[MotionPlan, ...] = ()
    if carry.kind == "transit":
        lift = planner.cartesian_path(descend[-1], carry.lift_height * UP)
        pre_place = planner.solve_ik(_above(place_pose, approach_height), q0=lift[-1], rng=seed)
        lower = planner.cartesian_path(pre_place, -approach_height * UP)
        to_place = planner.plan(lift[-1], pre_place, timeout_s=timeout_s, rng=seed + 1)
        transits = (to_place,)
        moves = [lift, lower]
        carried = [timed(lift, held=True), to_place.trajectory, timed(lower, held=True, last=True)]
    else:
        if carry.kind in ("arc", "gravity"):
            curve = arc_waypoints if carry.kind == "arc" else gravity_fold_waypoints
            beyond = place + carry.slide_back * _horizontal_unit(place - pick)
            waypoints = curve(pick, beyond, height=carry.lift_height)
            moves = [planner.cartesian_waypoints(descend[-1], waypoints)]
            if carry.slide_back > 0.0:
                moves.append(planner.cartesian_path(moves[0][-1], place - beyond))
        elif carry.kind == "line":
            lift = planner.cartesian_path(descend[-1], carry.lift_height * UP)
            across = planner.cartesian_path(lift[-1], place - pick)
            moves = [lift, across, planner.cartesian_path(across[-1], -carry.lift_height * UP)]
            if through:
                moves = [np.vstack([moves[0], moves[1][1:], moves[2][1:]])]
        else:  # "drag"
            moves = [planner.cartesian_path(descend[-1], place - pick)]
        carried = [
            timed(move, held=True, last=index == len(moves) - 1) for index, move in enumerate(moves)
        ]
    release_q = moves[-1][-1]
    retreat = planner.cartesian_path(release_q, approach_height * UP)
    to_pick = planner.plan(start, pre_pick, timeout_s=timeout_s, rng=seed)
    parts = [to_pick.trajectory, timed(descend), *carried, timed(retreat)]
    whole = concatenate(parts)
    close_time = sum(part.duration for part in parts[:2])
    open_time = sum(part.duration for part in parts[:-1])
    events = (
        GripperEvent(close_time, planner.arm, "close"),
        GripperEvent(open_time, planner.arm, "open"),
    )
    trajectory = JointTrajectory(
        whole.joint_names, whole.times, whole.positions, whole.velocities, events
    )
    return PickAndPlace(
        trajectory, (to_pick, *transits), descend[-1], np.array(release_q, dtype=float)
    )
