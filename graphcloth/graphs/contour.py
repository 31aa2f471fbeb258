"""Contour graph of a garment mask: the outer boundary resampled evenly, as a ring."""

from __future__ import annotations

import cv2
import networkx as nx
import numpy as np

from graphcloth.graphs.attributes import GraphError, quantize
from graphcloth.graphs.region import single_garment
from planners.task.checks import check_category_name
from planners.task.schema import CATEGORY, IMAGE_SIZE, KIND, LENGTH, POS, GraphKind, NodeKind
from robots.checks import check_integer
from robots.geometry import signed_area

__all__ = ["contour_graph", "outer_contour", "resample_closed"]


def outer_contour(mask: np.ndarray) -> np.ndarray:
    """Outer boundary of the garment of ``mask``, as ``(K, 2)`` float64 (x, y) pixels.

    The garment is the one region :func:`graphcloth.graphs.region.single_garment` accepts
    (its errors are raised here too).

    The boundary runs through the centres of the region's border pixels, clockwise on screen
    (counter-clockwise with y pointing up), starting at its top-most, then left-most pixel.
    """
    mask = single_garment(mask)
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    points = max(contours, key=cv2.contourArea)[:, 0, :].astype(np.float64)
    # Shoelace area in image coordinates (y down): positive means clockwise on screen.
    if signed_area(points) < 0:
        points = points[::-1]
    start = np.lexsort((points[:, 0], points[:, 1]))[0]
    return np.roll(points, -start, axis=0)


def resample_closed(points: np.ndarray, n_points: int) -> np.ndarray:
    """Resample a closed polyline ``(K, 2)`` to ``n_points`` points evenly spaced by arc length.

    The first point is kept; the result keeps the polyline's direction.
    """
    closed = np.vstack([points, points[:1]])
    steps = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    targets = np.arange(n_points) * (arc[-1] / n_points)
    x = np.interp(targets, arc, closed[:, 0])
    y = np.interp(targets, arc, closed[:, 1])
    return np.stack([x, y], axis=1)


def contour_graph(mask: np.ndarray, *, n_nodes: int = 64, category: str | None = None) -> nx.Graph:
    """Build the contour graph of a single-garment mask.

    Parameters
    ----------
    mask
        ``bool`` ``(H, W)`` mask of one garment.
    n_nodes
        Number of nodes, evenly spaced by arc length along the outer contour. Range: integer >= 3,
        and at most the number of boundary pixels.
    category
        Garment category stored as a graph attribute, if known.

    Returns
    -------
    networkx.Graph
        A ring: node ``i`` is joined to ``i + 1 (mod N)``. Nodes carry ``pos`` (x, y) pixels on
        the boundary and ``kind="contour"``; edges carry ``length`` (pixels). Node 0 is the
        top-most boundary point and the ring runs clockwise on screen. Graph attributes:
        ``kind="contour"``, ``image_size=(W, H)``, ``category``.

    Raises
    ------
    graphcloth.masks.MaskError
        Not a usable mask, or no garment pixel.
    GraphError
        Several garments or a garment too small (the rule of
        :func:`graphcloth.graphs.region.single_garment`, the same as for skeleton graphs), or
        ``n_nodes`` above the number of boundary pixels.
    TypeError, ValueError
        ``n_nodes`` not an integer >= 3, ``category`` not a string.
    """
    n_nodes = check_integer(n_nodes, "n_nodes", minimum=3)
    category = check_category_name(category)
    boundary = outer_contour(mask)
    height, width = mask.shape
    if n_nodes > len(boundary):
        raise GraphError(
            f"n_nodes={n_nodes} exceeds the {len(boundary)} boundary pixels of the garment"
        )
    positions = quantize(resample_closed(boundary, n_nodes))
    graph = nx.Graph(
        **{
            KIND: GraphKind.CONTOUR.value,
            IMAGE_SIZE: (width, height),
            CATEGORY: category,
        }
    )
    for node, xy in enumerate(positions):
        graph.add_node(node, **{POS: tuple(xy.tolist()), KIND: NodeKind.CONTOUR.value})
    for node in range(n_nodes):
        nxt = (node + 1) % n_nodes
        length = quantize(float(np.linalg.norm(positions[nxt] - positions[node])))
        graph.add_edge(node, nxt, **{LENGTH: length})
    return graph
