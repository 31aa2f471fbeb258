"""Pick nodes: each cloth area -> its mask -> contour and skeleton graphs, depth on the nodes.

An area's graphs are built on its *graph mask*: the area opened with a 3 x 3 square (parts
thinner than 3 pixels, which no gripper takes, are left out) and, of what remains, the largest
8-connected part; the skeleton is traced at 128 pixels (the graph API's default) unless that
splits the part, then at full resolution.

Each node gets ``depth`` (metres): the median depth of the area's pixels within ``window``
pixels of the node (contour nodes lie on the boundary, so the window is taken inside the area
only, away from whatever lies next to it). Depth is ``None`` on every node when no depth image
is given. These nodes are what pick plans choose among.
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from graphcloth.graphs import GraphError, contour_graph, skeleton_graph
from robots.checks import ArgumentValueError

from .interface import Segmentation


@dataclass(frozen=True, eq=False)
class AreaGraphs:
    """One cloth area and its graphs.

    Attributes
    ----------
    area : int, the area's label (1..K)
    mask : (H, W) bool, the area
    graph_mask : (H, W) bool, the part of the area the graphs describe
    confidence : float in [0, 1]
    contour : networkx.Graph, nodes with ``pos`` (x, y) pixels and ``depth`` (metres or None)
    skeleton : networkx.Graph, the same node attributes
    depth : float or None, the area's median depth, metres
    """

    area: int
    mask: np.ndarray
    graph_mask: np.ndarray
    confidence: float
    contour: nx.Graph
    skeleton: nx.Graph
    depth: float | None


def node_depths(graph: nx.Graph, mask: np.ndarray, depth: np.ndarray, *, window: int = 3) -> None:
    """Set each node's ``depth`` to the median depth of ``mask`` pixels near it (in place).

    Raises
    ------
    ValueError
        If a node has no area pixel with finite depth within ``window`` pixels.
    """
    height, width = mask.shape
    for node, data in graph.nodes(data=True):
        x, y = (int(round(c)) for c in data["pos"])
        ys = slice(max(y - window, 0), min(y + window + 1, height))
        xs = slice(max(x - window, 0), min(x + window + 1, width))
        values = depth[ys, xs][mask[ys, xs]]
        values = values[np.isfinite(values)]
        if values.size == 0:
            raise ArgumentValueError(
                f"node {node} at {(x, y)} has no area pixel with finite depth within {window} px"
            )
        data["depth"] = float(np.median(values))


def area_graphs(
    segmentation: Segmentation,
    depth: np.ndarray | None = None,
    *,
    contour_nodes: int = 32,
    min_pixels: int = 64,
) -> list[AreaGraphs]:
    """Contour and skeleton graphs of every area of ``segmentation``.

    Parameters
    ----------
    segmentation : Segmentation
    depth : (H, W) float32 metres, optional
    contour_nodes : int, nodes of each contour graph (fewer on small areas: a quarter of the
        boundary's pixels at most)
    min_pixels : int
        Areas smaller than this are skipped (no graph fits them).

    Returns
    -------
    list of AreaGraphs, in area order
    """
    labels = segmentation.labels
    if depth is not None and np.shape(depth) != labels.shape:
        raise ArgumentValueError(f"depth {np.shape(depth)} must match the labels {labels.shape}")
    found = []
    for area in range(1, segmentation.n_areas + 1):
        mask = labels == area
        part = graph_mask(mask)
        if part.sum() < min_pixels:
            continue
        boundary = int(part.sum() - _eroded(part).sum())
        contour = contour_graph(part, n_nodes=max(3, min(contour_nodes, boundary // 4)))
        try:
            skeleton = skeleton_graph(part)
        except GraphError:
            skeleton = skeleton_graph(part, resolution=None)
        area_depth = None
        for graph in (contour, skeleton):
            if depth is None:
                nx.set_node_attributes(graph, None, "depth")
            else:
                node_depths(graph, part, depth)
        if depth is not None:
            area_depth = float(np.median(depth[mask]))
        found.append(
            AreaGraphs(
                area=area,
                mask=mask,
                graph_mask=part,
                confidence=float(segmentation.confidence[area - 1]),
                contour=contour,
                skeleton=skeleton,
                depth=area_depth,
            )
        )
    return found


def graph_mask(mask: np.ndarray) -> np.ndarray:
    """The largest 8-connected part of ``mask`` after a 3 x 3 opening (bool, same shape)."""
    import cv2

    opened = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    count, parts, stats, _ = cv2.connectedComponentsWithStats(opened, connectivity=8)
    if count <= 1:
        return np.zeros_like(mask, dtype=bool)
    return parts == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))


def _eroded(mask: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)


def draw_area_graphs(image: np.ndarray, areas: list[AreaGraphs]) -> np.ndarray:
    """The image with every area tinted and its skeleton and contour graphs drawn."""
    import cv2

    from graphcloth.draw import draw_graph

    canvas = np.asarray(image, dtype=np.uint8).copy()
    if canvas.ndim == 2:
        canvas = cv2.cvtColor(canvas, cv2.COLOR_GRAY2RGB)
    palette = area_palette(len(areas))
    for colour, found in zip(palette, areas, strict=True):
        canvas[found.mask] = (0.55 * canvas[found.mask] + 0.45 * colour).astype(np.uint8)
    for colour, found in zip(palette, areas, strict=True):
        canvas = draw_graph(
            canvas, found.contour, label_nodes=False, node_colour=tuple(int(c) for c in colour)
        )
        canvas = draw_graph(canvas, found.skeleton, label_nodes=False)
    return canvas


def area_palette(n: int) -> np.ndarray:
    """``n`` distinct RGB colours, uint8 (n, 3)."""
    import cv2

    hues = (np.arange(n) * 137.5) % 180
    hsv = np.stack([hues, np.full(n, 200), np.full(n, 255)], axis=1).astype(np.uint8)
    return cv2.cvtColor(hsv[None], cv2.COLOR_HSV2RGB)[0]
