"""The drag check of bin picking: after the lift, did cloth of another box come up too?

A held garment can take another with it: one lying on it, or caught in its folds. The robot
looks again with the overhead depth camera when the lift has ended (the arm still, the held
item hanging) and compares each box's pixels with the picture the pick was chosen from.
Where a box's cloth is now seen lower by more than ``drop`` (the cart's floor or the cloth
under it shows through), that cloth went away; where something is seen higher, the arm or
the hanging item covers it and the pixel says nothing. A box other than the one grasped
whose cloth went away over ``share`` of its still-visible pixels is taken as dragged. The
robot then opens the gripper where it is, over the cart, and chooses again from a new
picture (:mod:`graphcloth.pipeline.bin_picking`).

What it cannot see: a second item hidden under the held one (it lifts with it unseen), and
a box of the held item itself (a segmentation that cut one item into two parts flags the
other part; the episode then releases an item it held alone). Beside the look,
:func:`gripper_load` is what a wrist force sensor reads of the hanging cloth's weight; the
episode compares it with ``BinPickConfig.drag_load`` (more than one garment's weight).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentValueError, check_number

__all__ = ["DragCheck", "drag_check", "gripper_load"]


@dataclass(frozen=True)
class DragCheck:
    """What the look after the lift saw.

    Attributes
    ----------
    vacated : list of float
        Per box, the share of its still-visible pixels whose cloth went away (NaN: fewer
        than ``min_seen`` visible, or the box grasped).
    dragged : list of int
        Boxes taken as dragged (not the one grasped).
    """

    vacated: list[float]
    dragged: list[int]

    @property
    def seen(self) -> bool:
        """Some other box's cloth came up."""
        return bool(self.dragged)

    def to_json(self) -> dict:
        return {
            "vacated": [None if np.isnan(v) else round(float(v), 3) for v in self.vacated],
            "dragged": list(self.dragged),
        }


def drag_check(
    before: np.ndarray,
    after: np.ndarray,
    parts: Sequence[np.ndarray],
    grasped: int,
    *,
    drop: float = 0.02,
    share: float = 0.5,
    min_seen: int = 30,
) -> DragCheck:
    """Which boxes lost their cloth between the picture of a pick and the look after its lift.

    Parameters
    ----------
    before, after : np.ndarray, shape (H, W)
        World height of each pixel's point, m (NaN where the depth is invalid).
    parts : sequence of np.ndarray of bool, shape (H, W)
        Each box's pixels in ``before`` (its item's part).
    grasped : int
        The box grasped (not checked).
    drop : float
        A pixel's cloth went away when it is seen at least this much lower, m (> 0); one
        seen at least this much higher is covered (the arm, the hanging item).
    share : float
        A box is dragged when this share of its uncovered pixels went away (0 < share <= 1).
    min_seen : int
        Boxes with fewer uncovered pixels are not judged (>= 1).

    Returns
    -------
    DragCheck

    Raises
    ------
    ArgumentValueError
        Shapes that differ, ``grasped`` out of range, or bad thresholds.
    """
    before, after = np.asarray(before, dtype=float), np.asarray(after, dtype=float)
    if before.shape != after.shape or before.ndim != 2:
        raise ArgumentValueError(
            f"before and after must be (H, W) of one shape, got {before.shape}, {after.shape}"
        )
    if not 0 <= grasped < len(parts):
        raise ArgumentValueError(f"grasped box {grasped} is not one of {len(parts)} boxes")
    check_number(drop, "drop", minimum=0.0, low_open=True)
    check_number(share, "share", minimum=0.0, maximum=1.0, low_open=True)
    if int(min_seen) < 1:
        raise ArgumentValueError(f"min_seen must be at least 1, got {min_seen}")
    valid = np.isfinite(before) & np.isfinite(after)
    with np.errstate(invalid="ignore"):
        went = valid & (after < before - drop)
        covered = valid & (after > before + drop)
    vacated: list[float] = []
    dragged: list[int] = []
    for index, part in enumerate(parts):
        part = np.asarray(part, dtype=bool)
        if part.shape != before.shape:
            raise ArgumentValueError(f"box {index}'s part has shape {part.shape}")
        seen = part & valid & ~covered
        if index == grasped or seen.sum() < min_seen:
            vacated.append(float("nan"))
            continue
        gone = float((seen & went).sum()) / float(seen.sum())
        vacated.append(gone)
        if gone >= share:
            dragged.append(index)
    return DragCheck(vacated, dragged)


def gripper_load(model, data, equalities: Sequence[int]) -> float:
    """The vertical force the gripper holds up, N: what a wrist force sensor reads of the
    hanging cloth (the z parts of the grasp equalities' constraint forces at the last step).

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    equalities : sequence of int
        The grasp equalities' ids (active ones count).
    """
    import mujoco

    rows = np.flatnonzero(data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    ids = data.efc_id[rows]
    total = 0.0
    for equality in equalities:
        mine = rows[ids == int(equality)]
        # a connect or weld equality's first three rows are the world x, y, z of its force
        if len(mine) >= 3:
            total += float(data.efc_force[mine[2]])
    return abs(total)
