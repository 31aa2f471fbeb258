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
    """

    trajectory: JointTrajectory
    waypoints: np.ndarray
    mode: str
    planned_s: float

    @property
    def closed_s(self) -> float:
        """Time on ``trajectory`` of its ``close`` event, s."""
        return next(e.time for e in self.trajectory.gripper_events if e.action == "close")

    def split_at_close(self) -> tuple[JointTrajectory, JointTrajectory]:
        """The cycle up to the grasp (its ``close`` event included) and the rest."""
        return self.trajectory.split(self.closed_s)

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
    else:
        check_number(approach_height, "approach_height", minimum=0.0, low_open=True)
        entry = grasp + approach_height * UP
    q_entry = planner.solve_ik(entry, q0=start, rng=seed)
    down = planner.cartesian_path(q_entry, grasp - entry)
    up = planner.cartesian_path(down[-1], entry - grasp)
    q_release = planner.solve_ik(release, q0=up[-1], rng=seed)
    to_entry = planner.plan(start, q_entry, timeout_s=timeout_s, rng=seed)
    to_release = planner.plan(up[-1], q_release, timeout_s=timeout_s, rng=seed + 1)
    back = planner.plan(q_release, home, timeout_s=timeout_s, rng=seed + 2)
    # the straight moves stop at every 1 cm IK step (MotionPlanner.time_path)
    parts = [to_entry.trajectory, planner.time_path(down), planner.time_path(up)]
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
        waypoints=np.array([entry, grasp, entry, release]),
        mode=mode,
        planned_s=float(planned),
    )
