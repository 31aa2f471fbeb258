"""The picking trajectory of bin picking: home -> into the cart -> grasp -> out -> release -> home.

Two ways, both planned by OMPL with Pinocchio/coal collision checks against the cart's walls,
its stand, the table and the drop-off mat (:attr:`graphcloth.pipeline.bin_scene.BinScene.planner`):

- ``"waypoints"`` (the study's): OMPL from home to a waypoint above the grasp point, over the
  cart's rim; a straight descent from it to the grasp (inside the walls); close; straight back
  up to the same waypoint; OMPL to above the drop-off; open; OMPL home.
- ``"planner"`` (the planner alone): OMPL from home straight to ``approach_height`` above the
  grasp, down in the cart; descend; close; lift ``approach_height``; OMPL from there, inside
  the cart, to above the drop-off; open; OMPL home. The walls are avoided by the planner alone.

The gripper points down throughout the straight moves (a top-down grasp, yaw free).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.motion import MotionPlanner
from planners.motion.ompl_planning import ompl_seed
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate
from robots.checks import ArgumentValueError, check_choice, check_number, check_vector
from robots.geometry import UP

__all__ = ["PickMotion", "plan_pick_motion"]


@dataclass(frozen=True, eq=False)
class PickMotion:
    """One pick's motion.

    Attributes
    ----------
    trajectory : JointTrajectory
        The whole cycle, from the start through the release back home, with a ``close``
        event at the grasp and an ``open`` event at the release (one trajectory: the arm
        does not stop between its parts, so no tracking error piles up at a joint).
    waypoints : np.ndarray, shape (P, 3)
        The grasp frame's corners on the way, world m: the waypoint above the grasp (or the
        approach point), the grasp, the same point again, the release.
    mode : str
        ``"waypoints"`` or ``"planner"``.
    planned_s : float
        Seconds of the OMPL plans (the three free moves).
    lifted_s : float
        Time on ``trajectory`` at which the straight lift after the grasp ends, s (where a
        drag check looks at the cart before the carry; :meth:`split_at_lift`).
    """

    trajectory: JointTrajectory
    waypoints: np.ndarray
    mode: str
    planned_s: float
    lifted_s: float

    @property
    def closed_s(self) -> float:
        """Time on ``trajectory`` of its ``close`` event, s."""
        return next(e.time for e in self.trajectory.gripper_events if e.action == "close")

    def split_at_close(self) -> tuple[JointTrajectory, JointTrajectory]:
        """The cycle up to the grasp (its ``close`` event included) and the rest."""
        return self.trajectory.split(self.closed_s)

    def split_at_lift(self) -> tuple[JointTrajectory, JointTrajectory]:
        """The cycle up to the end of the lift (its ``close`` event included) and the carry
        from there through the release back home."""
        return self.trajectory.split(self.lifted_s)

    @property
    def duration_s(self) -> float:
        """Robot time of the whole cycle, s (to the release and back home)."""
        return self.trajectory.duration

    def to_json(self) -> dict:
        return {
            "mode": self.mode,
            "waypoints": np.asarray(self.waypoints).tolist(),
            "duration_s": self.duration_s,
            "planned_s": self.planned_s,
            "lifted_s": self.lifted_s,
            "trajectory": self.trajectory.to_dict(),
        }


def plan_pick_motion(
    planner: MotionPlanner,
    grasp: np.ndarray,
    release: np.ndarray,
    *,
    start: np.ndarray,
    home: np.ndarray,
    mode: str = "waypoints",
    waypoint_z: float | None = None,
    approach_height: float = 0.06,
    lift_height: float | None = None,
    straight_speed: float | None = None,
    lift_speed: float | None = None,
    timeout_s: float = 2.0,
    rng: int | np.random.Generator = 1,
) -> PickMotion:
    """Plan one pick: start -> grasp (top-down) -> release -> home.

    Parameters
    ----------
    planner : MotionPlanner
        The picking arm's planner, the cart among its obstacles.
    grasp, release : np.ndarray, shape (3,)
        World positions of the grasp frame at the grasp and at the release, m.
    start, home : np.ndarray, shape (7,)
        Radians.
    mode : str
        ``"waypoints"`` or ``"planner"`` (module docstring).
    waypoint_z : float, optional
        ``"waypoints"``: height of the waypoint above the grasp, m (above the cart's rim;
        required in that mode).
    approach_height : float
        ``"planner"``: straight descent onto the grasp and lift after it, m (> 0).
    lift_height : float, optional
        ``"planner"``: the straight lift after the grasp, m (> 0; default
        ``approach_height``): a longer lift takes the held item up where a drag check can
        see what came with it before the OMPL carry sweeps it through the cart.
    straight_speed : float, optional
        The straight descent and lift pass through their 1 cm IK steps with the grasp frame
        at most this fast, m/s (> 0; :meth:`MotionPlanner.time_path` ``through=True``).
        None: they stop at every step (the arm speeds up and brakes every centimetre).
    lift_speed : float, optional
        The lift's first ``approach_height`` at most this fast, m/s (> 0; needs
        ``straight_speed``): a slow start lets cloth lying on the held item slide off it.
    timeout_s : float
        Time limit of each OMPL plan, s.
    rng : int or numpy.random.Generator
        Seeds IK restarts and the three OMPL plans (``s``, ``s + 1``, ``s + 2``).

    Returns
    -------
    PickMotion

    Raises
    ------
    planners.motion.MotionPlanningError
        No IK solution, a blocked straight move, or an OMPL plan that failed.
    """
    check_choice(mode, "mode", ("waypoints", "planner"))
    grasp = check_vector(grasp, "grasp", length=3)
    release = check_vector(release, "release", length=3)
    seed = ompl_seed(rng)
    if mode == "waypoints":
        if waypoint_z is None:
            raise ArgumentValueError("the waypoints mode needs waypoint_z (m), got None")
        check_number(waypoint_z, "waypoint_z", minimum=float(grasp[2]), low_open=True)
        entry = np.array([grasp[0], grasp[1], waypoint_z])
        exit_ = entry
    else:
        check_number(approach_height, "approach_height", minimum=0.0, low_open=True)
        entry = grasp + approach_height * UP
        lift = approach_height if lift_height is None else lift_height
        check_number(lift, "lift_height", minimum=0.0, low_open=True)
        exit_ = grasp + lift * UP
    for name, value in (("straight_speed", straight_speed), ("lift_speed", lift_speed)):
        if value is not None:
            check_number(value, name, minimum=0.0, low_open=True)
    if lift_speed is not None and straight_speed is None:
        raise ArgumentValueError("lift_speed needs straight_speed (a lift timed through its steps)")
    q_entry = planner.solve_ik(entry, q0=start, rng=seed)
    down = planner.cartesian_path(q_entry, grasp - entry)
    if lift_speed is None:
        up = [planner.cartesian_path(down[-1], exit_ - grasp)]
    else:  # a slow first part, then the rest at the straight speed
        first = min(approach_height, float(exit_[2] - grasp[2]))
        up = [planner.cartesian_path(down[-1], first * UP)]
        if exit_[2] - grasp[2] > first + 1e-6:
            up.append(planner.cartesian_path(up[0][-1], exit_ - grasp - first * UP))
    q_release = planner.solve_ik(release, q0=up[-1][-1], rng=seed)
    to_entry = planner.plan(start, q_entry, timeout_s=timeout_s, rng=seed)
    to_release = planner.plan(up[-1][-1], q_release, timeout_s=timeout_s, rng=seed + 1)
    back = planner.plan(q_release, home, timeout_s=timeout_s, rng=seed + 2)

    def straight(path: np.ndarray, speed: float | None) -> JointTrajectory:
        if speed is None:
            return planner.time_path(path)
        return planner.time_path(path, through=True, tool_speed=speed, tool_acceleration=speed)

    speeds = [lift_speed if lift_speed is not None else straight_speed, straight_speed]
    lifts = [straight(path, speed) for path, speed in zip(up, speeds, strict=False)]
    parts = [to_entry.trajectory, straight(down, straight_speed), *lifts]
    lifted = sum(p.duration for p in parts)
    parts += [to_release.trajectory, back.trajectory]
    whole = concatenate(parts)
    close_time = parts[0].duration + parts[1].duration
    open_time = whole.duration - parts[-1].duration
    events = (
        GripperEvent(close_time, planner.arm, "close"),
        GripperEvent(open_time, planner.arm, "open"),
    )
    trajectory = JointTrajectory(
        whole.joint_names, whole.times, whole.positions, whole.velocities, events
    )
    planned = sum(p.total_time_s for p in (to_entry, to_release, back))
    return PickMotion(
        trajectory=trajectory,
        waypoints=np.array([entry, grasp, exit_, release]),
        mode=mode,
        planned_s=float(planned),
        lifted_s=float(lifted),
    )
