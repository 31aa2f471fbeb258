"""Overlays of graphs and plans on images (write them with :func:`graphcloth.io.write_image`).

Colours: leaves orange, junctions blue, inner and contour nodes green, edges white; plan steps
are numbered arrows from the pick to the place position.
"""

from __future__ import annotations

import cv2
import networkx as nx
import numpy as np

from planners.task import Plan
from planners.task.pick import PickPlan
from robots.checks import ArgumentValueError

__all__ = ["draw_graph", "draw_plan"]

_NODE_COLOURS = {
    "leaf": (255, 140, 0),
    "junction": (30, 110, 255),
    "inner": (40, 200, 80),
    "contour": (40, 200, 80),
}
_ARROW_COLOURS = [(230, 25, 75), (245, 130, 48), (255, 225, 25), (60, 180, 75), (0, 130, 200)]


def _canvas(image: np.ndarray) -> np.ndarray:
    """An RGB ``uint8`` copy of an RGB image, a grey image or a ``bool`` mask."""
    if image.dtype == bool:
        image = image.astype(np.uint8) * 160
    if image.ndim == 2:
        image = np.repeat(image[..., None], 3, axis=2)
    if image.dtype != np.uint8 or image.shape[2] != 3:
        raise ArgumentValueError(
            f"expected an RGB uint8 image or a mask, got {image.dtype} {image.shape}"
        )
    return image.copy()


def _scale_for(image: np.ndarray) -> float:
    """Marker scale: 1 at 160 px, growing with the image."""
    return max(min(image.shape[:2]) / 160.0, 1.0)


def draw_graph(
    image: np.ndarray,
    graph: nx.Graph,
    *,
    label_nodes: bool = True,
    node_colour: tuple[int, int, int] | None = None,
    edge_colour: tuple[int, int, int] = (255, 255, 255),
) -> np.ndarray:
    """Draw ``graph`` over ``image`` (RGB ``(H, W, 3)`` uint8 or a mask); returns a new image.

    Nodes are coloured by kind unless ``node_colour`` (RGB) is given.
    """
    canvas = _canvas(image)
    s = _scale_for(canvas)
    thickness = max(int(round(s)), 1)
    for u, v, data in graph.edges(data=True):
        if "path" in data:
            points = np.asarray(data["path"], np.int32).reshape(-1, 1, 2)
            cv2.polylines(canvas, [points], False, edge_colour, thickness, cv2.LINE_AA)
        else:
            a = tuple(int(round(c)) for c in graph.nodes[u]["pos"])
            b = tuple(int(round(c)) for c in graph.nodes[v]["pos"])
            cv2.line(canvas, a, b, edge_colour, thickness, cv2.LINE_AA)
    for node, data in graph.nodes(data=True):
        centre = tuple(int(round(c)) for c in data["pos"])
        colour = node_colour or _NODE_COLOURS.get(data.get("kind"), (200, 200, 200))
        cv2.circle(canvas, centre, int(round(2.5 * s)), colour, -1, cv2.LINE_AA)
        if label_nodes and data.get("kind") != "contour":
            cv2.putText(
                canvas,
                str(node),
                (centre[0] + 3, centre[1] - 3),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.3 * s,
                (255, 255, 0),
                thickness,
                cv2.LINE_AA,
            )
    return canvas


def draw_plan(
    image: np.ndarray,
    plan: Plan | PickPlan,
    graph: nx.Graph | dict[int, nx.Graph] | None = None,
) -> np.ndarray:
    """Draw the numbered pick -> place arrows of ``plan`` (over ``graph`` if given).

    A pick plan is drawn as numbered grasp points over its areas' graphs (``graph``: area label
    -> graph, e.g. ``PickPlanResult.graphs``), by :func:`graphcloth.grasp.draw.draw_pick_plan`.
    """
    if isinstance(plan, PickPlan):
        from graphcloth.grasp.draw import draw_pick_plan  # it imports this module

        return draw_pick_plan(_canvas(image), plan, graphs=graph)
    canvas = draw_graph(image, graph, label_nodes=False) if graph is not None else _canvas(image)
    s = _scale_for(canvas)
    thickness = max(int(round(1.5 * s)), 1)
    for k, step in enumerate(plan.steps):
        colour = _ARROW_COLOURS[k % len(_ARROW_COLOURS)]
        pick = tuple(int(round(c)) for c in step.pick.xy)
        place = tuple(int(round(c)) for c in step.place.xy)
        cv2.arrowedLine(canvas, pick, place, colour, thickness, cv2.LINE_AA, tipLength=0.15)
        cv2.circle(canvas, pick, int(round(3 * s)), colour, -1, cv2.LINE_AA)
        cv2.putText(
            canvas,
            str(k + 1),
            (pick[0] + 4, pick[1] + 4),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.4 * s,
            colour,
            thickness,
            cv2.LINE_AA,
        )
    return canvas
