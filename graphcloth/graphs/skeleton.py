"""Skeleton graph of a garment mask: nodes at end points and junctions, edges along branches."""

from __future__ import annotations

import cv2
import networkx as nx
import numpy as np

from graphcloth.graphs.attributes import (
    GraphError,
    NodeKind,
    path_length,
    quantize,
    relabel_by_position,
)
from graphcloth.graphs.medial import medial_skeleton
from graphcloth.graphs.trace import trace_skeleton
from graphcloth.masks import fill_holes, validate_mask

__all__ = ["skeleton_graph"]


def skeleton_graph(
    mask: np.ndarray,
    *,
    resolution: int | None = 128,
    min_branch_length: float | None = None,
    inner_spacing: float | None = None,
    max_hole_area: float | None = None,
    smooth_sigma: float = 1.0,
    category: str | None = None,
) -> nx.Graph:
    """Build the skeleton graph of a single-garment mask.

    The mask is cropped to the garment, brought to a working resolution, holes smaller than
    ``max_hole_area`` are filled (small holes would make spurious loops), the outline is
    smoothed, and the mask is thinned (:func:`skimage.morphology.skeletonize`). The skeleton
    is traced into nodes and edges (:func:`graphcloth.graphs.trace.trace_skeleton`), spurs
    shorter than ``min_branch_length`` are pruned shortest first, and junctions left with two
    branches are dissolved. Coordinates are mapped back to the input image.

    Parameters
    ----------
    mask
        ``bool`` ``(H, W)`` mask of one garment (see :func:`graphcloth.masks.validate_mask`).
    resolution
        Longer side, in pixels, of the garment's bounding box at which the skeleton is
        computed; larger garments are downscaled to it (thinning costs grow with garment
        width, and 128 px keeps every garment part several pixels wide). ``None`` works at the
        input resolution. Range: >= 32.
    min_branch_length
        Spurs (branches from a junction to a leaf) shorter than this, in input pixels, are
        removed. Default: 8% of the square root of the garment area.
    inner_spacing
        If given, inner nodes are added along every edge every ``inner_spacing`` input pixels.
    max_hole_area
        Holes smaller than this (input pixels) are filled first. Default: 2% of the garment area.
    smooth_sigma
        Gaussian blur (working pixels) of the mask before thinning; 0 disables it.
    category
        Garment category stored as a graph attribute, if known.

    Returns
    -------
    networkx.Graph
        Nodes ``0..N-1`` ordered by (y, x), with ``pos`` (x, y) in pixels and ``kind``
        (``"leaf"``, ``"junction"`` or ``"inner"``); edges with ``length`` (pixels) and
        ``path`` ((x, y) pixel list from the lower to the higher node id). Graph attributes:
        ``kind="skeleton"``, ``image_size=(W, H)``, ``category``.

    Raises
    ------
    GraphError
        If the mask has several separate regions (the skeleton would not be one tree) or is
        too small to have a skeleton.
    """
    mask = validate_mask(mask)
    if resolution is not None and resolution < 32:
        raise GraphError(f"resolution must be at least 32 px, got {resolution}")
    if inner_spacing is not None and inner_spacing <= 0:
        raise GraphError(f"inner_spacing must be positive, got {inner_spacing}")
    height, width = mask.shape
    x0, y0, box_w, box_h = cv2.boundingRect(mask.view(np.uint8))
    crop = mask[y0 : y0 + box_h, x0 : x0 + box_w]
    area = float(cv2.countNonZero(crop.view(np.uint8)))
    if min_branch_length is None:
        min_branch_length = 0.08 * np.sqrt(area)
    scale = 1.0
    if resolution is not None and max(box_w, box_h) > resolution:
        scale = resolution / max(box_w, box_h)
    work = crop.astype(np.float32)
    if scale != 1.0:
        size = (max(round(box_w * scale), 1), max(round(box_h * scale), 1))
        work = cv2.resize(work, size, interpolation=cv2.INTER_AREA)
    if smooth_sigma > 0:
        work = cv2.GaussianBlur(work, (0, 0), smooth_sigma)
    work = np.pad(work > 0.5, 1)
    n_regions, _ = cv2.connectedComponents(work.view(np.uint8), connectivity=8)
    if n_regions > 2:
        raise GraphError(f"mask has {n_regions - 1} separate regions; expected one garment")
    if n_regions < 2:
        raise GraphError("garment is too small to have a skeleton")
    hole_limit = 0.02 * area if max_hole_area is None else max_hole_area
    work = fill_holes(work, max_area=hole_limit * scale**2)

    traced = trace_skeleton(medial_skeleton(work))
    # Working pixel centres back to input pixel coordinates.
    sx = box_w / (work.shape[1] - 2)
    sy = box_h / (work.shape[0] - 2)
    offset = np.array([x0 - 0.5 - sx, y0 - 0.5 - sy])
    factor = np.array([sx, sy])

    def to_input(xy: np.ndarray) -> np.ndarray:
        return (xy + 0.5) * factor + offset

    graph = nx.Graph()
    for node, xy in enumerate(to_input(traced.positions)):
        graph.add_node(node, pos=tuple(quantize(xy).tolist()))
    for u, v, pixels in traced.edges:
        path = to_input(pixels.astype(np.float64))
        graph.add_edge(u, v, path=path)
    _prune_spurs(graph, min_branch_length)
    _finish(graph, inner_spacing)
    graph.graph.update(kind="skeleton", image_size=(width, height), category=category)
    return relabel_by_position(graph)


