"""World pick and place points -> top-down grasp targets and the arm that reaches them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentValueError

__all__ = ["GraspTargets", "choose_arm", "grasp_targets"]

#: Lowest height of the grasp frame above the table top at which Baxter's fingertips stay clear
#: of it (the Pinocchio finger geometry touches the top at 2 cm), metres.
MIN_GRASP_HEIGHT = 0.025


@dataclass(frozen=True)
class GraspTargets:
    """Where the grasp frame goes, pointing down, to pick and to release.

    Attributes
    ----------
    pick, place : np.ndarray, shape (3,)
        World positions of the grasp frame, metres.
    arm : str
        ``"left"`` or ``"right"``.
    """

    pick: np.ndarray
    place: np.ndarray
    arm: str


def choose_arm(pick: np.ndarray, place: np.ndarray) -> str:
    """The arm on the side of the pick and place midpoint: left for world y >= 0 (Baxter's left)."""
    middle = 0.5 * (np.asarray(pick, float)[1] + np.asarray(place, float)[1])
    return "left" if middle >= 0.0 else "right"


def grasp_targets(
    pick_surface: np.ndarray,
    place_surface: np.ndarray,
    table_top_z: float,
    *,
    pinch_depth: float = 0.005,
    release_height: float = 0.01,
    arm: str | None = None,
) -> GraspTargets:
    """Top-down grasp frame positions for picking at one surface point and releasing at another.

    Parameters
    ----------
    pick_surface, place_surface : np.ndarray, shape (3,)
        Garment (or table) surface points seen by the camera, world frame, metres.
    table_top_z : float
        Height of the table top, metres.
    pinch_depth : float
        The grasp frame goes this far below the seen surface to pinch the cloth, metres
        (>= 0); never below :data:`MIN_GRASP_HEIGHT` above the table.
    release_height : float
        The held cloth is let go this far above the surface under the place point, metres:
        the grasp frame releases that much higher than it was above the cloth at the pick
        (2 cm there on a thin layer, where the fingertip clearance holds it above the
        pinch). Releasing the frame at the same height above the place would press the held
        layer into the one under it.
    arm : str, optional
        Force an arm; default :func:`choose_arm`.

    Returns
    -------
    GraspTargets
    """
    pick = np.asarray(pick_surface, dtype=float)
    place = np.asarray(place_surface, dtype=float)
    if pick.shape != (3,) or place.shape != (3,) or not np.all(np.isfinite([*pick, *place])):
        raise ArgumentValueError("pick and place surface points must be finite 3-vectors")
    if pinch_depth < 0 or release_height < 0:
        raise ArgumentValueError(
            f"pinch_depth and release_height must be >= 0, got {pinch_depth}, {release_height}"
        )
    lowest = table_top_z + MIN_GRASP_HEIGHT
    pick_target = np.array([pick[0], pick[1], max(pick[2] - pinch_depth, lowest)])
    held_below = pick_target[2] - pick[2]
    place_z = max(place[2] + release_height + held_below, lowest)
    place_target = np.array([place[0], place[1], place_z])
    chosen = choose_arm(pick, place) if arm is None else arm
    if chosen not in ("left", "right"):
        raise ArgumentValueError(f"arm must be 'left' or 'right', got {chosen!r}")
    return GraspTargets(pick_target, place_target, chosen)
