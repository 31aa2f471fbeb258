"""Motion planning for one Baxter arm: OMPL in joint space over exact Pinocchio/coal collision
checks, shortcutting, time parameterisation, Cartesian moves, pick-and-place with its carries,
and execution in MuJoCo.

The names below load lazily from their modules, so that light ones (:class:`Carry`, the error
types) can be imported without OMPL, Pinocchio or MuJoCo.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "DEFAULT_CLEARANCE": "planners.motion.collision",
    "DEFAULT_RESOLUTION": "planners.motion.collision",
    "CollisionChecker": "planners.motion.collision",
    "GoalInCollision": "planners.motion.errors",
    "GoalUnreachable": "planners.motion.errors",
    "InvalidPath": "planners.motion.errors",
    "MotionPlanningError": "planners.motion.errors",
    "PlannerStatistics": "planners.motion.errors",
    "PlannerTimeout": "planners.motion.errors",
    "StartInCollision": "planners.motion.errors",
    "UnknownPlanner": "planners.motion.errors",
    "ExecutionResult": "planners.motion.execute",
    "SceneContact": "planners.motion.execute",
    "execute_in_scene": "planners.motion.execute",
    "execute_trajectory": "planners.motion.execute",
    "scene_simulation": "planners.motion.execute",
    "scene_spec": "planners.motion.execute",
    "PLANNER_NAMES": "planners.motion.ompl_planning",
    "JointPath": "planners.motion.ompl_planning",
    "plan_joint_path": "planners.motion.ompl_planning",
    "CARRY_KINDS": "planners.motion.carries",
    "Carry": "planners.motion.carries",
    "TIMINGS": "planners.motion.carries",
    "arc_waypoints": "planners.motion.carries",
    "gravity_fold_waypoints": "planners.motion.carries",
    "PickAndPlace": "planners.motion.pick_place",
    "pick_and_place": "planners.motion.pick_place",
    "MotionPlan": "planners.motion.motion_plan",
    "MotionPlanner": "planners.motion.planner",
    "path_length": "planners.motion.shortcut",
    "shorten_path": "planners.motion.shortcut",
    "default_acceleration_limit": "planners.motion.time_parameterisation",
    "time_parameterise": "planners.motion.time_parameterisation",
    "time_parameterise_through": "planners.motion.time_parameterisation",
    "GripperEvent": "planners.motion.trajectory",
    "JointTrajectory": "planners.motion.trajectory",
    "TrajectorySample": "planners.motion.trajectory",
    "TrajectorySamples": "planners.motion.trajectory",
    "concatenate": "planners.motion.trajectory",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
