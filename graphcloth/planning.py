"""Image to plan: the perception half of the pipeline, one function per plan kind.

Each function runs mask -> graph -> plan and returns every intermediate result, so that a
caller can draw, save or time each stage. The names follow one pattern: ``<kind>_plan`` (in
:mod:`planners.task`) plans over graphs, ``<kind>_plan_from_image(s)`` (here) from images, and
``run_<kind>_episode`` (in :mod:`graphcloth.pipeline`) executes a plan on a simulated scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import cv2
import networkx as nx
import numpy as np

from graphcloth.category import MaskClassifier
from graphcloth.graphs import contour_graph, skeleton_graph
from graphcloth.masks import MaskError, garment_mask, validate_mask
from graphcloth.orientation import GarmentFrame, estimate_frame
from graphcloth.photo_mask import MaskEstimate, estimate_garment_mask
from planners.task import Plan, flatten_plan, fold_plan

if TYPE_CHECKING:  # torch loads only when an encoder classifier is passed
    from graphcloth.learn.category_encoder import EncoderClassifier

__all__ = [
    "FlattenPlanFromImages",
    "FoldPlanFromImage",
    "flatten_plan_from_images",
    "fold_plan_from_image",
    "fold_skeleton",
]


@dataclass(frozen=True)
class FoldPlanFromImage:
    """The stages of :func:`fold_plan_from_image`.

    ``mask`` (H, W) bool, ``skeleton`` graph and ``plan``; ``mask_estimate`` (``None`` when
    given a mask), ``frame`` (``None`` when both up and category were given), the ``up`` and
    ``category`` planned with, and ``doubts`` (words, empty when none: a doubtful category,
    a doubtful mask accepted, a part found folded under).
    """

    mask: np.ndarray
    skeleton: nx.Graph
    plan: Plan
    mask_estimate: MaskEstimate | None = None
    frame: GarmentFrame | None = None
    up: tuple[float, float] = (0.0, -1.0)
    category: str | None = None
    doubts: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """The plan's JSON with the frame (up, mirror flag, category, confidences, left/right
        convention) and the doubts."""
        frame = self.frame.to_json() if self.frame is not None else {}
        frame |= {"up": [float(self.up[0]), float(self.up[1])], "category": self.category}
        return {**self.plan.to_json(), "frame": frame, "doubts": list(self.doubts)}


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
    # The garment's area in pixels (also of a 0/255 mask) by OpenCV's count, ~15x faster
    # than mask.sum().
    mask = validate_mask(mask)
    area = cv2.countNonZero(mask.view(np.uint8))
    spacing = None if inner_spacing is None else inner_spacing * float(np.sqrt(area))
    return skeleton_graph(mask, category=category, inner_spacing=spacing)


def fold_plan_from_image(
    image: np.ndarray,
    *,
    category: str | None = None,
    up: tuple[float, float] | None = None,
    inner_spacing: float | None = 0.25,
    accept_doubtful_mask: bool = False,
    category_model: EncoderClassifier | None = None,
    classifier: MaskClassifier | None = None,
) -> FoldPlanFromImage:
    """Plan the folds of the garment in ``image`` (RGB ``(H, W, 3)`` uint8, or a bool mask).

    ``up`` (image coordinates, from the garment's bottom to its top) and ``category`` are
    found from the mask when ``None`` (:func:`graphcloth.orientation.estimate_frame`), and the
    plan is made in that frame by :func:`graphcloth.framed_fold.plan_in_frame` (towels, and
    legs carried over the centre line for trousers and shorts, a leaf put at the fold's edge of
    a part that lies folded under); a doubtful category is planned on and listed in
    ``doubts``, and so is each part found folded under. When both are given, the plan is
    :func:`planners.task.fold_plan` on :func:`fold_skeleton`, as the simulated episodes use
    it. A doubtful RGB mask (:class:`graphcloth.photo_mask.MaskEstimate`) raises
    :class:`~graphcloth.masks.MaskError` unless ``accept_doubtful_mask``. ``inner_spacing`` (a
    fraction of the square root of the garment area) adds inner skeleton nodes along long
    branches, so that folds that end mid-garment have a node to place on. ``category_model``
    (a :class:`graphcloth.learn.category_encoder.EncoderClassifier`) finds the category from
    the SimCLR encoder's features instead of the mask classifier (see
    :func:`graphcloth.orientation.estimate_frame`). ``classifier`` is the mask classifier
    (:func:`graphcloth.category.load_classifier`; ``None``: the shipped one, read
    once per process).
    """
    doubts: list[str] = []
    mask_estimate = None
    if image.ndim == 2:
        mask = validate_mask(image)
    else:
        mask_estimate = estimate_garment_mask(image)
        mask = mask_estimate.mask
        if mask_estimate.doubtful:
            if not accept_doubtful_mask:
                raise MaskError(
                    "the garment mask is doubtful (" + "; ".join(mask_estimate.doubts) + "):"
                    " not planning on it (accept_doubtful_mask=True plans anyway)"
                )
            doubts += [f"mask: {doubt}" for doubt in mask_estimate.doubts]
    if up is not None and category is not None:
        skeleton = fold_skeleton(mask, category=category, inner_spacing=inner_spacing)
        plan = fold_plan(skeleton, category=category, up=up)
        return FoldPlanFromImage(
            mask, skeleton, plan, mask_estimate, None, tuple(up), category, tuple(doubts)
        )
    # framed_fold imports planners' fold modules.
    from graphcloth.framed_fold import garment_plan_in_frame, plan_in_frame

    frame = estimate_frame(mask, classifier=classifier, category_model=category_model)
    if up is None:
        up = frame.orientation.up
    if category is None:
        category = frame.category.category
        if frame.category.doubtful:
            doubts.append(f"category: {category!r} at probability {frame.category.confidence:.2f}")
    spacing = inner_spacing or 0.25
    if mask_estimate is None:
        folded = plan_in_frame(mask, category, up, inner_spacing=spacing)
    else:
        # The photograph mask has passed the one-garment rule: its box and area are the rule's.
        pixels = mask.view(np.uint8)
        found = (mask, cv2.boundingRect(pixels), cv2.countNonZero(pixels))
        folded = garment_plan_in_frame(found, category, up, inner_spacing=spacing)
    doubts += [f"plan: {doubt}" for doubt in folded.doubts]
    return FoldPlanFromImage(
        mask, folded.skeleton, folded.plan, mask_estimate, frame, tuple(up), category, tuple(doubts)
    )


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
