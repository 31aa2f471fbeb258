"""Motion planning for one Baxter arm: OMPL in joint space over exact Pinocchio/coal collision
checks, shortcutting, time parameterisation, Cartesian moves and pick-and-place."""

from planners.motion.collision import DEFAULT_RESOLUTION, CollisionChecker
from planners.motion.errors import (
    GoalInCollision,
    GoalUnreachable,
    InvalidPath,
    MotionPlanningError,
    PlannerStatistics,
    PlannerTimeout,
    StartInCollision,
    UnknownPlanner,
)
from planners.motion.ompl_planning import PLANNER_NAMES, plan_joint_path
from planners.motion.pick_and_place import PickAndPlace, pick_and_place
from planners.motion.planner import MotionPlan, MotionPlanner
from planners.motion.shortcut import path_length, shorten_path
from planners.motion.time_parameterisation import default_acceleration_limit, time_parameterise
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate

__all__ = [
    "DEFAULT_RESOLUTION",
    "PLANNER_NAMES",
    "CollisionChecker",
    "GoalInCollision",
    "GoalUnreachable",
    "GripperEvent",
    "InvalidPath",
    "JointTrajectory",
    "MotionPlan",
    "MotionPlanner",
    "MotionPlanningError",
    "PickAndPlace",
    "PlannerStatistics",
    "PlannerTimeout",
    "StartInCollision",
    "UnknownPlanner",
    "concatenate",
    "default_acceleration_limit",
    "path_length",
    "pick_and_place",
    "plan_joint_path",
    "shorten_path",
    "time_parameterise",
]
