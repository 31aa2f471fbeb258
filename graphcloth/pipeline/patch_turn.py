"""A held patch turned over with the flap along a fold's carry, as a wrist roll turns it.

A grasp holds its vertices at fixed offsets in the gripper's frame (:meth:`Cloth.grasp
<robots.cloth_runtime.Cloth.grasp>`), and Baxter's top-down gripper keeps its orientation
along the arc: a patch of several vertices is carried over translated, its inner vertices
(towards the fold line at the pick) held beyond the grasped one at the place, bunching the
flap there and dragging the garment under it (the record's "The grasp"). :class:`PatchTurn`
turns the held offsets instead about the grasped vertex, about the horizontal axis parallel to
the fold line, by the angle the carry has swept about the fold line (0 at the pick, pi at the
place), so that the patch arrives face down, reversed along the carry, as a hand's wrist roll
lays it. The roll is applied to the hold (the constraints' anchors), not to the arm's joints: the
simulated fingers do not touch the cloth (``robot_contact=False``), so the arm's own
orientation does not change what the cloth feels.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robots.checks import ArgumentValueError
from robots.cloth_runtime import Cloth

__all__ = [
    "TURN_PERIOD_S",
    "TURNS_PER_FRAME",
    "PatchTurn",
    "carry_frames",
    "swept_angle",
    "turn_about",
]

#: Simulated seconds between a turned patch's re-anchorings along the carry: at 0.2 m/s a
#: held vertex 4 cm from the grasped one moves about 2 mm between them. Video frames still
#: come every 0.2 s, every :data:`TURNS_PER_FRAME`-th re-anchoring.
TURN_PERIOD_S = 0.04
TURNS_PER_FRAME = 5


def swept_angle(point: np.ndarray, pick: np.ndarray, place: np.ndarray) -> float:
    """The angle a fold's carry has swept about its fold line with the grasp at ``point``.

    The fold line is the perpendicular bisector of ``pick`` and ``place``; on the arc
    (:func:`planners.motion.arc_waypoints`) the horizontal progress ``f`` along the way from
    the pick is ``(1 - cos a) / 2`` at angle ``a``, so ``a = arccos(1 - 2 f)``, ``f`` clamped to
    [0, 1].

    Parameters
    ----------
    point, pick, place : np.ndarray, shape (3,)
        World positions, metres; ``pick`` and ``place`` apart horizontally.

    Returns
    -------
    float
        Radians in [0, pi].
    """
    across = np.asarray(place, dtype=float)[:2] - np.asarray(pick, dtype=float)[:2]
    length2 = float(across @ across)
    if not length2 > 0.0:
        raise ArgumentValueError("pick and place must be apart horizontally to sweep an angle")
    progress = float((np.asarray(point, dtype=float)[:2] - pick[:2]) @ across) / length2
    return float(np.arccos(1.0 - 2.0 * min(1.0, max(0.0, progress))))


def turn_about(offsets: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``offsets`` (N, 3) rotated by ``angle`` (radians) about the unit ``axis`` (3,)
    (Rodrigues' formula)."""
    offsets = np.asarray(offsets, dtype=float)
    cos, sin = np.cos(angle), np.sin(angle)
    return (
        offsets * cos + np.cross(axis, offsets) * sin + np.outer(offsets @ axis, axis) * (1.0 - cos)
    )


class PatchTurn:
    """Turns one arm's held patch over with a fold's carry (see the module docstring).

    Parameters
    ----------
    cloth : Cloth
    arm : str
    pick, place : np.ndarray, shape (3,)
        The grasp frame's pick and place targets, metres (apart horizontally).

    Notes
    -----
    :meth:`hold` records the patch at the grasp; each call of :meth:`update` (a frame
    callback of the carry's execution) then re-anchors it for where the grasp point is.
    """

    def __init__(self, cloth: Cloth, arm: str, pick: np.ndarray, place: np.ndarray) -> None:
        self.cloth, self.arm = cloth, arm
        self.pick = np.asarray(pick, dtype=float)
        self.place = np.asarray(place, dtype=float)
        across = self.place[:2] - self.pick[:2]
        if not float(np.hypot(*across)) > 0.0:
            raise ArgumentValueError("a patch turns only on a carry between apart pick and place")
        direction = np.array([across[0], across[1], 0.0]) / float(np.hypot(*across))
        # z x direction: the inner vertices (along +direction) swing down and under, then back
        self.axis = np.cross([0.0, 0.0, 1.0], direction)
        self._pivot: np.ndarray | None = None  # the grasped vertex's offset from the grasp point
        self._patch: np.ndarray | None = None  # the held vertices' offsets from it
        self._angle = 0.0  # the most swept so far: a carry that slides back does not unturn

    def hold(self, site_point: np.ndarray, held: list[int]) -> None:
        """Record the held vertices (nearest first) against the grasp point ``site_point``
        (3,) at the grasp."""
        if not held:
            return
        positions = self.cloth.vertices()[held]
        self._pivot = positions[0] - np.asarray(site_point, dtype=float)
        self._patch = positions - positions[0]

    def update(self, site_point: np.ndarray) -> None:
        """Hold the patch turned by the angle swept with the grasp point at ``site_point``
        (3,), or by the most swept so far where that is more; nothing before :meth:`hold` or
        once let go."""
        if self._patch is None or not self.cloth.grasped(self.arm):
            return
        self._angle = max(self._angle, swept_angle(site_point, self.pick, self.place))
        turned = turn_about(self._patch, self.axis, self._angle)
        self.cloth.hold_at(self.arm, np.asarray(site_point) + self._pivot + turned)


def carry_frames(
    frame: Callable[[object], None] | None,
    turn: PatchTurn | None,
    grasp_site: Callable[[str], np.ndarray],
) -> dict:
    """The ``on_frame`` and ``frame_period_s`` of a carry's execution
    (:func:`planners.motion.execute_trajectory`).

    Parameters
    ----------
    frame : callable (Simulation) -> None, optional
        The video's frame callback, due every 0.2 simulated s.
    turn : PatchTurn, optional
        None: ``frame`` alone at the executor's period. Else the patch is re-anchored every
        :data:`TURN_PERIOD_S` and every :data:`TURNS_PER_FRAME`-th call goes on to ``frame``.
    grasp_site : callable (arm) -> np.ndarray
        The world pose (4, 4) of an arm's grasp point now
        (:meth:`~graphcloth.pipeline.scene.GarmentScene.grasp_site`).
    """
    if turn is None:
        return {"on_frame": frame}
    calls = [0]

    def turning(simulation: object) -> None:
        turn.update(grasp_site(turn.arm)[:3, 3])
        calls[0] += 1
        if frame is not None and calls[0] % TURNS_PER_FRAME == 0:
            frame(simulation)

    return {"on_frame": turning, "frame_period_s": TURN_PERIOD_S}
