"""Pulls that unfold a short trouser leg along its axis, planned from the two contour graphs.

A displaced pair of trousers often lies with a leg folded back over itself: its hem is folded
up, and the contour's fold edge runs across the leg well short of where the template's hem
lies. The matched-node plan (:func:`planners.task.flatten_plan`) pulls the fold edge's nodes
to the target nodes the warp paired them with, which can lie across the gap between the legs
or up at the crotch (on the tuning seeds, a folded hem pulled towards the crotch more than
doubled the error). :func:`leg_pulls` pulls the fold edge along the leg's axis instead, to
where the template says the leg ends, once per leg and episode (as the plan treats a part it
placed: a leg pulled once and still short is held taut by the rest of the pair, and pulled
again it slides the pair). The episode asks for them only on trousers far from flat
(:attr:`~graphcloth.pipeline.flatten_config.FlattenConfig.unfold_leg_error_px`): a nearly
flat pair has no slack for a pull to take up before the whole pair moves.

The template gives the axis and the legs: the axis is the target contour's principal axis,
pointing from the waist to the hems (the way the crotch's notch, the deepest of the target
contour, opens); each leg is the target nodes beyond the crotch on one side of the axis.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import networkx as nx
import numpy as np

from graphcloth.pipeline.flatten_config import FlattenConfig
from planners.task import Correspondence, Step, Target
from planners.task.flatten import _positions
from robots.checks import ArgumentValueError

__all__ = ["leg_pulls", "trouser_legs", "unfold_legs"]

#: A leg pull is taken only within 45 degrees of the leg's axis (the cosine).
LEG_AXIS_COS = float(np.cos(np.pi / 4))
#: Template nodes this close (pixels) to the farthest along the axis are a leg's hem.
HEM_BAND_PX = 5.0


def _crotch(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ring node of ``points`` (N, 2) deepest inside their convex hull (the crotch), and
    the direction from it to the middle of the hull edge that bridges its notch (the way the
    gap between the legs opens: towards the hems)."""
    ring = points.astype(np.float32)
    hull = cv2.convexHull(ring)
    depth = [cv2.pointPolygonTest(hull, (float(x), float(y)), True) for x, y in points]
    if max(depth) <= 1.0:
        raise ArgumentValueError("the target contour is convex: it has no crotch")
    deepest = int(np.argmax(depth))
    # the hull's corners in ring order; the notch lies between two consecutive ones
    corners = np.sort(cv2.convexHull(ring, returnPoints=False).ravel())
    after = int(np.searchsorted(corners, deepest))
    first, second = corners[after - 1], corners[after % len(corners)]
    return points[deepest], (points[first] + points[second]) / 2 - points[deepest]


def trouser_legs(goal: nx.Graph | np.ndarray) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """The template's leg axis, its waist-to-hem extent and its two legs' nodes.

    Parameters
    ----------
    goal : nx.Graph or np.ndarray
        The target contour graph (or its ``(N, 2)`` node positions, pixels) of flat trousers.

    Returns
    -------
    axis : np.ndarray, shape (2,)
        Unit vector along the principal axis of the target nodes, from the waist to the hems.
    extent : np.ndarray, shape (2,)
        The least and the greatest coordinate of the target nodes along ``axis`` (pixels):
        the waist's and the hems'.
    legs : list of np.ndarray
        For each side of the axis, the indices of the target nodes beyond the crotch.

    Raises
    ------
    robots.checks.ArgumentValueError
        A contour with no notch (no crotch) or with a side of no leg node.
    """
    points = _positions(goal)
    centre = points.mean(axis=0)
    _, _, rows = np.linalg.svd(points - centre, full_matrices=False)
    axis = rows[0]
    crotch, opening = _crotch(points)
    if opening @ axis < 0:
        axis = -axis
    along = (points - crotch) @ axis
    across = (points - crotch) @ np.array([-axis[1], axis[0]])
    legs = [np.flatnonzero((along > 0) & (side * across > 0)) for side in (1, -1)]
    if any(len(leg) == 0 for leg in legs):
        raise ArgumentValueError("the target contour has no node of a leg beyond its crotch")
    coordinates = points @ axis
    return axis, np.array([coordinates.min(), coordinates.max()]), legs


