"""Fold plans in a garment's frame: the right planner for each category, given ``up``.

Towels fold corners onto corners (:mod:`planners.task.fold_towel`); trousers and shorts carry
each leg's outer corner over the centre line, with the cuff corners that pruning removed put
back (:mod:`planners.task.fold_bottoms`); every other category uses
:func:`planners.task.fold_plan`.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from graphcloth.garments.towel import TOWEL
from graphcloth.graphs import skeleton_graph
from planners.task import Plan, fold_plan
from planners.task.fold_bottoms import legs_fold_plan, with_leg_corners
from planners.task.fold_towel import towel_fold_plan

__all__ = ["FoldInFrame", "plan_in_frame"]


@dataclass(frozen=True)
class FoldInFrame:
    """A fold plan made in an estimated frame: the ``skeleton`` it names nodes of (with any
    leg corners added) and the ``plan``."""

    skeleton: nx.Graph
    plan: Plan


def plan_in_frame(
    mask: np.ndarray,
    category: str,
    up: tuple[float, float],
    *,
    inner_spacing: float = 0.25,
) -> FoldInFrame:
    """The fold plan of ``category`` on ``mask`` with the garment's ``up``: towels and legged
    garments by their own planners (legs with their outer cuff corners added, see
    :func:`planners.task.fold_bottoms.with_leg_corners`), the rest by
    :func:`planners.task.fold_plan`. ``inner_spacing`` is a share of the area's square root.
    """
    skeleton = skeleton_graph(mask, inner_spacing=inner_spacing * float(np.sqrt(mask.sum())))
    if category == TOWEL:
        return FoldInFrame(skeleton, towel_fold_plan(skeleton, up=up))
    if category in ("trousers", "shorts"):
        skeleton = with_leg_corners(skeleton, mask, up=up)
        return FoldInFrame(skeleton, legs_fold_plan(skeleton, category=category, up=up))
    return FoldInFrame(skeleton, fold_plan(skeleton, category=category, up=up))
