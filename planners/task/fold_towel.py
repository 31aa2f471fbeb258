"""Fold plan for a towel (napkin, pillow case: any rectangle): in half, then in half again,
corners onto corners.

A rectangle's skeleton has a leaf near each corner. In the towel's frame (``up`` along its
long side), the plan is

==  ==============================  =========================================================
1   bottom-left corner -> top-left   fold in half across the long side ...
2   bottom-right corner -> top-right ... both corners of the bottom edge onto the top edge's
3   top-right corner -> top-left     then in half again: the doubled right edge onto the left
==  ==============================  =========================================================

Left and right are those of the image turned upright (``up`` at the top).
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from planners.task.plan import Plan, PlanError, Step, Target

__all__ = ["TOWEL_STEPS", "towel_corners", "towel_fold_plan"]

TOWEL_STEPS: tuple[tuple[str, str], ...] = (
    ("bottom_left", "top_left"),
    ("bottom_right", "top_right"),
    ("top_right", "top_left"),
)


def towel_corners(skeleton: nx.Graph, *, up: tuple[float, float] = (0.0, -1.0)) -> dict[str, int]:
    """The skeleton leaves nearest the towel's four corners, by role (``top_left``, ...).

    Each corner is the leaf farthest out along its diagonal of the towel's frame (positions
    divided by the towel's extent along each axis, so that a long towel's corners are found
    as well as a square napkin's).

    Raises
    ------
    PlanError
        Fewer than four leaves, or a zero ``up``.
    """
    if np.hypot(*up) == 0:
        raise PlanError("up direction must be non-zero")
    leaves = sorted(n for n, kind in skeleton.nodes(data="kind") if kind == "leaf")
    if len(leaves) < 4:
        raise PlanError(
            f"a towel fold plan needs four corner leaves, the skeleton has {len(leaves)}"
        )
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    rotation = np.array([[-uy, ux], [-ux, -uy]])
    nodes = sorted(skeleton.nodes)
    frame = np.array([skeleton.nodes[n]["pos"] for n in nodes], np.float64) @ rotation.T
    centre = 0.5 * (frame.min(axis=0) + frame.max(axis=0))
    extent = np.maximum(np.ptp(frame, axis=0), 1e-9)
    where = {n: (frame[i] - centre) / extent for i, n in enumerate(nodes)}
    corners: dict[str, int] = {}
    remaining = list(leaves)
    for role, (sx, sy) in (
        ("top_left", (-1, -1)),
        ("top_right", (1, -1)),
        ("bottom_right", (1, 1)),
        ("bottom_left", (-1, 1)),
    ):
        chosen = max(remaining, key=lambda n: sx * where[n][0] + sy * where[n][1])
        remaining.remove(chosen)
        corners[role] = chosen
    return corners


def towel_fold_plan(skeleton: nx.Graph, *, up: tuple[float, float] = (0.0, -1.0)) -> Plan:
    """Plan the folds of a towel from its skeleton graph (see the module docstring).

    Parameters
    ----------
    skeleton
        Skeleton graph: nodes with ``pos`` (x, y) pixels and ``kind``; graph attribute
        ``image_size`` (W, H).
    up
        Direction (image coordinates, y down) along the towel's long side.

    Returns
    -------
    Plan
        ``kind="fold"``, ``category="towel"``, three steps.

    Raises
    ------
    PlanError
        See :func:`towel_corners`.
    """
    corners = towel_corners(skeleton, up=up)

    def target(node: int) -> Target:
        x, y = skeleton.nodes[node]["pos"]
        return Target(int(node), (float(x), float(y)))

    width, height = skeleton.graph["image_size"]
    steps = tuple(Step(target(corners[a]), target(corners[b])) for a, b in TOWEL_STEPS)
    return Plan("fold", "towel", (int(width), int(height)), steps)