def leg_pulls(
    current: nx.Graph | np.ndarray,
    goal: nx.Graph | np.ndarray,
    matched: Correspondence,
    min_shortfall_px: float,
    *,
    done_targets: Sequence[int] = (),
) -> list[Step]:
    """Pulls of a short leg's fold edge along the leg's axis, the shortest leg first.

    A leg is short when, measured along the template's axis from the current contour's waist
    end, its farthest current node (among those matched to the leg's target nodes: the fold
    edge) falls short of the template's hem by more than ``min_shortfall_px``; its pull holds
    that node and carries it to the middle of the template's hem, if that lies within 45
    degrees of the axis (a leg lying beside its place is moved, not unfolded).

    Parameters
    ----------
    current, goal : nx.Graph or np.ndarray
        Contour graphs (or ``(N, 2)`` node positions, pixels) of the trousers now and of
        their target, with the same node count.
    matched : Correspondence
        The plan's match of current nodes to target nodes (:func:`planners.task.match_nodes`).
    min_shortfall_px : float
        A leg shorter than the template's by at most this (pixels, > 0) is left to the plan.
    done_targets : sequence of int
        Target nodes placed by earlier steps of the episode: a leg whose pull would place
        one of them (its hem's node) was pulled already and is left to the plan.

    Returns
    -------
    list of Step
        At most one pull per leg: pick the fold edge's current node, place the middle of the
        template's hem (its place node the leg's target node nearest that pixel).
    """
    if isinstance(min_shortfall_px, bool) or not min_shortfall_px > 0:
        raise ArgumentValueError(f"min_shortfall_px must be > 0, got {min_shortfall_px!r}")
    now, template = _positions(current), _positions(goal)
    if len(now) != len(template) or len(matched.target_index) != len(now):
        raise ArgumentValueError(
            f"contours and their match must have the same node count: {len(now)}, "
            f"{len(template)} and {len(matched.target_index)}"
        )
    done = {int(node) for node in done_targets}
    axis, (waist, hem), legs = trouser_legs(template)
    # lengths along the axis from the current contour's waist end: a pair of trousers moved
    # whole has no short leg
    length = now @ axis
    length -= length.min()
    pulls = []
    for leg in legs:
        nodes = np.flatnonzero(np.isin(matched.target_index, leg))
        if len(nodes) == 0:
            continue
        edge = int(nodes[np.argmax(length[nodes])])
        shortfall = (hem - waist) - float(length[edge])
        # the middle of the template's hem: the nodes of the leg farthest along the axis
        hem_nodes = leg[template[leg] @ axis >= hem - HEM_BAND_PX]
        place = template[hem_nodes].mean(axis=0)
        pull = place - now[edge]
        # a leg that lies beside its place rather than short of it is moved, not unfolded
        if shortfall <= min_shortfall_px or pull @ axis < LEG_AXIS_COS * np.linalg.norm(pull):
            continue
        nearest = int(leg[np.argmin(np.linalg.norm(template[leg] - place, axis=1))])
        if nearest in done:
            continue
        pick = Target(edge, (float(now[edge][0]), float(now[edge][1])))
        pulls.append((shortfall, Step(pick, Target(nearest, (float(place[0]), float(place[1]))))))
    return [step for _, step in sorted(pulls, key=lambda pull: -pull[0])]


def unfold_legs(
    config: FlattenConfig,
    category: str,
    error_px: float,
    current: nx.Graph,
    goal: nx.Graph,
    matched: Correspondence,
    done_targets: Sequence[int],
) -> list[Step]:
    """The leg pulls a flatten episode tries first in a view (:func:`leg_pulls`), or none.

    Parameters
    ----------
    config : FlattenConfig
        The episode's (its garment's) config: none without ``unfold_leg_px``, none in a view
        whose error is below ``unfold_leg_error_px``.
    category : str
        The garment's category: only trousers have legs to unfold.
    error_px : float
        The error ``e`` of the view, pixels.
    current, goal, matched, done_targets
        As for :func:`leg_pulls`.
    """
    if (
        config.unfold_leg_px is None
        or category != "trousers"
        or error_px < config.unfold_leg_error_px
    ):
        return []
    return leg_pulls(current, goal, matched, config.unfold_leg_px, done_targets=done_targets)
