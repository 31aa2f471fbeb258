"""From a segmented RGB-D view to a pick plan: grasp every area, attach to its graph, order."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import ndimage

from graphcloth.grasp.areas import grasp_areas
from planners.task.pick import PickPlanResult, PixelToWorld, Place, area_depths, pick_plan
from robots.camera import PinholeCamera
from robots.checks import ArgumentValueError

__all__ = ["GRAPH_KINDS", "plan_picks"]

#: Which graph of each area the grasp nodes join (``"none"``: plans without nodes).
GRAPH_KINDS = ("skeleton", "contour", "none")


def _component_at(area: np.ndarray, xy: tuple[float, float]) -> np.ndarray:
    """The connected part (8-connected) of ``area`` that holds pixel ``xy``."""
    parts, _ = ndimage.label(area, structure=np.ones((3, 3), bool))
    return parts == parts[int(round(xy[1])), int(round(xy[0]))]


def plan_picks(
    labels: np.ndarray,
    depth: np.ndarray,
    *,
    camera: PinholeCamera | PixelToWorld,
    place: Place,
    strategy: str = "wrinkles",
    graph: str = "skeleton",
    order: str = "top",
    min_pixels: int = 200,
    failed: Sequence[tuple[float, float]] = (),
    node_radius: float = 5.0,
    **options: object,
) -> PickPlanResult:
    """A pick plan over the areas of a label image, one grasp per area.

    Parameters
    ----------
    labels : np.ndarray of int, shape (H, W)
        0 = not cloth, 1..K = cloth areas (a segmentation's output).
    depth : np.ndarray of float, shape (H, W)
        Metres along the optical axis.
    camera : PinholeCamera or callable
        Pixel + depth -> world, as :func:`planners.task.pick.pick_plan` takes it.
    place : Place
        Where every item is released (the basket).
    strategy : str
        A key of :data:`graphcloth.grasp.STRATEGIES` (default ``"wrinkles"``).
    graph : str
        One of :data:`GRAPH_KINDS` (default ``"skeleton"``). An area seen in several pieces
        (an item partly covered) gets the graph of the piece that holds its grasp point.
    order : str
        ``"top"`` (default) or ``"cluster"`` (:data:`planners.task.pick.ORDERS`).
    min_pixels : int
        Areas with fewer pixels are not picked (default 200).
    failed : sequence of (x, y)
        Recently failed grasp pixels, for the filter chain.
    node_radius : float
        Pixels; a grasp point farther from every graph node becomes a node (default 5).
    **options
        Keyword options of the strategy.

    Returns
    -------
    PickPlanResult

    Raises
    ------
    ValueError
        (:class:`~graphcloth.grasp.GraspError`, :class:`~planners.task.PlanError`,
        :class:`~graphcloth.graphs.GraphError`) no area large enough, an area without a grasp
        point or a graph, or bad inputs; the message names the area.
    """
    if graph not in GRAPH_KINDS:
        raise ArgumentValueError(f"graph must be one of {GRAPH_KINDS}, got {graph!r}")
    points = grasp_areas(
        labels, depth, strategy=strategy, min_pixels=min_pixels, failed=failed, **options
    )
    if not points:
        raise ArgumentValueError(f"no area has {min_pixels} pixels or more")
    labels = np.asarray(labels)
    graphs = None
    if graph != "none":
        from graphcloth.graphs import contour_graph, skeleton_graph

        build = skeleton_graph if graph == "skeleton" else contour_graph
        graphs = {}
        for k, grasp in points.items():
            try:
                graphs[k] = build(_component_at(labels == k, grasp.best.xy))
            except ValueError as error:
                raise type(error)(f"area {k}: {error}") from error
    picked = np.where(np.isin(labels, list(points)), labels, 0)
    return pick_plan(
        {k: p.best for k, p in points.items()},
        camera=camera,
        place=place,
        image_size=(labels.shape[1], labels.shape[0]),
        depths=area_depths(picked, depth),
        graphs=graphs,
        order=order,
        node_radius=node_radius,
    )
