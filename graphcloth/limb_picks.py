"""Where a sleeved top's plan picks a limb's end: the cuff's middle, the hem's corner.

:func:`planners.task.fold_plan` picks leaves, and a leaf can end a little off the point a
fold should take:

- a sleeve that barely leaves the body (a cap sleeve) keeps no branch of its own, and its
  pick falls on the leaf at one of the stub's corners (the neck's or the armpit's), a third
  of the cuff's width or more from the cuff's middle: :func:`sleeves_at_cuffs` moves it to
  the middle of the garment's edge farthest out near that leaf;
- a long sleeve lying on the hem corner, or a leaf put at a fold's edge near it, can end
  the skeleton off that corner: :func:`hem_at_corner` moves the hem pick onto it;
- a long sleeve swung down along the body can end past the hem corner, or take the corner's
  leaf: the hem pick is then the sleeve's end, and :func:`hem_at_corner` finds the corner
  along the hem's own edge instead.

Each moved pick is a new leaf joined to the skeleton (a copy), so the plan still names
skeleton nodes.
"""

from __future__ import annotations

import cv2
import networkx as nx
import numpy as np

from graphcloth.frame_geometry import add_leaf, boundary_points, frame_rotation, outer_contours
from planners.task import Plan
from planners.task.plan import Step, Target

__all__ = ["hem_at_corner", "sleeves_at_cuffs"]

# A long-sleeved plan's hem pick moves to the garment's corner within this reach of its leaf
# when the corner lies farther than the second share from it (shares of the square root of
# the area; tuned on long sleeve tops' states, seeds 0-199, see :func:`hem_at_corner`).
_HEM_REACH = 0.15
_HEM_MOVED = 0.05
# A hem pick this close to its side's sleeve pick (same unit) is that sleeve's end, swung
# down along the body: the corner is then walked to along the hem's edge, from its lowest
# point in the band of the side between the last two shares of the area's square root out
# from the centre line, to where the outline turns more than _HEM_TURN_DEG from the hem's
# direction (the chord of its first _HEM_CHORD, tangents over _HEM_TANGENT).
_HEM_ON_SLEEVE = 0.12
_HEM_START = (0.05, 0.2)
_HEM_CHORD = 0.1
_HEM_TANGENT = 0.08
_HEM_TURN_DEG = 40.0
# A short sleeve's cuff: the garment's edge within this reach of the sleeve's leaf, this
# close to the farthest out of it (across the garment's centre line); the pick moves to its
# middle when that lies farther than the last share from the leaf (shares of the square root
# of the area; tuned on short sleeve tops' states, seeds 0-199: a cap sleeve's cuff is about
# a third of it wide).
_CUFF_REACH = 0.35
_CUFF_BAND = 0.05
_CUFF_MOVED = 0.08


def sleeves_at_cuffs(
    skeleton: nx.Graph,
    plan: Plan,
    mask: np.ndarray,
    up: tuple[float, float],
    *,
    boundary: tuple[np.ndarray, np.ndarray, float] | None = None,
) -> tuple[nx.Graph, Plan]:
    """A short-sleeved plan whose first two steps (the sleeves) pick their cuffs' middles.

    For each sleeve pick, the cuff is the garment's boundary within ``_CUFF_REACH *
    sqrt(area)`` of it lying within ``_CUFF_BAND * sqrt(area)`` of the farthest out from the
    centre line on its side (in the frame of ``up``); where the boundary pixel nearest the
    cuff's mean lies more than ``_CUFF_MOVED * sqrt(area)`` from the pick, a leaf is added
    there and picked instead (the place is kept). A sleeve whose leaf ends its cuff already
    is left as it is.

    Parameters
    ----------
    skeleton : networkx.Graph
        The skeleton the plan names nodes of.
    plan : Plan
        A short-sleeved fold plan (its first two steps pick the sleeves).
    mask : (H, W) bool
        The garment mask.
    up : (float, float)
        The garment's up, image coordinates.
    boundary : (points, centre, size), optional
        :func:`graphcloth.frame_geometry.boundary_points` of ``mask``, when the caller has
        it already (``None``: found here).

    Returns
    -------
    skeleton : networkx.Graph
        A copy with the leaves added, or ``skeleton`` itself when no pick moved.
    plan : Plan
    """
    rotation = frame_rotation(up)
    boundary, centre, size = boundary if boundary is not None else boundary_points(mask)
    across = (boundary - centre) @ rotation[0]
    steps = list(plan.steps)
    graph = skeleton
    for i in (0, 1):
        step = steps[i]
        xy = np.asarray(step.pick.xy, np.float64)
        side = float(np.sign((xy - centre) @ rotation[0]))
        near = np.linalg.norm(boundary - xy, axis=1) <= _CUFF_REACH * size
        if side == 0.0 or not near.any():
            continue  # a pick on the centre line has no outward side
        out = side * across
        cuff = near & (out >= float(out[near].max()) - _CUFF_BAND * size)
        middle = boundary[cuff].mean(axis=0)
        pick = boundary[int(np.argmin(np.linalg.norm(boundary - middle, axis=1)))]
        if np.linalg.norm(pick - xy) <= _CUFF_MOVED * size:
            continue
        if graph is skeleton:
            graph = skeleton.copy()
        leaf = add_leaf(graph, pick, mask)
        steps[i] = Step(Target(leaf, (float(pick[0]), float(pick[1]))), step.place)
    return graph, Plan(plan.kind, plan.category, plan.image_size, tuple(steps))


