"""What a flatten step is expected to gain: the error ``e`` after its pull, as the plan sees it.

A flatten step carries its picked contour node towards its target node (at most a carry
length per step); the gripper holds a patch of cloth, and the part around it follows. The
prediction moves the picked node by the carried displacement and its ring neighbours by a
share of it that falls linearly to 0 beyond ``drag`` ring steps, the neighbourhood that
:func:`~planners.task.flatten_plan` already assumes a pull drags along (its
``min_separation``), and scores the moved contour against the target with
:func:`~planners.task.flatten_error`. It knows nothing of friction or slack: whether a pull
slides the whole garment instead of spreading it is the risk the episode weighs the gain
against.

The slide (a share of the carry by which the whole garment moves) is a translation along the
pull by default; with ``turn`` it is a rigid tow: the garment, dragged by one point over a
table with the same friction everywhere, turns about its centre as well as moving, as much as
a rigid body would for that point to follow the carry (:func:`tow_motion`). A sleeve pulled
sideways turns the whole top about its body, which a translation does not see.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from planners.task.flatten import _positions, flatten_error
from planners.task.plan import PlanError, Step
from robots.checks import ArgumentTypeError, check_integer, check_number

__all__ = ["predicted_flatten_error", "tow_motion"]


def predicted_flatten_error(
    current: nx.Graph | np.ndarray,
    target: nx.Graph | np.ndarray,
    step: Step,
    *,
    carry_px: float | None = None,
    drag: int | None = None,
    slide: float = 0.0,
    turn: bool = False,
) -> float:
    """The flatten error ``e`` (pixels) the contour would have after ``step``'s pull.

    Parameters
    ----------
    current, target
        Contour graphs (node order) or ``(N, 2)`` positions with the same node count, pixels.
    step : Step
        Pick node of ``current``, placed at ``step.place.xy`` (pixels).
    carry_px : float or None
        The pull carries the node at most this far (pixels, > 0), as the episode's
        ``max_carry`` does; None: all the way to its place.
    drag : int or None
        Ring neighbours within this many steps of the pick follow its pull, by a share
        ``1 - k / (drag + 1)`` at ring distance ``k``; default ``N // 8`` (the plan's
        ``min_separation``). Integer in [0, N // 2].
    slide : float
        Share of the carry (in [0, 1]) by which every node moves, the garment sliding as a
        whole; the pick still moves by the whole carry and its ring neighbours by the drag's
        share of the rest. Default 0: only the dragged part moves.
    turn : bool
        The slide is a rigid tow (:func:`tow_motion`: the garment turns about its centre as
        well as moving, so that the pick would follow the carry) instead of a translation
        along the pull (default False). The pick still moves by the whole carry, its ring
        neighbours by the drag's share of what the tow leaves.

    Returns
    -------
    float
        Predicted ``e`` after the step, pixels.

    Raises
    ------
    PlanError
        The pick node does not index ``current``, or the contours differ in node count.
    robots.checks.ArgumentTypeError, robots.checks.ArgumentValueError
        ``step``, ``carry_px``, ``drag``, ``slide`` or ``turn`` of the wrong type or out of
        range.
    """
    if not isinstance(step, Step):
        raise ArgumentTypeError(f"step must be a planners.task.Step, got {step!r}")
    a, b = _positions(current), _positions(target)
    n = len(a)
    if len(b) != n:
        raise PlanError(f"contours must have the same node count: {n} vs {len(b)}")
    pick = step.pick.node
    if not 0 <= pick < n:
        raise PlanError(f"the step's pick node {pick} does not index the {n} current nodes")
    width = (
        max(n // 8, 1) if drag is None else check_integer(drag, "drag", minimum=0, maximum=n // 2)
    )
    slide = check_number(slide, "slide", minimum=0.0, maximum=1.0)
    if not isinstance(turn, bool):
        raise ArgumentTypeError(f"turn must be a bool, got {turn!r}")
    offset = np.asarray(step.place.xy, np.float64) - a[pick]
    if carry_px is not None:
        carry_px = check_number(carry_px, "carry_px", minimum=0.0, low_open=True)
        length = float(np.hypot(*offset))
        if length > carry_px:
            offset *= carry_px / length
    # each node's move with the garment: the carry's translation, or the tow's rigid motion;
    # the pick's ring neighbours are dragged by what that leaves of the pick's carry
    if turn:
        whole = tow_motion(a, pick, offset)
        moved, rest = a + slide * whole, offset - slide * whole[pick]
    else:
        moved, rest = a + slide * offset, (1.0 - slide) * offset
    for k in range(-width, width + 1):
        moved[(pick + k) % n] += rest * (1.0 - abs(k) / (width + 1))
    return flatten_error(moved, b)


def tow_motion(contour: nx.Graph | np.ndarray, pick: int, carry: np.ndarray) -> np.ndarray:
    """Each contour node's move when the garment is towed rigidly by node ``pick``.

    A flat body dragged over a table by one point, with the same friction everywhere under it,
    moves by a translation ``v`` and a turn ``w`` about its centre ``c`` in the ratio of the
    force and its moment about ``c`` (the ellipsoidal limit surface of planar sliding:
    ``v = k F``, ``w = k (r x F) / rho^2``, ``rho^2`` the body's mean squared distance from
    ``c``). Solved for the pick, at ``r`` from ``c``, to move by ``carry``:
    ``(I + r_perp r_perp^T / rho^2) v = carry``, ``w = r_perp . v / rho^2``. A pick at the
    centre moves the body without a turn; one far out along the pull turns it little, one far
    out across the pull mostly turns it. The body is the polygon the contour bounds (its area
    centroid and polar moment).

    Parameters
    ----------
    contour : nx.Graph or np.ndarray
        Contour graph (node order) or ``(N, 2)`` ring positions, pixels.
    pick : int
        The towed node, ``0..N-1``.
    carry : array_like, shape (2,)
        The pick's move, pixels.

    Returns
    -------
    np.ndarray, shape (N, 2)
        Each node's move, pixels (the pick's is ``carry``).

    Raises
    ------
    PlanError
        ``pick`` does not index the contour, or the contour bounds no area.
    """
    a = _positions(contour)
    n = len(a)
    if isinstance(pick, bool) or not isinstance(pick, int | np.integer) or not 0 <= pick < n:
        raise PlanError(f"the towed node {pick!r} does not index the {n} contour nodes")
    carry = np.asarray(carry, np.float64).reshape(2)
    centre, rho2 = _area_moments(a)
    r = a[pick] - centre
    across = np.array([-r[1], r[0]])
    v = np.linalg.solve(np.eye(2) + np.outer(across, across) / rho2, carry)
    w = float(across @ v) / rho2
    rel = a - centre
    return v[None, :] + w * np.column_stack([-rel[:, 1], rel[:, 0]])


def _area_moments(ring: np.ndarray) -> tuple[np.ndarray, float]:
    """Area centroid (2,) and mean squared distance from it of the polygon ``ring`` bounds."""
    x, y = ring[:, 0], ring[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    cross = x * y1 - x1 * y
    area = cross.sum() / 2.0
    if abs(area) < 1e-9:
        raise PlanError("the contour bounds no area: a tow has no centre to turn about")
    centre = np.array([((x + x1) * cross).sum(), ((y + y1) * cross).sum()]) / (6.0 * area)
    polar = (cross * (x * x + x * x1 + x1 * x1 + y * y + y * y1 + y1 * y1)).sum() / 12.0
    return centre, float(polar / area - centre @ centre)