def _prune_spurs(graph: nx.Graph, min_length: float) -> None:
    """Remove leaf branches shorter than ``min_length`` from junctions, shortest first."""
    while True:
        spurs = []
        for leaf in graph.nodes:
            if graph.degree[leaf] != 1:
                continue
            (parent,) = graph.neighbors(leaf)
            length = path_length(graph.edges[leaf, parent]["path"])
            if graph.degree[parent] >= 3 and length < min_length:
                spurs.append((length, leaf, parent))
        if not spurs:
            return
        _, leaf, parent = min(spurs)
        graph.remove_node(leaf)
        if graph.degree[parent] == 2:
            _dissolve(graph, parent)


def _dissolve(graph: nx.Graph, node: int) -> None:
    """Replace a degree-2 node and its two edges by one edge with the joined path."""
    a, b = graph.neighbors(node)
    path_a = _oriented(graph, a, node)
    path_b = _oriented(graph, node, b)
    graph.remove_node(node)
    if a != b and not graph.has_edge(a, b):
        graph.add_edge(a, b, path=np.concatenate([path_a, path_b[1:]]))


def _oriented(graph: nx.Graph, u: int, v: int) -> np.ndarray:
    """The path of edge (u, v) running from ``u`` to ``v``."""
    path = graph.edges[u, v]["path"]
    start = np.asarray(graph.nodes[u]["pos"])
    first, last = path[0], path[-1]
    return path if np.sum((first - start) ** 2) <= np.sum((last - start) ** 2) else path[::-1]


def _finish(graph: nx.Graph, inner_spacing: float | None) -> None:
    """Add inner nodes, then set node kinds and the final edge attributes."""
    if inner_spacing is not None:
        for u, v in list(graph.edges):
            path = _oriented(graph, u, v)
            steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
            arc = np.concatenate([[0.0], np.cumsum(steps)])
            n_inner = int(arc[-1] // inner_spacing)
            if arc[-1] - n_inner * inner_spacing < 0.5 * inner_spacing:
                n_inner -= 1  # no inner node crowding the end node
            if n_inner <= 0:
                continue
            cuts = [int(np.searchsorted(arc, k * inner_spacing)) for k in range(1, n_inner + 1)]
            cuts = sorted(set(c for c in cuts if 0 < c < len(path) - 1))
            graph.remove_edge(u, v)
            ends = [u]
            for c in cuts:
                new = max(graph.nodes) + 1
                graph.add_node(new, pos=tuple(quantize(path[c]).tolist()))
                ends.append(new)
            ends.append(v)
            bounds = [0, *cuts, len(path) - 1]
            for k in range(len(ends) - 1):
                graph.add_edge(ends[k], ends[k + 1], path=path[bounds[k] : bounds[k + 1] + 1])
    for node in graph.nodes:
        degree = graph.degree[node]
        kind = (
            NodeKind.LEAF if degree <= 1 else NodeKind.JUNCTION if degree >= 3 else NodeKind.INNER
        )
        graph.nodes[node]["kind"] = kind.value
    for u, v in graph.edges:
        path = _oriented(graph, u, v)
        graph.edges[u, v]["path"] = path
        graph.edges[u, v]["length"] = quantize(path_length(path))
