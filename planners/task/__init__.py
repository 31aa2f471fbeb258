"""Task planning: fold and flatten plans as (pick node, place node) steps over garment graphs.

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
from planners.task.fold import FOLD_STEPS, fold_plan, leaf_parent
from planners.task.plan import Plan, PlanError, PlanKind, Step, Target
from planners.task.schema import GraphKind, NodeKind

__all__ = [
    "FOLD_STEPS",
    "MATCHES",
    "Correspondence",
    "GraphKind",
    "NodeKind",
    "Plan",
    "PlanError",
    "PlanKind",
    "Step",
    "Target",
    "contour_correspondence",
    "flatten_error",
    "flatten_plan",
    "flatten_score",
    "match_nodes",
    "fold_plan",
    "leaf_parent",
    "warped_correspondence",
]
