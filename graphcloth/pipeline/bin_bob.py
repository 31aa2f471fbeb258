"""Bobbing: after a close that held nothing, open, go further down and close again.

The fingertips go to a height set by the pick's picture (:mod:`graphcloth.pipeline.bin_pinch`,
half a layer into the item's top). Cloth pictured still moving (at the rest cap) goes on
sinking while the arm travels to it, and the pads close above it (held-out carts 104 and 117
with the default 8 s cap; tuning carts 1, 4 and 5 pictured at a 1 s cap, where the item that
had been pictured under the pads was found 6-12 mm lower). A gripper that closes on nothing
closes fully, which the robot reads from its fingers; it then opens, lowers the grasp frame by
``step`` and closes again, down to the lowest grasp, as the sorting study's robot bobs for the
top item of its pile. A step of one layer spacing never passes a layer: the close before held
nothing, so the fingertips were above the top layer, and one layer lower they reach it but not
the layer under it. Once something is held (or the lowest grasp is reached) the arm goes back
up the same straight path, to where the pick's planned lift starts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planners.motion import MotionPlanner, MotionPlanningError
from planners.motion.trajectory import JointTrajectory
from robots.checks import check_number
from robots.geometry import UP

__all__ = ["Bob", "bob_down"]


@dataclass(frozen=True)
class Bob:
    """What :func:`bob_down` did.

    Attributes
    ----------
    items : tuple of int
        Items the last close held (empty: nothing down to the lowest grasp).
    closes : int
        Closes after the first.
    depth_m : float
        How far below the first close the last one was, m.
    """

    items: tuple[int, ...]
    closes: int
    depth_m: float


def bob_down(
    planner: MotionPlanner,
    arm_q: Callable[[], np.ndarray],
    frame_z: float,
    lowest_z: float,
    step: float,
    *,
    run: Callable[[JointTrajectory], None],
    close: Callable[[], tuple[int, ...]],
    release: Callable[[], None],
) -> Bob:
    """Open, lower by ``step``, close, until a close holds something or the grasp frame is at
    ``lowest_z``; then back up to where the first close was.

    Parameters
    ----------
    planner : MotionPlanner
        The picking arm's (straight moves, collision-checked).
    arm_q : callable
        The arm's configuration now, radians (7,).
    frame_z : float
        Height of the grasp frame at the first close, world m.
    lowest_z : float
        The grasp frame goes no lower, world m (no descent at all when ``frame_z`` is
        within 1 mm of it).
    step : float
        Descent between two closes, m (> 0); the last is shorter where ``lowest_z`` is nearer.
    run : callable
        Executes a trajectory from the arm's configuration now.
    close, release : callable
        Close the gripper (returns the items it holds) and open it.

    Returns
    -------
    Bob
    """
    check_number(step, "step", minimum=0.0, low_open=True)
    paths: list[np.ndarray] = []
    depth, items, closes = 0.0, (), 0
    while not items:
        move = min(step, frame_z - lowest_z - depth)
        if move < 1e-3:  # at the lowest grasp already (IK steps are 1 mm or more)
            break
        try:
            path = planner.cartesian_path(arm_q(), -move * UP, step=min(0.01, move))
        except MotionPlanningError:  # a finger would meet the floor or a wall: close as is
            break
        release()
        run(planner.time_path(path))
        paths.append(path)
        depth += move
        items = close()
        closes += 1
    if paths:  # back up the same path, to where the lift starts
        ups = [path[::-1] for path in reversed(paths)]
        # each descent started where the last ended, up to tracking error: one knot there
        up = np.vstack([part[:-1] for part in ups[:-1]] + [ups[-1]])
        run(planner.time_path(up))
    return Bob(tuple(items), closes, depth)
