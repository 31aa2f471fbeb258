"""How a held object travels from its pick to its place: the carries of :func:`pick_and_place`.

A free transit planned by OMPL in joint space is collision-free, but its grasp point wanders
(in a flattening step it swung 8 cm sideways and back before heading for the target), and held
cloth follows every centimetre of it, dragging the whole garment over the table. The
Cartesian carries keep the grasp point on a chosen curve instead:

- ``"transit"``: lift straight up, a free move (OMPL) to above the place, descend onto it. For
  rigid objects and drops: a carry over a basket that releases into it is a transit whose
  place is the release point above the basket's floor.
- ``"line"``: lift, carry along the straight line to above the place, lower (flattening: the
  part slides low over the table).
- ``"arc"``: a half circle in the vertical plane through pick and place, centred on the fold
  line halfway between them (folding, :func:`arc_waypoints`). The held part turns over about
  the fold line at a constant distance from it, so it neither hangs onto the rest of the
  garment nor pulls it along; a straight carry at a fixed height drags the hanging part over
  the body. Long folds flatten the circle into a half ellipse no higher than the lift height:
  a 13 cm high arc over a long sleeve top raised Baxter's elbow into its head.
- ``"gravity"``: a gravity fold (g-fold: van den Berg, Miller, Goldberg and Abbeel,
  "Gravity-based robotic cloth folding", WAFR 2010; :func:`gravity_fold_waypoints`): in the
  same vertical plane the grasp point rises as far as it is from the fold line, falling again
  beyond it, so that the held part hangs straight down from the gripper with its lower end on
  the fold line, the rest lying flat on either side. An arc holds the part taut along its
  chord as it turns over, so that its own weight pulls cloth over the fold line after it: the
  crease slides towards the place, the flap lands bunched against it and springs out past its
  target once let go.
- ``"drag"``: the straight line from the pick to the place at the grasp's height, the part
  sliding on the surface all the way.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import inf

import numpy as np

from robots.checks import ArgumentValueError

__all__ = ["CARRY_KINDS", "TIMINGS", "Carry", "arc_waypoints", "gravity_fold_waypoints"]

#: The shapes of the loaded move, see the module docstring.
CARRY_KINDS = ("transit", "line", "arc", "gravity", "drag")

#: How :func:`~planners.motion.pick_and_place` times its Cartesian moves (its ``timing``):
#: at rest at each IK waypoint, or through them.
TIMINGS = ("stop", "through")


@dataclass(frozen=True)
class Carry:
    """How :func:`~planners.motion.pick_and_place` moves the held object.

    Attributes
    ----------
    kind : str
        One of :data:`CARRY_KINDS` (default ``"transit"``).
    lift_height : float
        ``"transit"`` and ``"line"``: the grasp point rises this far above the pick before the
        carry (a line carry descends as far onto the place); ``"arc"``, ``"gravity"``: the
        carry rises at most this far; ``"drag"``: unused. Metres, > 0 (default 0.1).
    speed, acceleration : float or None
        When :func:`~planners.motion.pick_and_place` times its Cartesian moves through their
        waypoints (``timing="through"``), the held object's grasp point moves at most this
        fast (m/s) and changes its speed at most this fast (m/s^2) on the Cartesian part of
        the carry; None (default): only the joint limits bound them. Positive.
    end_speed : float or None
        With ``timing="through"``: over the carry's last ``end_length`` metres the grasp
        point moves at most this fast, m/s (> 0): the part hanging from the gripper is not
        swung onto the place by the carry's last deceleration. None (default): no slower end.
    end_length : float
        Length of the slower end, metres along the grasp point's path (> 0; default 0.05).
    slide_back : float
        ``"arc"``, ``"gravity"``: the carry ends this far beyond the place, along the way from
        the pick, and slides back onto it at the place's height, metres (>= 0; default 0: it
        ends at the place). The flap is laid down past its crease, then eased back onto its
        target over the layer under it.
    """

    kind: str = "transit"
    lift_height: float = 0.1
    speed: float | None = None
    acceleration: float | None = None
    end_speed: float | None = None
    end_length: float = 0.05
    slide_back: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in CARRY_KINDS:
            raise ArgumentValueError(f"carry kind must be one of {CARRY_KINDS}, got {self.kind!r}")
        if not self.lift_height > 0.0:
            raise ArgumentValueError(f"lift_height must be positive, got {self.lift_height}")
        if not (isinstance(self.end_length, int | float) and 0.0 < self.end_length < inf):
            raise ArgumentValueError(
                f"carry end_length must be positive and finite, got {self.end_length!r}"
            )
        if not (isinstance(self.slide_back, int | float) and 0.0 <= self.slide_back < inf):
            raise ArgumentValueError(
                f"carry slide_back must be non-negative and finite, got {self.slide_back!r}"
            )
        if self.slide_back > 0.0 and self.kind not in ("arc", "gravity"):
            raise ArgumentValueError(
                f"carry slide_back needs an arc or gravity carry, got kind {self.kind!r}"
            )
        for name in ("speed", "acceleration", "end_speed"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, int | float) and 0.0 < value < inf):
                raise ArgumentValueError(
                    f"carry {name} must be None or positive and finite, got {value!r}"
                )


def _fold_over(
    pick: np.ndarray, place: np.ndarray, height: float | None, step: float, name: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """Checked ``pick``, ``place`` (3,), their horizontal offset (2,), half its length (the
    fold's radius) and the rise (the radius, or ``height`` where lower), metres."""
    pick = np.asarray(pick, dtype=float)
    place = np.asarray(place, dtype=float)
    if pick.shape != (3,) or place.shape != (3,):
        raise ArgumentValueError(
            f"pick and place must be 3-vectors, got {pick.shape} and {place.shape}"
        )
    if not step > 0.0:
        raise ArgumentValueError(f"step must be positive, got {step}")
    if height is not None and not height > 0.0:
        raise ArgumentValueError(f"{name} height must be positive, got {height}")
    across = place[:2] - pick[:2]
    radius = 0.5 * float(np.hypot(*across))
    if radius < 0.005:
        raise ArgumentValueError(
            f"pick and place are {2 * radius:.4f} m apart horizontally: too close to fold over"
        )
    return pick, place, across, radius, radius if height is None else min(radius, height)


def arc_waypoints(
    pick: np.ndarray, place: np.ndarray, *, height: float | None = None, step: float = 0.01
) -> np.ndarray:
    """Points of the half circle that turns ``pick`` over onto ``place`` about their midpoint.

    The circle stands in the vertical plane through both points, its centre halfway between
    them and its radius half their horizontal distance; the height also blends from the
    pick's to the place's (as the horizontal progress does), so that the ends are exact.

    Parameters
    ----------
    pick, place : np.ndarray, shape (3,)
        World positions, metres; at least 1 cm apart horizontally.
    height : float, optional
        Highest rise above the blended height, metres (> 0): the circle becomes a half
        ellipse of this vertical semi-axis where it is less than the radius.
    step : float
        Longest distance between consecutive points along the arc, metres (> 0).

    Returns
    -------
    np.ndarray, shape (K, 3)
        From just after ``pick`` to ``place`` inclusive.
    """
    pick, place, across, radius, rise = _fold_over(pick, place, height, step, "arc")
    # the point moves at most this fast per radian of the angle: the count keeps chords <= step
    speed = np.hypot(radius, 0.5 * abs(place[2] - pick[2]) + rise)
    count = max(2, int(np.ceil(np.pi * speed / step)))
    angle = np.linspace(0.0, np.pi, count + 1)[1:]
    blend = 0.5 * (1.0 - np.cos(angle))
    xy = pick[:2] + np.outer(blend, across)
    z = pick[2] + blend * (place[2] - pick[2]) + rise * np.sin(angle)
    return np.column_stack([xy, z])


def gravity_fold_waypoints(
    pick: np.ndarray, place: np.ndarray, *, height: float | None = None, step: float = 0.01
) -> np.ndarray:
    """Points of the gravity fold that turns ``pick`` over onto ``place`` about their midpoint.

    In the vertical plane through both points the grasp point rises above the blended height
    (that of the pick, blending into the place's with the horizontal progress) as far as it
    is horizontally from the fold line, the perpendicular bisector of pick and place: a
    triangle whose apex, half their horizontal distance high, stands over the fold line. A
    part held at its edge then hangs straight down from the gripper onto the fold line, the
    rest of it lying flat (on the pick's side before the apex, folded over onto the place's
    after it), so that its weight pulls no cloth over the fold line.

    Parameters
    ----------
    pick, place : np.ndarray, shape (3,)
        World positions, metres; at least 1 cm apart horizontally.
    height : float, optional
        Highest rise above the blended height, metres (> 0): the triangle is cut flat at this
        height where it is less than half the horizontal distance.
    step : float
        Longest distance between consecutive points along the path, metres (> 0).

    Returns
    -------
    np.ndarray, shape (K, 3)
        From just after ``pick`` to ``place`` inclusive; the corners (the apex, or the ends
        of the flat top) are waypoints.
    """
    pick, place, across, radius, rise = _fold_over(pick, place, height, step, "gravity fold")
    # horizontal progress 0..1 at the path's corners: where the rise reaches its top and leaves it
    top = (radius - rise) / (2.0 * radius)
    corners = np.unique([0.0, 0.5 - top, 0.5 + top, 1.0])
    fractions = [np.array([0.0])]
    for start, end in zip(corners[:-1], corners[1:], strict=True):
        # a segment's length bounds its 3-D length: horizontal and vertical at most equal
        length = np.sqrt(2.0) * (end - start) * 2.0 * radius + abs(place[2] - pick[2])
        count = max(1, int(np.ceil(length / step)))
        fractions.append(np.linspace(start, end, count + 1)[1:])
    blend = np.concatenate(fractions)[1:]
    xy = pick[:2] + np.outer(blend, across)
    from_fold = np.abs(blend - 0.5) * 2.0 * radius
    z = pick[2] + blend * (place[2] - pick[2]) + np.minimum(radius - from_fold, rise)
    return np.column_stack([xy, z])
