"""Named failures of motion planning: each says what went wrong and carries what is known."""

from __future__ import annotations

from dataclasses import dataclass


class MotionPlanningError(RuntimeError):
    """Base class of every motion-planning failure."""


class StartInCollision(MotionPlanningError, ValueError):
    """The start configuration collides (self or scene) or lies outside the joint limits."""


class GoalInCollision(MotionPlanningError, ValueError):
    """The goal configuration collides (self or scene) or lies outside the joint limits."""


class GoalUnreachable(MotionPlanningError, ValueError):
    """No joint configuration reaches the goal pose (inverse kinematics failed)."""


class InvalidPath(MotionPlanningError):
    """A path or trajectory breaks a check (collision, limits) after post-processing."""


class UnknownPlanner(MotionPlanningError, ValueError):
    """The planner name is not one of :data:`planners.motion.ompl_planning.PLANNER_NAMES`."""


@dataclass(frozen=True)
class PlannerStatistics:
    """What one planning call did.

    Attributes
    ----------
    planner : str
        OMPL planner name.
    status : str
        OMPL's planner status (e.g. ``"Exact solution"``, ``"Timeout"``).
    plan_time_s : float
        Wall-clock time spent in the planner, seconds.
    state_checks : int
        Single-configuration validity checks made.
    motion_checks : int
        Edge (straight joint-space segment) checks made.
    states_in_edges : int
        Configurations checked inside edges (a blocked edge up to its first collision).
    """

    planner: str
    status: str
    plan_time_s: float
    state_checks: int
    motion_checks: int
    states_in_edges: int


class PlannerTimeout(MotionPlanningError):
    """The planner found no exact solution within its time limit.

    Attributes
    ----------
    statistics : PlannerStatistics
        What the planner did before it gave up.
    """

    def __init__(self, message: str, statistics: PlannerStatistics):
        super().__init__(message)
        self.statistics = statistics
