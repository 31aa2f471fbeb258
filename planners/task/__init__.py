"""Task planning: fold, flatten and pick plans as steps over garment graph nodes.

The graph schema the plans read (node and graph kinds, attribute names) is defined here, in
:mod:`planners.task.schema`, and re-exported by :mod:`graphcloth.graphs`, which builds the graphs.
"""

from planners.task.flatten import (
    MATCHES,
    Correspondence,
    contour_correspondence,
    flatten_error,
    flatten_plan,
    flatten_score,
    match_nodes,
    warped_correspondence,
)
from planners.task.flatten_gain import predicted_flatten_error
from planners.task.fold import FOLD_STEPS, fold_plan, leaf_parent
from planners.task.grasp_node import attach_grasp_node
from planners.task.pick import (
    Pick,
    PickPlan,
    PickPlanResult,
    Place,
    area_depths,
    camera_from_arrays,
    pick_plan,
)
from planners.task.plan import Plan, PlanError, PlanKind, Step, Target, load_plan
from planners.task.schema import GraphKind, NodeKind

__all__ = [
    "FOLD_STEPS",
    "MATCHES",
    "Correspondence",
    "GraphKind",
    "NodeKind",
    "Pick",
    "PickPlan",
    "PickPlanResult",
    "Place",
    "Plan",
    "PlanError",
    "PlanKind",
    "Step",
    "Target",
    "area_depths",
    "attach_grasp_node",
    "camera_from_arrays",
    "contour_correspondence",
    "flatten_error",
    "flatten_plan",
    "flatten_score",
    "match_nodes",
    "fold_plan",
    "leaf_parent",
    "load_plan",
    "pick_plan",
    "predicted_flatten_error",
    "warped_correspondence",
]
