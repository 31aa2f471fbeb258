"""Skeleton graph of a garment mask: nodes at end points and junctions, edges along branches."""

from __future__ import annotations

import cv2
import networkx as nx
import numpy as np
from numba import njit

from graphcloth.graphs.attributes import GraphError, quantize_float
from graphcloth.graphs.medial import medial_skeleton
from graphcloth.graphs.plain_graph import PlainGraph
from graphcloth.graphs.region import garment_in_box
from graphcloth.graphs.summation import pairwise_sum
from graphcloth.graphs.trace import trace_skeleton
from graphcloth.masks import fill_holes, framed
from planners.task.checks import check_category_name
from planners.task.schema import CATEGORY, IMAGE_SIZE, KIND, LENGTH, PATH, POS, GraphKind, NodeKind
from robots.checks import check_integer, check_number

__all__ = ["MAX_SMOOTH_SIGMA", "garment_skeleton_graph", "skeleton_graph"]

#: Largest ``smooth_sigma`` (working pixels): a blur wider than a garment at the default
#: resolution erases it, and the blur kernel (about 6 sigma wide) must stay small.
MAX_SMOOTH_SIGMA = 32.0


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
    smoothed, and the mask is thinned into a medial skeleton that keeps the branches into
    convex corners (:func:`graphcloth.graphs.medial.medial_skeleton`). The skeleton is traced
    into nodes and edges (:func:`graphcloth.graphs.trace.trace_skeleton`), insignificant leaf
    branches are pruned (see ``min_branch_length``), and junctions left with two branches are
    dissolved. Coordinates are mapped back to the input image.

    Parameters
    ----------
    mask
        ``bool`` ``(H, W)`` mask of one garment (see :func:`graphcloth.masks.validate_mask`).
    resolution
        Longer side, in pixels, of the garment's bounding box at which the skeleton is
        computed; larger garments are downscaled to it (thinning costs grow with garment
        width, and 128 px keeps every garment part several pixels wide). ``None`` works at the
        input resolution. Range: integer >= 32.
    min_branch_length
        Leaf branches that stick out of the disk inscribed at their junction by less than
        this (input pixels) are pruned. Default: 8% of the square root of the garment area.
        Range: finite, >= 0.
    inner_spacing
        If given, inner nodes are added along every edge every ``inner_spacing`` input pixels.
        Range: finite, >= 1 (inner nodes are pixels of the branch).
    max_hole_area
        Holes smaller than this (input pixels) are filled first. Default: 2% of the garment area.
        Range: >= 0; ``inf`` fills every hole.
    smooth_sigma
        Gaussian blur (working pixels) of the mask before thinning; 0 disables it. It rounds
        concave corners (armpits) too, so nodes there may lie up to about ``smooth_sigma``
        working pixels outside the garment. Range: [0, :data:`MAX_SMOOTH_SIGMA`].
    category
        Garment category stored as a graph attribute, if known (a string or ``None``).

    Returns
    -------
    networkx.Graph
        Nodes ``0..N-1`` ordered by (y, x), with ``pos`` (x, y) in pixels and ``kind``
        (``"leaf"``, ``"junction"`` or ``"inner"``); edges with ``length`` (pixels) and
        ``path`` ((x, y) pixel list from the lower to the higher node id). Graph attributes:
        ``kind="skeleton"``, ``image_size=(W, H)``, ``category``.

    Raises
    ------
    graphcloth.masks.MaskError
        Not a usable mask, or no garment pixel.
    GraphError
        Several garments or a garment too small (the rule of
        :func:`graphcloth.graphs.region.single_garment`), or a garment that breaks apart or
        vanishes at the working resolution.
    TypeError, ValueError
        A parameter of the wrong type or outside its range (the message names it).
    """
    return garment_skeleton_graph(
        garment_in_box(mask),
        resolution=resolution,
        min_branch_length=min_branch_length,
        inner_spacing=inner_spacing,
        max_hole_area=max_hole_area,
        smooth_sigma=smooth_sigma,
        category=category,
    )


def garment_skeleton_graph(
    found: tuple[np.ndarray, tuple[int, int, int, int], int],
    *,
    resolution: int | None = 128,
    min_branch_length: float | None = None,
    inner_spacing: float | None = None,
    max_hole_area: float | None = None,
    smooth_sigma: float = 1.0,
    category: str | None = None,
) -> nx.Graph:
    """:func:`skeleton_graph` of a mask that has passed the one-garment rule: ``found`` is
    what :func:`graphcloth.graphs.region.garment_in_box` gives for it (the garment, its box,
    its area). A caller that needs the box or the area too, or makes several graphs of one
    mask (at other smoothings), applies the rule once; the options and what is raised are
    :func:`skeleton_graph`'s."""
    mask, (x0, y0, box_w, box_h), pixel_area = found
    if resolution is not None:
        resolution = check_integer(resolution, "resolution", minimum=32)
    if min_branch_length is not None:
        min_branch_length = check_number(min_branch_length, "min_branch_length", minimum=0.0)
    if inner_spacing is not None:
        inner_spacing = check_number(inner_spacing, "inner_spacing", minimum=1.0)
    if max_hole_area is not None:
        max_hole_area = check_number(max_hole_area, "max_hole_area", minimum=0.0, allow_inf=True)
    smooth_sigma = check_number(smooth_sigma, "smooth_sigma", minimum=0.0, maximum=MAX_SMOOTH_SIGMA)
    category = check_category_name(category)
    height, width = mask.shape
    crop = mask[y0 : y0 + box_h, x0 : x0 + box_w]
    area = float(pixel_area)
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
        # The blur rounds off outline noise (it also rounds concave corners such as armpits
        # by about smooth_sigma working pixels, which the fold plans were tuned with).
        work = cv2.GaussianBlur(work, (0, 0), smooth_sigma)
    inside = work > 0.5
    work = framed(inside, 0).view(bool)
    n_regions, _ = cv2.connectedComponents(work.view(np.uint8), connectivity=8)
    # The garment passed the one-garment rule; smoothing at the working resolution can still
    # cut a thin part off or erase a thin garment.
    if n_regions > 2:
        raise GraphError(
            f"garment breaks into {n_regions - 1} parts at the working resolution after"
            f" smoothing (smooth_sigma={smooth_sigma:g}, resolution={resolution}): a part is too"
            " thin; lower smooth_sigma or raise resolution"
        )
    if n_regions < 2:
        raise GraphError(
            f"garment vanishes at the working resolution after smoothing"
            f" (smooth_sigma={smooth_sigma:g}, resolution={resolution}): it is too thin"
        )
    hole_limit = 0.02 * area if max_hole_area is None else max_hole_area
    work = fill_holes(work, max_area=hole_limit * scale**2)

    distance = cv2.distanceTransform(work.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5)
    traced = trace_skeleton(medial_skeleton(work, distance=distance))
    # Working pixel centres back to input pixel coordinates.
    sx = box_w / (work.shape[1] - 2)
    sy = box_h / (work.shape[0] - 2)
    offset = np.array([x0 - 0.5 - sx, y0 - 0.5 - sy])
    factor = np.array([sx, sy])

    def to_input(xy: np.ndarray) -> np.ndarray:
        return (xy + 0.5) * factor + offset

    # Built in plain dicts (networkx's layout and orders) and turned into networkx once.
    graph = PlainGraph()
    reach = int(np.ceil(max(sx, sy))) + 1
    positions = to_input(traced.positions)
    rounded = np.rint(positions).astype(int).tolist()
    for node, (xy, (x, y), (col, row)) in enumerate(
        zip(positions, rounded, traced.positions.astype(int).tolist(), strict=True)
    ):
        graph.add_node(
            node,
            {
                POS: _quantized_xy(_into_mask(mask, xy, x, y, reach)),
                "radius": float(distance[row, col]) * 0.5 * (sx + sy),
            },
        )
    # Every branch's path and the lengths of its steps in one pass over all branches (the
    # same elementwise operations; a branch's steps are a slice, summed as numpy sums it).
    if traced.edges:
        paths = to_input(np.concatenate([pixels for _, _, pixels in traced.edges]))
        bounds = np.cumsum([0] + [len(pixels) for _, _, pixels in traced.edges])
        lengths = _branch_lengths(paths, bounds).tolist()
        bounds = bounds.tolist()
        for k, (u, v, _) in enumerate(traced.edges):
            path = paths[bounds[k] : bounds[k + 1]]
            graph.add_edge(u, v, {PATH: path, LENGTH: lengths[k]})
    _prune_spurs(graph, min_branch_length)
    _merge_close_junctions(graph)
    _finish(graph, inner_spacing)
    return graph.to_networkx(
        {KIND: GraphKind.SKELETON.value, IMAGE_SIZE: (width, height), CATEGORY: category}
    )


