"""Image to plan: the perception half of the pipeline, one function per plan kind.

Each function runs mask -> graph -> plan and returns every intermediate result, so that a
caller can draw, save or time each stage. The names follow one pattern: ``<kind>_plan`` (in
:mod:`planners.task`) plans over graphs, ``<kind>_plan_from_image(s)`` (here) from images, and
``run_<kind>_episode`` (in :mod:`graphcloth.pipeline`) executes a plan on a simulated scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from graphcloth.graphs import contour_graph, skeleton_graph
from graphcloth.masks import garment_mask, validate_mask
from planners.task import Plan, flatten_plan, fold_plan

__all__ = [
    "FlattenPlanFromImages",
    "FoldPlanFromImage",
    "flatten_plan_from_images",
    "fold_plan_from_image",
    "fold_skeleton",
]


@dataclass(frozen=True)
class FoldPlanFromImage:
    """The stages of :func:`fold_plan_from_image`: ``mask`` (H, W) bool, ``skeleton`` graph,
    ``plan``."""

    mask: np.ndarray
    skeleton: nx.Graph
    plan: Plan


@dataclass(frozen=True)
class FlattenPlanFromImages:
    """The stages of :func:`flatten_plan_from_images`: both masks, both contour graphs, the
    ``plan``."""

    current_mask: np.ndarray
    target_mask: np.ndarray
    current: nx.Graph
    target: nx.Graph
    plan: Plan


def _mask_of(image: np.ndarray) -> np.ndarray:
    """A garment mask from an RGB image, or the mask itself when given one."""
    return validate_mask(image) if image.ndim == 2 else garment_mask(image)


def fold_skeleton(
    mask: np.ndarray, *, category: str | None = None, inner_spacing: float | None = 0.25
) -> nx.Graph:
    """The skeleton graph fold plans are made on: inner nodes every ``inner_spacing`` times the
    square root of the garment area (``None``: none)."""
    spacing = None if inner_spacing is None else inner_spacing * float(np.sqrt(mask.sum()))
    return skeleton_graph(mask, category=category, inner_spacing=spacing)


def fold_plan_from_image(
    image: np.ndarray,
    *,
    category: str | None = None,
    up: tuple[float, float] = (0.0, -1.0),
    inner_spacing: float | None = 0.25,
) -> FoldPlanFromImage:
    """Plan the folds of the garment in ``image`` (RGB ``(H, W, 3)`` uint8, or a bool mask).

    ``inner_spacing`` (a fraction of the square root of the garment area) adds inner skeleton
    nodes along long branches, so that folds that end mid-garment (a waist without corner
    leaves, say) have a node to place on; ``None`` adds none. See
    :func:`graphcloth.masks.garment_mask`, :func:`graphcloth.graphs.skeleton_graph` and
    :func:`planners.task.fold_plan` for the stages and their errors.
    """
    mask = _mask_of(image)
    skeleton = fold_skeleton(mask, category=category, inner_spacing=inner_spacing)
    return FoldPlanFromImage(mask, skeleton, fold_plan(skeleton, category=category, up=up))


def flatten_plan_from_images(
    current_image: np.ndarray,
    target_image: np.ndarray,
    *,
    n_nodes: int = 64,
    max_steps: int = 4,
    category: str | None = None,
) -> FlattenPlanFromImages:
    """Plan flattening from an image of the current garment state to one of its target state.

    Both images are RGB ``(H, W, 3)`` uint8 or bool masks; both contours get ``n_nodes`` nodes.
    """
    current_mask, target_mask = _mask_of(current_image), _mask_of(target_image)
    current = contour_graph(current_mask, n_nodes=n_nodes, category=category)
    target = contour_graph(target_mask, n_nodes=n_nodes, category=category)
    plan = flatten_plan(current, target, max_steps=max_steps)
    return FlattenPlanFromImages(current_mask, target_mask, current, target, plan)
