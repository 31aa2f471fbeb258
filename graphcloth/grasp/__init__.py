"""Grasp points on cloth areas: one interface (area + depth -> ranked points), five strategies.

- :func:`grasp_wrinkles` — the reference: the depth window most like a Gaussian wrinkle;
- :func:`grasp_chamfer` — the point farthest from the area's boundary;
- :func:`grasp_filter_chain` — the bin-picking study's filters, then nearest the centroid;
- :func:`grasp_centroid`, :func:`grasp_highest` — baselines.

:func:`grasp_areas` runs one of them (by name, :data:`STRATEGIES`) over a label image, and
:func:`plan_picks` turns a label image and its depth into a pick plan.
"""

from graphcloth.grasp.areas import STRATEGIES, grasp_areas
from graphcloth.grasp.base import GraspCandidate, GraspError, GraspPoints
from graphcloth.grasp.chamfer import grasp_chamfer
from graphcloth.grasp.filter_chain import FilterResult, filter_points, grasp_filter_chain
from graphcloth.grasp.picking import plan_picks
from graphcloth.grasp.simple import grasp_centroid, grasp_highest
from graphcloth.grasp.wrinkles import (
    WrinkleFit,
    WrinkleScores,
    fit_wrinkle_model,
    grasp_wrinkles,
    wrinkle_feature,
    wrinkle_scores,
)

__all__ = [
    "STRATEGIES",
    "FilterResult",
    "GraspCandidate",
    "GraspError",
    "GraspPoints",
    "WrinkleFit",
    "WrinkleScores",
    "filter_points",
    "fit_wrinkle_model",
    "grasp_areas",
    "grasp_centroid",
    "grasp_chamfer",
    "grasp_filter_chain",
    "grasp_highest",
    "grasp_wrinkles",
    "plan_picks",
    "wrinkle_feature",
    "wrinkle_scores",
]