def _quantized_xy(xy: np.ndarray) -> tuple[float, float]:
    """``tuple(quantize(xy).tolist())`` for one (2,) position, in plain floats."""
    x, y = xy.tolist()
    return quantize_float(x), quantize_float(y)


def _into_mask(mask: np.ndarray, xy: np.ndarray, x: int, y: int, reach: int) -> np.ndarray:
    """``xy``, or the nearest garment pixel within ``reach`` px when the working-resolution
    round trip put it just outside the garment (``x``, ``y``: ``xy`` rounded)."""
    height, width = mask.shape
    if 0 <= x < width and 0 <= y < height and mask[y, x]:
        return xy
    y0, x0 = max(y - reach, 0), max(x - reach, 0)
    window = mask[y0 : y + reach + 1, x0 : x + reach + 1]
    rows, cols = np.nonzero(window)
    if rows.size == 0:
        return xy
    candidates = np.stack([cols + x0, rows + y0], axis=1).astype(np.float64)
    return candidates[np.argmin(((candidates - xy) ** 2).sum(axis=1))]


def _prune_spurs(graph: PlainGraph, min_protrusion: float) -> None:
    """Remove insignificant leaf branches, least significant first.

    A leaf branch matters by how far it sticks out of the largest disk inscribed at its
    junction: its length minus that disk's radius. Boundary noise, the two corners of a
    narrow cuff and the stub that thinning leaves between two corner branches all stay
    within the disk; limbs and the corners of a wide hem stick far out of it.
    """
    while True:
        spurs = []
        for leaf, neighbours in graph.adj.items():
            if len(neighbours) + (leaf in neighbours) != 1:
                continue
            ((parent, edge),) = neighbours.items()
            if graph.degree(parent) < 3:
                continue
            protrusion = edge[LENGTH] - graph.nodes[parent]["radius"]
            if protrusion < min_protrusion:
                spurs.append((protrusion, leaf, parent))
        if not spurs:
            return
        _, leaf, parent = min(spurs)
        graph.remove_node(leaf)
        if graph.degree(parent) == 2:
            _dissolve(graph, parent)


