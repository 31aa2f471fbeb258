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
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError, check_number

__all__ = [
    "HANG_VIEW_DISTANCE",
    "HANG_VIEW_FINGERS",
    "HANG_VIEW_FLOOR",
    "HANG_VIEW_GAP",
    "HANG_VIEW_RADIUS",
    "hanging_bottom",
    "seen_release_z",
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
    held = flat[near & below]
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
