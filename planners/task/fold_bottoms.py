"""Fold plan for trousers and shorts whose leg openings are edges with two corners.

A wide leg opening ends the skeleton in a fork: an inner and an outer corner leaf. Folding one
leg onto the other must carry the leg's far side over the centre line, so the plan picks
each leg's **outer** corner (the leaf of its fork farthest from the centre line):

==  =========================================  ============================================
1   left leg's outer corner -> right leg's     the left leg over the centre line onto the
    outer corner                               right one
2   right leg's outer corner -> top right      both legs up to the waist
==  =========================================  ============================================

A narrow cuff with a single leaf is its own outer corner. Left and right are those of the
image turned upright (``up`` at the top).
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from planners.task.plan import Plan, PlanError, Step, Target

__all__ = ["leg_corners", "legs_fold_plan", "with_leg_corners"]


def _frame(skeleton: nx.Graph, up: tuple[float, float]) -> dict[int, np.ndarray]:
    """Node positions rotated so that ``up`` points to -y (the garment's frame)."""
    if np.hypot(*up) == 0:
        raise PlanError("up direction must be non-zero")
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    rotation = np.array([[-uy, ux], [-ux, -uy]])
    return {n: np.asarray(skeleton.nodes[n]["pos"], np.float64) @ rotation.T for n in skeleton}


def _legs(skeleton: nx.Graph, frame: dict[int, np.ndarray]) -> tuple[list[int], list[int]]:
    """The leaves at each leg's opening, (left leg's, right leg's): the leaves in the lowest
    quarter of the garment, split, in their left-to-right order, between the neighbours
    farthest apart along the skeleton. A fork's two corners are a cuff's width apart along
    it; going from one leg to the other climbs to the crotch and back. (The middle of their
    span misleads where a leg swung in brings one leg's fork over the other's side.)"""
    leaves = [n for n, kind in skeleton.nodes(data="kind") if kind == "leaf"]
    ys = [p[1] for p in frame.values()]
    low = max(ys) - 0.25 * (max(ys) - min(ys))
    bottom = sorted((n for n in leaves if frame[n][1] >= low), key=lambda n: frame[n][0])
    if len(bottom) < 2:
        raise PlanError(
            "a legs fold plan needs a leaf at each leg's opening; the skeleton's lowest quarter"
            f" has {len(bottom)} leaves"
        )
    apart = []
    for a, b in zip(bottom[:-1], bottom[1:], strict=True):
        try:
            apart.append(nx.shortest_path_length(skeleton, a, b, weight="length"))
        except nx.NetworkXNoPath:
            apart.append(np.inf)  # two pieces: they are apart
    split = int(np.argmax(apart)) + 1
    return bottom[:split], bottom[split:]


def with_leg_corners(
    skeleton: nx.Graph,
    mask: np.ndarray,
    *,
    up: tuple[float, float] = (0.0, -1.0),
    min_gap: float = 0.1,
) -> nx.Graph:
    """A copy of a legged garment's skeleton with a leaf at each leg opening's outer corner.

    Pruning can leave a wide leg opening with one leaf, at its inner corner; a leg fold that
    picks it moves nothing. Each leg's outer corner is the garment pixel farthest out along
    the leg's outer-down diagonal (in the garment's frame), within ``0.35 sqrt(area)`` of the
    leg's end leaf. Where a leg's opening has a single leaf, farther than
    ``min_gap * sqrt(area)`` from that corner, a leaf is added
    there, joined to the leg's end leaf by a straight edge along the cuff (the old leaf, at
    the inner corner, becomes an inner node).

    Parameters
    ----------
    skeleton : networkx.Graph
        Skeleton graph (nodes ``0..N-1`` with ``pos`` and ``kind``; edges with ``path`` and
        ``length``).
    mask : (H, W) bool
        The garment mask the skeleton was made from.
    up : (float, float)
        Garment's up direction in image coordinates.
    min_gap : float
        Share of the square root of the area.

    Returns
    -------
    networkx.Graph
        New graph; ``skeleton`` is left unchanged.

    Raises
    ------
    PlanError
        See :func:`leg_corners`; an empty mask.
    """
    mask = np.asarray(mask, bool)
    if not mask.any():
        raise PlanError("mask has no garment pixel")
    frame = _frame(skeleton, up)
    legs = _legs(skeleton, frame)
    graph = skeleton.copy()
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    rotation = np.array([[-uy, ux], [-ux, -uy]])
    size = float(np.sqrt(np.count_nonzero(mask)))
    height, width = mask.shape
    for side, leg in zip((-1.0, 1.0), legs, strict=True):
        if len(leg) > 1:
            continue  # the opening's fork has both corners
        end = leg[0]
        # Only pixels within 0.35 sqrt(area) of the leaf count: take them from the square
        # around it (2 px wider, for the rotation's rounding), in the whole mask's raster
        # order, with the same per-pixel arithmetic: the same corner, without visiting the
        # garment's other pixels (about 2 ms a leg at 640 x 480).
        ex, ey = skeleton.nodes[end]["pos"]
        radius = 0.35 * size + 2.0
        x0, y0 = max(int(np.floor(ex - radius)), 0), max(int(np.floor(ey - radius)), 0)
        x1 = min(int(np.ceil(ex + radius)) + 1, width)
        y1 = min(int(np.ceil(ey + radius)) + 1, height)
        ys, xs = np.nonzero(mask[y0:y1, x0:x1])
        pixels = np.column_stack([xs + x0, ys + y0]).astype(np.float64)
        pixels_frame = pixels @ rotation.T
        near = np.linalg.norm(pixels_frame - frame[end], axis=1) < 0.35 * size
        reach = side * pixels_frame[near, 0] + pixels_frame[near, 1]
        corner = pixels[near][int(np.argmax(reach))]
        if np.linalg.norm(np.asarray(skeleton.nodes[end]["pos"]) - corner) < min_gap * size:
            continue
        new = graph.number_of_nodes()
        start = np.asarray(graph.nodes[end]["pos"], np.float64)
        steps = max(int(np.ceil(np.abs(corner - start).max())), 1)
        path = np.rint(start + np.linspace(0.0, 1.0, steps + 1)[:, None] * (corner - start))
        graph.add_node(new, pos=(float(corner[0]), float(corner[1])), kind="leaf")
        graph.add_edge(
            end, new, path=path.astype(int).tolist(), length=float(np.linalg.norm(corner - start))
        )
        graph.nodes[end]["kind"] = "inner"
    return graph


def leg_corners(skeleton: nx.Graph, *, up: tuple[float, float] = (0.0, -1.0)) -> dict[str, int]:
    """The roles ``outer_left``, ``outer_right`` (leg-end leaves) and ``top_right`` (the
    highest node right of the centre line) of a legged garment's skeleton.

    Raises
    ------
    PlanError
        Fewer than two leaves, no second leg, or a zero ``up``.
    """
    frame = _frame(skeleton, up)
    left_leg, right_leg = _legs(skeleton, frame)
    left = min(left_leg, key=lambda n: frame[n][0])
    right = max(right_leg, key=lambda n: frame[n][0])
    centre_x = 0.5 * (frame[left][0] + frame[right][0])
    used = {left, right}
    unused = [n for n in frame if n not in used]
    right_side = [n for n in unused if frame[n][0] >= centre_x] or unused
    top_right = min(right_side, key=lambda n: frame[n][1])
    return {"outer_left": left, "outer_right": right, "top_right": top_right}


def legs_fold_plan(
    skeleton: nx.Graph, category: str, *, up: tuple[float, float] = (0.0, -1.0)
) -> Plan:
    """Plan the folds of trousers or shorts from their skeleton (see the module docstring).

    Parameters
    ----------
    skeleton
        Skeleton graph: nodes with ``pos`` (x, y) pixels, ``kind`` and edge ``length``; graph
        attribute ``image_size`` (W, H).
    category
        The category written into the plan (``"trousers"`` or ``"shorts"``).
    up
        Direction (image coordinates, y down) from the leg ends to the waist.

    Returns
    -------
    Plan
        ``kind="fold"``, two steps.

    Raises
    ------
    PlanError
        See :func:`leg_corners`.
    """
    roles = leg_corners(skeleton, up=up)

    def target(node: int) -> Target:
        x, y = skeleton.nodes[node]["pos"]
        return Target(int(node), (float(x), float(y)))

    pairs = (("outer_left", "outer_right"), ("outer_right", "top_right"))
    width, height = skeleton.graph["image_size"]
    steps = tuple(Step(target(roles[a]), target(roles[b])) for a, b in pairs)
    return Plan("fold", category, (int(width), int(height)), steps)
