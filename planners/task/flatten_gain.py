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
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from planners.task.flatten import _positions, flatten_error
from planners.task.plan import PlanError, Step
from robots.checks import ArgumentTypeError, check_integer, check_number

__all__ = ["predicted_flatten_error"]


def predicted_flatten_error(
    current: nx.Graph | np.ndarray,
    target: nx.Graph | np.ndarray,
    step: Step,
    *,
    carry_px: float | None = None,
    drag: int | None = None,
    slide: float = 0.0,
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

    Returns
    -------
    float
        Predicted ``e`` after the step, pixels.

    Raises
    ------
    PlanError
        The pick node does not index ``current``, or the contours differ in node count.
    robots.checks.ArgumentTypeError, robots.checks.ArgumentValueError
        ``step``, ``carry_px``, ``drag`` or ``slide`` of the wrong type or out of range.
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
    offset = np.asarray(step.place.xy, np.float64) - a[pick]
    if carry_px is not None:
        carry_px = check_number(carry_px, "carry_px", minimum=0.0, low_open=True)
        length = float(np.hypot(*offset))
        if length > carry_px:
            offset *= carry_px / length
    moved = a + slide * offset
    for k in range(-width, width + 1):
        moved[(pick + k) % n] += (1.0 - slide) * offset * (1.0 - abs(k) / (width + 1))
    return flatten_error(moved, b)
