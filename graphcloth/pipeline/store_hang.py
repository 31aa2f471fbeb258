"""The held item's hanging length seen over the basket, and the release it sets.

The carry's hanging length is estimated before the grasp from the item's segmented area in
the pile's depth image (:func:`graphcloth.pipeline.store_carry.hanging_length`). Where that
area spans several items the estimate runs to 0.4-0.8 m against 0.16-0.31 m hung, the carry
is capped at the arms' highest and the release 5 cm under it, and the cloth falls 9-36 cm
onto the contents: on the held-out piles 630-652, 4 of the 7 releases so capped left their
item over a wall at its only grasp (641, 642 and 651, eighteenth pass). With
``StoreConfig.hang_view`` the arm stops over the basket at the carry height and a depth
camera beside the workcell looks at the held cloth from the front (the overhead camera moved
there, :meth:`~graphcloth.pipeline.store_scene.StoreScene.hang_view`); the lowest cloth seen
under the fingers gives the hanging length, and the lowering takes the cloth's lower end to
:data:`HANG_VIEW_GAP` over the contents before the fingers open.

Two more looks build on it. With ``StoreConfig.hang_lift`` the arm stops right after the
straight lift and the same view looks at the cloth over the pick: the carry's height is set
from the hang seen there (:func:`lift_carry_z`), not the estimate, which fell 15 cm short on
held-out pile 661 and let the cloth drag over the pile-side wall on the way in (eighteenth
pass). With ``StoreConfig.hang_wait_s`` each look is taken again, the arm held still, while
the seen cloth still moves (:func:`still`), so that the lowering starts with the cloth near
the vertical (tuning pile 641: 17-21 cm off it after a wide transit).
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError, check_number

__all__ = [
    "HANG_CENTRE_REACH",
    "HANG_LIFT_RESTING",
    "HANG_VIEW_DISTANCE",
    "HANG_VIEW_FINGERS",
    "HANG_VIEW_FLOOR",
    "HANG_VIEW_GAP",
    "HANG_VIEW_RADIUS",
    "HANG_WAIT_MOVE",
    "HANG_WAIT_STEP",
    "centring_shift",
    "held_cloth",
    "hanging_bottom",
    "lift_carry_z",
    "seen_release_z",
    "still",
]

#: The hang view's camera looks along world -x at the grasp frame from this far in front of
#: it, m: over the camera's 0.5 m near clipping distance, and at 60 degrees it sees 0.46 m up
#: and down, from the arms' highest carry to under the rim.
HANG_VIEW_DISTANCE = 0.8
#: Seen points within this horizontal distance of the grasp frame belong to the held cloth,
#: m: an item held at one point hangs about under it (the cloth's centre lay within 3 cm of
#: the grasp point's vertical at the open, fifteenth pass; a towel hangs 0.3 m wide).
HANG_VIEW_RADIUS = 0.2
#: Seen points less than this under the grasp frame are the fingers, m (their pads reach
#: 1.85 cm below it).
HANG_VIEW_FINGERS = 0.025
#: Seen points less than this over the rim or the contents are the basket's, m: the cloth's
#: lower end is measured above them (lower, it is hidden behind the wall or lies on them).
HANG_VIEW_FLOOR = 0.01
#: The lowering takes the seen lower end of the held cloth this far over the contents before
#: the fingers open, m: the item is set down rather than dropped.
HANG_VIEW_GAP = 0.02


#: Between two looks :data:`HANG_WAIT_STEP` apart the held cloth is still where its seen lower
#: end and the centre of its seen points each moved less than this, m (the view's pixel is
#: 8 mm at 0.8 m).
HANG_WAIT_MOVE = 0.01
#: The arm holds still this long between two looks at the held cloth, simulated s.
HANG_WAIT_STEP = 0.1
#: Over the pick (``StoreConfig.hang_lift``) the held cloth whose seen lower end lies within
#: this of the cloth seen under it before the grasp still lies on the pile: its hang is not
#: seen whole, m.
HANG_LIFT_RESTING = 0.02


#: With ``StoreConfig.hang_centre`` the grasp frame moves at most this far sideways over the
#: basket to bring the seen cloth's centre over the release point, m: from the release point
#: (4 cm behind the basket's centre) the fingers stay 7 cm or more inside its walls.
HANG_CENTRE_REACH = 0.08


def centring_shift(
    cloth: np.ndarray, grasp: np.ndarray, *, reach: float = HANG_CENTRE_REACH
) -> np.ndarray:
    """The horizontal move of the grasp frame (world x, y, m, shape (2,)) that brings the
    centre of the held cloth seen (:func:`held_cloth`, (N, 3), m) under the grasp frame's
    place now (``grasp``, world, m, (2,) or (3,)), no longer than ``reach`` (m, > 0): a
    cloth hanging off the vertical is laid where its centre is, not where the fingers are
    (tuning pile 641: its centre 8 cm behind them in x through the whole lowering, the cloth
    over the wall on Baxter's side). Zero where nothing is seen or the move is under 1 cm.
    """
    check_number(reach, "reach", minimum=0.0, low_open=True)
    cloth = np.asarray(cloth, dtype=float)
    if cloth.ndim != 2 or cloth.shape[-1] != 3:
        raise ArgumentValueError(f"seen cloth must have shape (N, 3), got {cloth.shape}")
    if len(cloth) == 0:
        return np.zeros(2)
    shift = np.asarray(grasp, dtype=float)[:2] - cloth[:, :2].mean(axis=0)
    length = float(np.linalg.norm(shift))
    if length < 0.01:
        return np.zeros(2)
    return shift * min(1.0, reach / length)


def held_cloth(
    points: np.ndarray,
    grasp: np.ndarray,
    floor_z: float,
    *,
    radius: float = HANG_VIEW_RADIUS,
    fingers: float = HANG_VIEW_FINGERS,
) -> np.ndarray:
    """The seen points of the cloth hanging from the grasp frame, world, m, shape (N, 3).

    Parameters
    ----------
    points : np.ndarray, shape (H, W, 3)
        World points of the hang view's depth image, m (NaN where invalid).
    grasp : np.ndarray, shape (3,)
        World position of the grasp frame, m.
    floor_z : float
        Points at or under this world height are not the held cloth (the basket, its
        contents, the pile), m.
    radius : float
        Horizontal distance from the grasp frame within which a point is the held cloth, m.
    fingers : float
        Points less than this under the grasp frame are the fingers, m.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 3 or points.shape[-1] != 3:
        raise ArgumentValueError(f"points must have shape (H, W, 3), got {points.shape}")
    grasp = np.asarray(grasp, dtype=float)
    if grasp.shape != (3,):
        raise ArgumentValueError(f"grasp must have shape (3,), got {grasp.shape}")
    check_number(radius, "radius", minimum=0.0, low_open=True)
    check_number(fingers, "fingers", minimum=0.0)
    flat = points.reshape(-1, 3)
    flat = flat[np.isfinite(flat).all(axis=1)]
    near = np.linalg.norm(flat[:, :2] - grasp[:2], axis=1) <= radius
    below = (flat[:, 2] < grasp[2] - fingers) & (flat[:, 2] > floor_z)
    return flat[near & below]


def still(before: np.ndarray, after: np.ndarray, *, move: float = HANG_WAIT_MOVE) -> bool:
    """Whether the held cloth seen in two looks (:func:`held_cloth`, (N, 3) and (M, 3), m)
    kept still: its lowest point and its centre each moved less than ``move`` (m, > 0).
    Cloth seen in one look only has moved (it swung into or out of the view)."""
    check_number(move, "move", minimum=0.0, low_open=True)
    before, after = np.asarray(before, dtype=float), np.asarray(after, dtype=float)
    for seen in (before, after):
        if seen.ndim != 2 or seen.shape[-1] != 3:
            raise ArgumentValueError(f"seen cloth must have shape (N, 3), got {seen.shape}")
    if len(before) == 0 or len(after) == 0:
        return len(before) == len(after)
    low = abs(float(before[:, 2].min()) - float(after[:, 2].min()))
    centre = float(np.linalg.norm(before.mean(axis=0) - after.mean(axis=0)))
    return low < move and centre < move


def lift_carry_z(
    bottom: float | None,
    *,
    grasp_z: float,
    resting_z: float,
    rim_z: float,
    clearance: float,
    lowest_z: float,
    highest_z: float,
    resting: float = HANG_LIFT_RESTING,
) -> tuple[float, float | None]:
    """The carry height set by the cloth seen hanging over the pick right after the lift
    (``StoreConfig.hang_lift``), world z, m, and the hanging length seen (m; None where it
    is not seen whole).

    The seen lower end ``bottom`` (world z, m, :func:`hanging_bottom` over ``resting_z``, the
    pile seen around the grasp point before the grasp) gives the hang ``grasp_z - bottom``, and
    the carry keeps it ``clearance`` over the rim ``rim_z`` (as
    :func:`~graphcloth.pipeline.store_carry.carry_heights`), no lower than ``lowest_z`` (the
    straight lift's least rise) nor higher than ``highest_z``. Where nothing hangs clear of
    the pile (``bottom`` None) or its end lies within ``resting`` of ``resting_z``, the cloth
    still lies on the pile and hangs farther than seen: the carry goes to ``highest_z``.
    """
    check_number(clearance, "clearance", minimum=0.0)
    check_number(resting, "resting", minimum=0.0)
    if not lowest_z <= highest_z:
        raise ArgumentValueError(f"lowest_z {lowest_z} m lies over highest_z {highest_z} m")
    if bottom is None or bottom <= resting_z + resting:
        return float(highest_z), None
    if bottom > grasp_z:
        raise ArgumentValueError(
            f"the cloth's lower end at z {bottom} m lies over the grasp frame at {grasp_z} m"
        )
    hang = float(grasp_z - bottom)
    return float(min(max(rim_z + hang + clearance, lowest_z), highest_z)), hang


def hanging_bottom(
    points: np.ndarray,
    grasp: np.ndarray,
    floor_z: float,
    *,
    radius: float = HANG_VIEW_RADIUS,
    fingers: float = HANG_VIEW_FINGERS,
) -> float | None:
    """World height of the lowest seen point of the cloth hanging from the grasp frame, m.

    Parameters
    ----------
    points : np.ndarray, shape (H, W, 3)
        World points of the hang view's depth image, m (NaN where invalid).
    grasp : np.ndarray, shape (3,)
        World position of the grasp frame, m.
    floor_z : float
        Points at or under this world height are not the held cloth (the basket, its
        contents), m.
    radius : float
        Horizontal distance from the grasp frame within which a point is the held cloth, m.
    fingers : float
        Points less than this under the grasp frame are the fingers, m.

    Returns
    -------
    float or None
        The lowest such point's z, m; None where none is seen (nothing hangs, or it hangs
        lower than ``floor_z`` only).
    """
    held = held_cloth(points, grasp, floor_z, radius=radius, fingers=fingers)
    return float(held[:, 2].min()) if len(held) else None


def seen_release_z(
    bottom: float | None,
    *,
    grasp_z: float,
    contents_z: float,
    lowest_release: float,
    planned_z: float,
    gap: float = HANG_VIEW_GAP,
) -> tuple[float, float | None]:
    """Where the grasp frame opens once the hanging cloth was seen, world z, m, and the
    hanging length seen (m; None where nothing was seen).

    The cloth's seen lower end ``bottom`` (world z, m, :func:`hanging_bottom`) is lowered to
    ``gap`` over ``contents_z``, the grasp frame no lower than ``lowest_release`` over the
    contents nor higher than ``grasp_z`` (where it is now); where nothing was seen the planned
    release ``planned_z`` stays.
    """
    check_number(lowest_release, "lowest_release", minimum=0.0)
    check_number(gap, "gap", minimum=0.0)
    if bottom is None:
        return float(planned_z), None
    if bottom > grasp_z:
        raise ArgumentValueError(
            f"the cloth's lower end at z {bottom} m lies over the grasp frame at {grasp_z} m"
        )
    hang = float(grasp_z - bottom)
    release = max(contents_z + hang + gap, contents_z + lowest_release)
    return float(min(release, grasp_z)), hang