def _merge_close_junctions(graph: PlainGraph) -> None:
    """Contract junction-to-junction edges shorter than half the larger inscribed radius.

    Thinning splits one wide crossing into several junctions a few pixels apart; they lie
    inside one inscribed disk and are one junction of the medial axis.
    """
    while True:
        short = [
            (data.get(LENGTH), u, v)
            for u, v, data in graph.edges()
            if graph.degree(u) >= 3
            and graph.degree(v) >= 3
            and data.get(LENGTH) < 0.5 * max(graph.nodes[u]["radius"], graph.nodes[v]["radius"])
        ]
        if not short:
            return
        _, u, v = min(short)
        keep, drop = (u, v) if graph.nodes[u]["radius"] >= graph.nodes[v]["radius"] else (v, u)
        bridge = _oriented(graph, drop, keep)
        for other in list(graph.adj[drop]):
            if other == keep or other in graph.adj[keep]:
                continue
            path = _oriented(graph, other, drop)
            _add_branch(graph, other, keep, np.concatenate([path, bridge[1:]]))
        graph.remove_node(drop)


def _add_branch(
    graph: PlainGraph, u: int, v: int, path: np.ndarray, length: float | None = None
) -> None:
    """Join ``u`` and ``v`` by a branch along ``path`` ((K, 2) input pixels), with its length
    (``length``, when the caller has summed its steps already)."""
    if length is None:
        # polyline_length's sum, the same numpy operations, without its argument checks.
        steps = np.diff(path, axis=0)
        length = float(np.sqrt((steps * steps).sum(axis=1)).sum())
    graph.add_edge(u, v, {PATH: path, LENGTH: length})


def _dissolve(graph: PlainGraph, node: int) -> None:
    """Replace a degree-2 node and its two edges by one edge with the joined path."""
    a, b = graph.adj[node]
    path_a = _oriented(graph, a, node)
    path_b = _oriented(graph, node, b)
    graph.remove_node(node)
    if a != b and b not in graph.adj[a]:
        _add_branch(graph, a, b, np.concatenate([path_a, path_b[1:]]))


def _oriented(graph: PlainGraph, u: int, v: int) -> np.ndarray:
    """The path of edge (u, v) running from ``u`` to ``v``."""
    path = graph.adj[u][v][PATH]
    # Squared distances of the path's ends from u, in plain floats (numpy's same products
    # and sums of two).
    x, y = graph.nodes[u][POS]
    (ax, ay), (bx, by) = path[0].tolist(), path[-1].tolist()
    ax, ay, bx, by = ax - x, ay - y, bx - x, by - y
    return path if ax * ax + ay * ay <= bx * bx + by * by else path[::-1]


