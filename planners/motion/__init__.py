"""Motion planning for one Baxter arm: OMPL in joint space over exact Pinocchio/coal collision
checks, shortcutting, time parameterisation, Cartesian moves, pick-and-place, and execution
in MuJoCo."""

from planners.motion.collision import DEFAULT_CLEARANCE, DEFAULT_RESOLUTION, CollisionChecker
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
from planners.motion.execute import (
    ExecutionResult,
    SceneContact,
    execute_in_scene,
    execute_trajectory,
    scene_simulation,
    scene_spec,
)
from planners.motion.ompl_planning import PLANNER_NAMES, plan_joint_path
from planners.motion.pick_and_place import PickAndPlace, pick_and_place
from planners.motion.planner import MotionPlan, MotionPlanner
from planners.motion.shortcut import path_length, shorten_path
from planners.motion.time_parameterisation import default_acceleration_limit, time_parameterise
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate

__all__ = [
    "DEFAULT_CLEARANCE",
    "DEFAULT_RESOLUTION",
    "PLANNER_NAMES",
    "CollisionChecker",
    "ExecutionResult",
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
    "SceneContact",
    "StartInCollision",
    "UnknownPlanner",
    "concatenate",
    "default_acceleration_limit",
    "execute_in_scene",
    "execute_trajectory",
    "path_length",
    "pick_and_place",
    "plan_joint_path",
    "scene_simulation",
    "scene_spec",
    "shorten_path",
    "time_parameterise",
]
