"""A planned motion of one arm: its timed trajectory, its waypoints and what planning cost."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.motion.errors import PlannerStatistics
from planners.motion.shortcut import path_length
from planners.motion.trajectory import JointTrajectory


@dataclass(frozen=True, eq=False)
class MotionPlan:
    """A planned motion and what it cost.

    Attributes
    ----------
    trajectory : JointTrajectory
        Timed trajectory through ``path``, starting at time 0.
    path : np.ndarray, shape (K, 7)
        Post-processed waypoints, radians.
    raw_path : np.ndarray, shape (R, 7)
        Waypoints as the OMPL planner returned them.
    statistics : PlannerStatistics
        Planner name, status, planning time and checks made.
    simplify_time_s : float
        Seconds spent shortening the path.
    parameterise_time_s : float
        Seconds spent timing the path.
    """

    trajectory: JointTrajectory
    path: np.ndarray
    raw_path: np.ndarray
    statistics: PlannerStatistics
    simplify_time_s: float
    parameterise_time_s: float

    @property
    def plan_time_s(self) -> float:
        """Seconds spent in the OMPL planner."""
        return self.statistics.plan_time_s

    @property
    def total_time_s(self) -> float:
        """Planning + shortening + timing, seconds."""
        return self.plan_time_s + self.simplify_time_s + self.parameterise_time_s

    @property
    def path_length(self) -> float:
        """Joint-space length of ``path``, radians."""
        return path_length(self.path)
