"""Overlay of a pick plan: the areas tinted, their graphs, and numbered grasp points in order."""

from __future__ import annotations

from collections.abc import Mapping

import cv2
import networkx as nx
import numpy as np

from graphcloth.draw import draw_graph
from planners.task.pick import PickPlan
from robots.checks import ArgumentValueError

__all__ = ["draw_pick_plan"]

_AREA_COLOURS = [(230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48)]


def draw_pick_plan(
    image: np.ndarray,
    plan: PickPlan,
    *,
    labels: np.ndarray | None = None,
    graphs: Mapping[int, nx.Graph] | None = None,
) -> np.ndarray:
    """Draw a pick plan over an RGB image; returns a new ``(H, W, 3)`` uint8 image.

    Parameters
    ----------
    image : np.ndarray of uint8, shape (H, W, 3)
        RGB.
    plan : PickPlan
    labels : np.ndarray of int, shape (H, W), or None
        The areas; each area of the plan is tinted in its own colour.
    graphs : mapping of int to networkx.Graph, or None
        Area graphs (e.g. :attr:`PickPlanResult.graphs`), drawn without node labels.

    Returns
    -------
    np.ndarray of uint8, shape (H, W, 3)
    """
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise ArgumentValueError(f"expected an RGB uint8 image, got {image.dtype} {image.shape}")
    if (image.shape[1], image.shape[0]) != tuple(plan.image_size):
        raise ArgumentValueError(
            f"image is {image.shape[1]}x{image.shape[0]}, plan is {plan.image_size}"
        )
    canvas = image.copy()
    if labels is not None:
        if labels.shape != image.shape[:2]:
            raise ArgumentValueError(
                f"labels shape {labels.shape} differs from image {image.shape[:2]}"
            )
        for k, step in enumerate(plan.steps):
            area = labels == step.area
            tint = np.array(_AREA_COLOURS[k % len(_AREA_COLOURS)], np.float64)
            canvas[area] = (0.55 * canvas[area] + 0.45 * tint).astype(np.uint8)
    for graph in (graphs or {}).values():
        canvas = draw_graph(canvas, graph, label_nodes=False)
    scale = max(min(canvas.shape[:2]) / 160.0, 1.0)
    thickness = max(int(round(1.5 * scale)), 1)
    for k, step in enumerate(plan.steps):
        centre = tuple(int(round(c)) for c in step.pick.xy)
        cv2.drawMarker(
            canvas, centre, (255, 255, 255), cv2.MARKER_CROSS, int(8 * scale), thickness + 1
        )
        cv2.drawMarker(canvas, centre, (0, 0, 0), cv2.MARKER_CROSS, int(8 * scale), thickness)
        cv2.putText(
            canvas,
            str(k + 1),
            (centre[0] + 5, centre[1] - 5),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.45 * scale,
            (255, 255, 255),
            thickness,
            cv2.LINE_AA,
        )
    return canvas
