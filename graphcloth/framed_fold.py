"""Fold plans in a garment's frame: the right planner for each category, given ``up``.

Towels fold corners onto corners (:mod:`planners.task.fold_towel`); trousers and shorts carry
each leg's outer corner over the centre line, with the cuff corners that pruning removed put
back (:mod:`planners.task.fold_bottoms`); every other category uses
:func:`planners.task.fold_plan`.

A real garment often lies with a corner or a sleeve folded under: the skeleton then has no
leaf where the plan needs one (the corner's branch is pruned, a sleeve stub is too short to
keep one). Garments are left-right symmetric (towels top-bottom too), so a leaf whose mirror
image across the garment's centre line falls off the garment marks a part folded under:
:func:`with_mirrored_leaves` adds a leaf at the garment's edge nearest that mirror image (the
fold's edge, where the folded part is now picked) and the plan says so in its ``doubts``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import networkx as nx
import numpy as np

from graphcloth.frame_geometry import add_leaf, boundary_points, frame_rotation, outer_contours
from graphcloth.garments.towel import TOWEL
from graphcloth.graphs import GraphError
from graphcloth.graphs.region import garment_in_box
from graphcloth.graphs.skeleton import garment_skeleton_graph
from graphcloth.limb_picks import hem_at_corner, sleeves_at_cuffs
from graphcloth.mask_resize import shrink_mask
from graphcloth.swung_limbs import swung_limbs
from planners.task import Plan, fold_plan
from planners.task.fold_bottoms import legs_fold_plan, with_leg_corners
from planners.task.fold_towel import TOWEL_STEPS
from planners.task.plan import Step, Target
from robots.checks import check_number

__all__ = ["FoldInFrame", "garment_plan_in_frame", "plan_in_frame", "with_mirrored_leaves"]

# A leaf's mirror image this far off the garment (share of the square root of its area)
# marks a part folded under; jagged outlines and drape stay within it.
_MISSING = 0.06
# A leaf this close (same unit) to where a missing part's leaf belongs is that leaf.
_NEAR = 0.1
# The mirror line is searched this far (degrees) either side of the given up, on the mask
# brought to about this square root of its area (pixels).
_AXIS_SEARCH_DEG = 4.0
_AXIS_SIZE = 48.0
# Legged garments: only leaves below this share of the height (their legs) are mirrored.
_LEGS_BELOW = 0.5
# A leg's opening lies in this lowest share of the garment's height (the legs plan's own
# window is the lowest quarter of the skeleton's, which spans less than the mask).
_LEG_OPENING = 0.15
# Outline smoothings (working pixels) tried in turn until the skeleton is in one piece: the
# default, 1, breaks a part a few pixels wide off now and then.
_SMOOTH_SIGMAS = (1.0, 0.75, 0.5)
# A cut corner's chord crosses both sides of the minimum-area rectangle at least this
# steeply (degrees): a cut square to the corner's direction from the centre crosses them at
# 24-66 degrees on towels whose short side is 0.45-0.95 of the long one.
_CUT_MIN_ANGLE_DEG = 15.0


@dataclass(frozen=True)
class FoldInFrame:
    """A fold plan made in an estimated frame: the ``skeleton`` it names nodes of (with any
    leaves added for leg corners and parts folded under), the ``plan``, and ``doubts``
    (words; one per part found folded under)."""

    skeleton: nx.Graph
    plan: Plan
    doubts: tuple[str, ...] = ()


def _mirror_axis(
    mask: np.ndarray, up: tuple[float, float], centre: np.ndarray, size: float
) -> tuple[float, float]:
    """The direction within ``_AXIS_SEARCH_DEG`` of ``up`` along which the mask, mirrored
    across the line through ``centre``, overlaps itself most: an estimated up a few degrees
    off would mirror far leaves off the garment (``size``: the square root of the mask's
    area, pixels)."""
    scale = min(1.0, _AXIS_SIZE / size)
    # OpenCV's INTER_AREA values, summed over the garment's box only.
    source = (
        shrink_mask(np.asarray(mask, bool), factor=scale)
        if scale < 1.0
        else mask.astype(np.float32)
    )
    cx, cy = centre * scale
    offsets = np.deg2rad(np.arange(-_AXIS_SEARCH_DEG, _AXIS_SEARCH_DEG + 0.5, 1.0))
    angles = np.arctan2(up[1], up[0]) + offsets
    ux, uy = np.cos(angles), np.sin(angles)
    # Each direction's reflection 2 u u^T - I across the line through the centre, all at
    # once (the same products and sums, element by element, as one 2 x 2 matrix at a time).
    xx, xy, yy = 2.0 * (ux * ux) - 1.0, 2.0 * (ux * uy), 2.0 * (uy * uy) - 1.0
    shift_x, shift_y = cx - (xx * cx + xy * cy), cy - (xy * cx + yy * cy)
    matrices = np.stack([xx, xy, shift_x, xy, yy, shift_y], axis=1).astype(np.float32)
    mirrored = np.empty((len(angles), *source.shape), np.float32)
    for out, matrix in zip(mirrored, matrices.reshape(-1, 2, 3), strict=True):
        cv2.warpAffine(source, matrix, source.shape[::-1], dst=out, flags=cv2.INTER_LINEAR)
    # Per mirror image, the sums over its pixels that one image's .sum() gives.
    low = np.minimum(source, mirrored).reshape(len(angles), -1).sum(axis=1)
    high = np.maximum(source, mirrored).reshape(len(angles), -1).sum(axis=1)
    best = int(np.argmax(low / high))  # the first of equal overlaps, as before
    return float(ux[best]), float(uy[best])


def with_mirrored_leaves(
    skeleton: nx.Graph,
    mask: np.ndarray,
    *,
    up: tuple[float, float],
    missing: float = _MISSING,
    near: float = _NEAR,
    below: float = 0.0,
    boundary: tuple[np.ndarray, np.ndarray, float] | None = None,
) -> tuple[nx.Graph, list[int]]:
    """A copy of the skeleton with a leaf where a part folded under used to end.

    Each leaf is mirrored across the garment's centre line (through the mask's centroid,
    along the direction within 4 degrees of ``up`` across which the mask is most nearly
    its own mirror image). Where a mirror image lies more than ``missing * sqrt(area)`` off
    the garment, the garment pixel nearest it is where the part's leaf
    belongs; a leaf is added there, joined to the nearest node, unless one lies within
    ``near * sqrt(area)``.

    Parameters
    ----------
    skeleton : networkx.Graph
        Skeleton graph (nodes ``0..N-1`` with ``pos`` and ``kind``).
    mask : (H, W) bool
        The garment mask the skeleton was made from.
    up : (float, float)
        The garment's up direction, image coordinates.
    missing, near : float
        Shares of the square root of the garment's area, positive.
    below : float in [0, 1)
        Only leaves below this share of the garment's height (from its top, in the frame of
        ``up``) are mirrored: a plan that picks only low parts (legs) need not explain a
        high one (a belt's free end hanging out at the waist is not a part folded under).
    boundary : (points, centre, size), optional
        :func:`graphcloth.frame_geometry.boundary_points` of ``mask``, when the caller has
        it already (``None``: found here).

    Returns
    -------
    graph : networkx.Graph
        New graph (``skeleton`` is left unchanged).
    added : list of int
        The leaves added.
    """
    missing = check_number(missing, "missing", minimum=0.0, low_open=True)
    near = check_number(near, "near", minimum=0.0, low_open=True)
    below = check_number(below, "below", minimum=0.0, maximum=1.0, high_open=True)
    boundary, centre, size = boundary if boundary is not None else boundary_points(mask)
    rotation = frame_rotation(_mirror_axis(mask, up, centre, size))
    height, width = mask.shape
    flip = np.array([-1.0, 1.0])
    graph = skeleton.copy()
    leaves = [n for n, kind in skeleton.nodes(data="kind") if kind == "leaf"]
    heights = boundary @ rotation[1]
    top = float(heights.min()) + below * float(np.ptp(heights))
    # Each leaf whose mirror image lies off the garment, with the garment pixel nearest that
    # image (where a part folded under ends) and its side of the centre line.
    off: dict[int, tuple[np.ndarray, np.ndarray, float]] = {}
    for leaf in leaves:
        if float(np.asarray(skeleton.nodes[leaf]["pos"], np.float64) @ rotation[1]) < top:
            continue
        local = rotation @ (np.asarray(skeleton.nodes[leaf]["pos"], np.float64) - centre)
        image = centre + rotation.T @ (flip * local)
        x, y = int(round(image[0])), int(round(image[1]))
        inside = 0 <= x < width and 0 <= y < height
        if inside and mask[y, x]:
            continue
        # The garment pixel nearest a point off the garment is a boundary pixel.
        distance = np.linalg.norm(boundary - ((x, y) if inside else image), axis=1)
        nearest = int(np.argmin(distance))
        if distance[nearest] > missing * size:
            off[leaf] = (image, boundary[nearest], float(np.sign(local[0])))
    swung = swung_limbs(skeleton, off, size)
    added: list[int] = []
    for leaf, (_, edge, _) in off.items():
        if leaf in swung:
            continue
        positions = np.array([graph.nodes[n]["pos"] for n in graph.nodes], np.float64)
        leaf_nodes = [n for n, kind in graph.nodes(data="kind") if kind == "leaf"]
        leaf_xy = positions[leaf_nodes]
        if len(leaf_nodes) and np.linalg.norm(leaf_xy - edge, axis=1).min() < near * size:
            continue
        added.append(add_leaf(graph, edge, mask))
    return graph, added


def _with_leg_ends(
    skeleton: nx.Graph,
    mask: np.ndarray,
    up: tuple[float, float],
    boundary: tuple[np.ndarray, np.ndarray, float],
) -> nx.Graph:
    """A legged garment's skeleton with a leaf at each leg's opening.

    Where the legs lie close together (one swung in towards the other), the skeleton can
    miss a leg: the slit between them is too thin to keep its branch, and its mirror image
    falls on the other leg, so :func:`with_mirrored_leaves` adds nothing. When every leaf
    in the skeleton's lowest quarter lies on one side of the mask's centroid, a leaf is
    added at the other side's outer cuff corner: the garment pixel of the lowest
    ``_LEG_OPENING`` of the garment's height farthest out and down on that side.
    ``boundary`` is :func:`graphcloth.frame_geometry.boundary_points` of ``mask``.
    """
    rotation = frame_rotation(up)
    boundary, centre, _ = boundary
    local = (boundary - centre) @ rotation.T
    nodes = {
        n: (np.asarray(pos, np.float64) - centre) @ rotation.T
        for n, pos in skeleton.nodes(data="pos")
    }
    heights = [float(xy[1]) for xy in nodes.values()]
    low = max(heights) - 0.25 * (max(heights) - min(heights))
    sides = {
        float(np.sign(nodes[n][0]))
        for n, kind in skeleton.nodes(data="kind")
        if kind == "leaf" and nodes[n][1] >= low
    }
    if len(sides) != 1:
        return skeleton  # both legs have a leaf (or neither: the plan says so)
    side = -sides.pop()
    opening = local[:, 1] >= local[:, 1].max() - _LEG_OPENING * float(np.ptp(local[:, 1]))
    if not (side * local[opening, 0] > 0).any():
        return skeleton
    reach = np.where(opening, side * local[:, 0] + local[:, 1], -np.inf)
    graph = skeleton.copy()
    add_leaf(graph, boundary[int(np.argmax(reach))], mask)
    return graph


def _towel_corner(
    pixels: np.ndarray, outline: np.ndarray, box: np.ndarray, k: int, size: float
) -> tuple[np.ndarray, bool]:
    """Where a towel's corner ``box[k]`` (of its minimum-area rectangle ``box``) is picked,
    and whether it is cut: the garment pixel nearest it, or, when that lies more than
    ``_MISSING * size`` away on a straight cut (a corner folded under), the garment pixel
    nearest the middle of the cut: between the outline points nearest the corner that still
    lie on each of the rectangle's two sides through it."""
    corner = box[k]
    nearest = pixels[int(np.argmin(np.linalg.norm(pixels - corner, axis=1)))]
    if np.linalg.norm(nearest - corner) <= _MISSING * size:
        return nearest, False
    tolerance = max(1.5, 0.03 * size)
    ends = []
    for other in (box[(k + 1) % 4], box[(k - 1) % 4]):
        side = other - corner
        length = float(np.linalg.norm(side))
        along = (outline - corner) @ side / length
        # Distance from the side's line: the 2-D cross product with its unit direction.
        across = np.array([-side[1], side[0]]) / length
        off = np.abs((outline - corner) @ across)
        on_side = (off < tolerance) & (along >= 0) & (along <= length)
        if not on_side.any():
            return nearest, False
        ends.append(outline[on_side][int(np.argmin(along[on_side]))])
    # A cut is straight: the point nearest the corner lies on the chord between the ends.
    # A corner drawn in by drape sticks out of that chord instead. A cut also crosses both
    # sides at an angle; a chord nearly along one is the towel's own side (the rectangle
    # skewed against the towel by a cut at another corner, the true corner an end).
    chord = ends[1] - ends[0]
    span = float(np.linalg.norm(chord))
    normal = np.array([-chord[1], chord[0]]) / max(span, 1e-12)
    if span < 1e-9 or abs(float((nearest - ends[0]) @ normal)) > tolerance:
        return nearest, False
    for other in (box[(k + 1) % 4], box[(k - 1) % 4]):
        side = (other - corner) / np.linalg.norm(other - corner)
        if abs(float(chord @ side)) / span > np.cos(np.deg2rad(_CUT_MIN_ANGLE_DEG)):
            return nearest, False
    middle = 0.5 * (ends[0] + ends[1])
    return pixels[int(np.argmin(np.linalg.norm(pixels - middle, axis=1)))], True


def _towel_plan(
    skeleton: nx.Graph, mask: np.ndarray, up: tuple[float, float], *, near: float = _NEAR
) -> tuple[nx.Graph, Plan, list[int]]:
    """Corners onto corners (:data:`planners.task.fold_towel.TOWEL_STEPS`).

    Each corner is the garment pixel nearest a corner of the mask's minimum-area rectangle
    (a corner folded under, which cuts it off, at the middle of the cut: see
    :func:`_towel_corner`), named by where it lies in the towel's
    frame; its leaf is the nearest one, or one added there when none lies within
    ``near * sqrt(area)`` (half that for a cut corner, whose branch, if any, ends at one end
    of the cut). Returns the skeleton with the leaves added, the plan and the leaves added.
    """
    # The garment pixels nearest the rectangle's corners and a cut's middle are boundary
    # pixels, and so is the rectangle's hull.
    pixels, _, size = boundary_points(mask)
    box = cv2.boxPoints(cv2.minAreaRect(pixels.astype(np.float32))).astype(np.float64)
    outline = max(outer_contours(mask), key=cv2.contourArea)[:, 0].astype(np.float64)
    # The rectangle's corners in the towel's frame, about its centre: the corner farthest
    # along a role's diagonal is that role's.
    local = (box - box.mean(axis=0)) @ frame_rotation(up).T
    graph = skeleton.copy()
    corners: dict[str, int] = {}
    added: list[int] = []
    remaining_box = list(range(4))
    for role, (sx, sy) in (
        ("top_left", (-1, -1)),
        ("top_right", (1, -1)),
        ("bottom_right", (1, 1)),
        ("bottom_left", (-1, 1)),
    ):
        k = max(remaining_box, key=lambda i: sx * local[i, 0] + sy * local[i, 1])
        remaining_box.remove(k)
        # Every corner is tested for a cut: a cut that takes most of a short side leaves a
        # hull whose fifth corner is too shallow to count on.
        edge, cut = _towel_corner(pixels, outline, box, k, size)
        leaves = [
            n
            for n, kind in graph.nodes(data="kind")
            if kind == "leaf" and n not in corners.values()
        ]
        distance = {
            n: float(np.linalg.norm(np.asarray(graph.nodes[n]["pos"]) - edge)) for n in leaves
        }
        chosen = min(distance, key=distance.get) if distance else None
        # A cut corner's branch ends at one end of the cut, if anywhere: its leaf must be
        # at the cut's middle, the corner folded under.
        if chosen is None or distance[chosen] >= (0.5 if cut else 1.0) * near * size:
            chosen = add_leaf(graph, edge, mask)
            added.append(chosen)
        corners[role] = chosen
    skeleton = graph

    def target(node: int) -> Target:
        x, y = skeleton.nodes[node]["pos"]
        return Target(int(node), (float(x), float(y)))

    width, height = skeleton.graph["image_size"]
    steps = tuple(Step(target(corners[a]), target(corners[b])) for a, b in TOWEL_STEPS)
    return graph, Plan("fold", TOWEL, (int(width), int(height)), steps), added


def _one_piece_skeleton(
    found: tuple[np.ndarray, tuple[int, int, int, int], int], spacing: float
) -> nx.Graph:
    """The skeleton graph (inner nodes every ``spacing`` pixels) of the garment ``found``
    (:func:`graphcloth.graphs.region.garment_in_box`'s), made again with the outline
    smoothed less (:data:`_SMOOTH_SIGMAS`) where smoothing breaks a part a few pixels wide (a
    thin sleeve or cuff) off the garment. The graph of one region is connected: thinning
    keeps the region in one piece, and a corner's climb that leaves the mask is dropped
    (:func:`graphcloth.graphs.medial.medial_skeleton`)."""
    for sigma in _SMOOTH_SIGMAS[:-1]:
        try:
            return garment_skeleton_graph(found, inner_spacing=spacing, smooth_sigma=sigma)
        except GraphError as error:
            if "breaks into" not in str(error):
                raise
    return garment_skeleton_graph(found, inner_spacing=spacing, smooth_sigma=_SMOOTH_SIGMAS[-1])


def plan_in_frame(
    mask: np.ndarray,
    category: str,
    up: tuple[float, float],
    *,
    inner_spacing: float = 0.25,
) -> FoldInFrame:
    """The fold plan of ``category`` on ``mask`` with the garment's ``up``.

    Leaves are first added where a part lies folded under (:func:`with_mirrored_leaves`;
    towels mirrored across both axes). Towels fold corners onto corners, each corner the leaf
    nearest the towel's bounding-box corner in its frame; legged garments by
    :func:`planners.task.fold_bottoms.legs_fold_plan` (with a leaf put at a leg the skeleton
    missed, see :func:`_with_leg_ends`, and their outer cuff corners added, see
    :func:`planners.task.fold_bottoms.with_leg_corners`); the rest by
    :func:`planners.task.fold_plan`. ``inner_spacing`` is a share of the area's square root.
    The mask passes the one-garment rule (:func:`graphcloth.graphs.region.garment_in_box`)
    once, and every step plans on the garment it keeps (specks dropped).
    """
    return garment_plan_in_frame(garment_in_box(mask), category, up, inner_spacing=inner_spacing)


def garment_plan_in_frame(
    found: tuple[np.ndarray, tuple[int, int, int, int], int],
    category: str,
    up: tuple[float, float],
    *,
    inner_spacing: float = 0.25,
) -> FoldInFrame:
    """:func:`plan_in_frame` on a mask that has passed the one-garment rule: ``found`` is what
    :func:`graphcloth.graphs.region.garment_in_box` gives for it (a photograph mask of
    :func:`graphcloth.photo_mask.estimate_garment_mask` has passed it: the garment is that
    mask, with its bounding box and pixel count)."""
    mask = found[0]
    skeleton = _one_piece_skeleton(found, inner_spacing * float(np.sqrt(found[2])))
    if category == TOWEL:
        skeleton, plan, added = _towel_plan(skeleton, mask, up)
    else:
        # Found once for the steps below that search the garment's edge.
        boundary = boundary_points(mask)
        # Legged garments' plans pick the leg openings only.
        below = _LEGS_BELOW if category in ("trousers", "shorts") else 0.0
        skeleton, added = with_mirrored_leaves(
            skeleton, mask, up=up, below=below, boundary=boundary
        )
    doubts = tuple(
        "a part looks folded under: its leaf is placed at the fold's edge, at pixel"
        f" ({skeleton.nodes[n]['pos'][0]:.0f}, {skeleton.nodes[n]['pos'][1]:.0f})"
        for n in added
    )
    if category == TOWEL:
        return FoldInFrame(skeleton, plan, doubts)
    if category in ("trousers", "shorts"):
        skeleton = with_leg_corners(_with_leg_ends(skeleton, mask, up, boundary), mask, up=up)
        return FoldInFrame(skeleton, legs_fold_plan(skeleton, category=category, up=up), doubts)
    plan = fold_plan(skeleton, category=category, up=up)
    if category in ("short-sleeve-top", "short-sleeve-dress"):
        skeleton, plan = sleeves_at_cuffs(skeleton, plan, mask, up, boundary=boundary)
    if category in ("long-sleeve-top", "long-sleeve-outwear"):
        # Its last step picks the hem corner; the leaf there can end off the corner.
        skeleton, plan = hem_at_corner(skeleton, plan, mask, up, boundary=boundary)
    return FoldInFrame(skeleton, plan, doubts)