def hem_at_corner(
    skeleton: nx.Graph,
    plan: Plan,
    mask: np.ndarray,
    up: tuple[float, float],
    *,
    boundary: tuple[np.ndarray, np.ndarray, float] | None = None,
) -> tuple[nx.Graph, Plan]:
    """A long-sleeved plan whose last step (the hem corner onto the top) picks the corner.

    A sleeve lying on the hem corner, or a leaf put at a fold's edge near it, can end the
    skeleton a little off the corner. The corner is the garment pixel within
    ``_HEM_REACH * sqrt(area)`` of the hem leaf farthest out and down on its side (in the
    frame of ``up``); where that lies more than ``_HEM_MOVED * sqrt(area)`` from the leaf,
    a leaf is added there and picked instead. Where the hem pick lies within
    ``_HEM_ON_SLEEVE * sqrt(area)`` of its side's sleeve pick (a sleeve swung down along the
    body, ending past the hem corner or on its leaf), the corner is walked to along the
    hem's edge instead (:func:`_hem_edge_corner`). Returns the skeleton (a copy when a leaf
    was added) and the plan. ``boundary``: as for :func:`sleeves_at_cuffs`.
    """
    rotation = frame_rotation(up)
    boundary, centre, size = boundary if boundary is not None else boundary_points(mask)
    local = (boundary - centre) @ rotation.T
    *first, last = plan.steps
    xy = np.asarray(last.pick.xy, np.float64)
    side = float(np.sign(((xy - centre) @ rotation.T)[0]))
    sleeves = [np.asarray(step.pick.xy, np.float64) for step in first]
    on_sleeve = any(
        np.linalg.norm(sleeve - xy) <= _HEM_ON_SLEEVE * size
        and float(np.sign(((sleeve - centre) @ rotation.T)[0])) == side
        for sleeve in sleeves
    )
    corner = _hem_edge_corner(mask, rotation, centre, size, side) if on_sleeve else None
    if corner is None:
        near = np.linalg.norm(boundary - xy, axis=1) <= _HEM_REACH * size
        reach = np.where(near, side * local[:, 0] + local[:, 1], -np.inf)
        corner = boundary[int(np.argmax(reach))]
        if not near.any():
            return skeleton, plan
    if np.linalg.norm(corner - xy) <= _HEM_MOVED * size:
        return skeleton, plan
    graph = skeleton.copy()
    leaf = add_leaf(graph, corner, mask)
    step = Step(Target(leaf, (float(corner[0]), float(corner[1]))), last.place)
    return graph, Plan(plan.kind, plan.category, plan.image_size, (*first, step))


def _hem_edge_corner(
    mask: np.ndarray, rotation: np.ndarray, centre: np.ndarray, size: float, side: float
) -> np.ndarray | None:
    """The hem's corner on ``side`` (+1: the garment's right) found along the hem's edge.

    From the outline's lowest point (in the frame ``rotation``, about ``centre``; the
    innermost of those within a pixel of it) in the band ``_HEM_START`` of the side, the
    outline is walked outwards along the hem until its tangent turns more than
    ``_HEM_TURN_DEG`` from the hem's first chord: the corner is the point walked farthest
    along that chord. A sleeve lying past the corner leaves the hem there (up its slit, or
    down its inner edge). ``None`` when the band has no outline.
    """
    outline = max(outer_contours(mask), key=cv2.contourArea)[:, 0].astype(np.float64)
    local = (outline - centre) @ rotation.T
    n = len(local)
    out = side * local[:, 0]
    band = (out >= _HEM_START[0] * size) & (out <= _HEM_START[1] * size)
    if not band.any():
        return None
    # The innermost of the band's lowest points (within a pixel): a chord from there runs
    # along the hem, not round its corner.
    low = band & (local[:, 1] >= float(local[band, 1].max()) - 1.0)
    start = int(np.argmin(np.where(low, out, np.inf)))
    tangent = max(2, int(round(_HEM_TANGENT * size)))
    chord = max(tangent, int(round(_HEM_CHORD * size)))
    # The way round the outline that heads out on this side.
    step = 1 if out[(start + chord) % n] > out[(start - chord) % n] else -1
    direction = local[(start + step * chord) % n] - local[start]
    direction = direction / max(float(np.linalg.norm(direction)), 1e-12)
    cosine = np.cos(np.deg2rad(_HEM_TURN_DEG))
    walked = [start]
    for k in range(1, n):
        i = (start + step * k) % n
        ahead = local[(i + step * tangent) % n] - local[i]
        if float(ahead @ direction) < cosine * float(np.linalg.norm(ahead)):
            break
        walked.append(i)
    walked += [(walked[-1] + step * k) % n for k in range(1, tangent + 1)]
    along = (local[walked] - local[start]) @ direction
    return outline[walked[int(np.argmax(along))]]