@njit(cache=True)
def _branch_lengths(paths: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """The length of each branch ``k`` of ``paths`` (rows ``bounds[k]:bounds[k + 1]``, (x,
    y)): ``np.sqrt((np.diff(path, axis=0) ** 2).sum(axis=1)).sum()``, numpy's operations in
    numpy's order."""
    lengths = np.empty(len(bounds) - 1)
    for k in range(len(bounds) - 1):
        lo, hi = bounds[k], bounds[k + 1]
        steps = np.empty(max(hi - lo - 1, 0))
        for i in range(lo, hi - 1):
            dx, dy = paths[i + 1, 0] - paths[i, 0], paths[i + 1, 1] - paths[i, 1]
            steps[i - lo] = np.sqrt(dx * dx + dy * dy)
        lengths[k] = pairwise_sum(steps)
    return lengths


@njit(cache=True)
def _inner_cuts(
    paths: np.ndarray, bounds: np.ndarray, spacing: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where inner nodes cut each branch, every ``spacing`` pixels of arc length.

    ``paths`` (P, 2) float64 holds the branches' oriented paths one after another, branch
    ``k`` at rows ``bounds[k]:bounds[k + 1]``. Returns, per branch, whether it is split (at
    least one inner node is due, even when every cut falls on an end); the cuts (indices
    into the branch's path, ascending, distinct, off its ends) of branch ``k`` at
    ``cuts[cut_starts[k]:cut_starts[k + 1]]``; and the lengths of its pieces at
    ``lengths[cut_starts[k] + k:cut_starts[k + 1] + k + 1]``. The step lengths, arc (their
    running sum), ``searchsorted`` and sums are numpy's operations in numpy's order
    (:func:`graphcloth.graphs.summation.pairwise_sum`)."""
    n_edges = len(bounds) - 1
    split = np.zeros(n_edges, np.bool_)
    cuts = np.empty(len(paths), np.int64)
    cut_starts = np.zeros(n_edges + 1, np.int64)
    lengths = np.empty(len(paths) + n_edges, np.float64)
    n_cuts = 0
    n_lengths = 0
    for k in range(n_edges):
        lo, n = bounds[k], bounds[k + 1] - bounds[k]
        steps = np.empty(n - 1)
        arc = np.empty(n)
        arc[0] = 0.0
        for i in range(n - 1):
            dx = paths[lo + i + 1, 0] - paths[lo + i, 0]
            dy = paths[lo + i + 1, 1] - paths[lo + i, 1]
            steps[i] = np.sqrt(dx * dx + dy * dy)
            arc[i + 1] = arc[i] + steps[i]
        n_inner = int(arc[n - 1] // spacing)
        if arc[n - 1] - n_inner * spacing < 0.5 * spacing:
            n_inner -= 1  # no inner node crowding the end node
        if n_inner > 0:
            split[k] = True
            piece_start = 0
            at = 0  # searchsorted (left) of increasing targets: a forward scan
            for j in range(1, n_inner + 1):
                target = j * spacing
                while at < n and arc[at] < target:
                    at += 1
                if 0 < at < n - 1 and (n_cuts == cut_starts[k] or cuts[n_cuts - 1] != at):
                    cuts[n_cuts] = at
                    n_cuts += 1
                    lengths[n_lengths] = pairwise_sum(steps[piece_start:at])
                    n_lengths += 1
                    piece_start = at
            lengths[n_lengths] = pairwise_sum(steps[piece_start : n - 1])
        else:
            lengths[n_lengths] = 0.0  # unsplit: its length stays the one it has
        n_lengths += 1
        cut_starts[k + 1] = n_cuts
    return split, cuts[:n_cuts], cut_starts, lengths[:n_lengths]


def _finish(graph: PlainGraph, inner_spacing: float | None) -> None:
    """Add inner nodes, then set node kinds and quantise edge lengths."""
    if inner_spacing is not None:
        # New nodes are numbered on from the largest (networkx keeps no such counter).
        next_node = max(graph.nodes, default=-1) + 1
        edges = list(graph.edges())
        paths = [_oriented(graph, u, v) for u, v, _ in edges]
        if paths:
            bounds = np.cumsum([0] + [len(path) for path in paths])
            split, cuts, cut_starts, lengths = _inner_cuts(
                np.concatenate(paths), bounds, float(inner_spacing)
            )
            split, cuts, cut_starts = split.tolist(), cuts.tolist(), cut_starts.tolist()
        for k, ((u, v, _), path) in enumerate(zip(edges, paths, strict=True)):
            if not split[k]:
                continue
            lo, hi = cut_starts[k], cut_starts[k + 1]
            graph.remove_edge(u, v)
            ends = [u]
            for c in cuts[lo:hi]:
                graph.add_node(next_node, {POS: _quantized_xy(path[c])})
                ends.append(next_node)
                next_node += 1
            ends.append(v)
            pieces = [0, *cuts[lo:hi], len(path) - 1]
            for j in range(len(ends) - 1):
                length = float(lengths[lo + k + j])
                _add_branch(
                    graph, ends[j], ends[j + 1], path[pieces[j] : pieces[j + 1] + 1], length
                )
    for node, attributes in graph.nodes.items():
        degree = graph.degree(node)
        kind = (
            NodeKind.LEAF if degree <= 1 else NodeKind.JUNCTION if degree >= 3 else NodeKind.INNER
        )
        attributes[KIND] = kind.value
        attributes.pop("radius", None)
    # Paths are oriented from the lower node id when the nodes are renumbered.
    for _, _, data in graph.edges():
        data[LENGTH] = quantize_float(float(data[LENGTH]))
