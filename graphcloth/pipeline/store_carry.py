"""How a storage grasp carries its cloth: high enough that what hangs clears the basket's wall,
lowered into the basket until what hangs meets its contents, then let go of.

An item held at one point hangs below it about as far as its cloth reaches from that point.
Carried at a fixed 25 cm over the pick and let go of 6 cm over the rim, the hanging part of a
top or a towel (20-35 cm) dragged over the basket's inner wall on the way in and stayed over
it (every failed held-out pile of 542-553 ended so, 40-77 % of an item inside). Here the
overhead depth image gives the reach (:func:`hanging_length`, the farthest seen point of the
grasped item's area from the grasp point), the carry holds the grasp point that far plus a
clearance above the rim, and the release lowers it until that length reaches the contents
seen under the release point (:func:`contents_top`), as a person lowers a held garment into
a basket.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from graphcloth.pipeline.store_hang import HANG_VIEW_RADIUS
from planners.motion import (
    Carry,
    GripperEvent,
    JointTrajectory,
    MotionPlanningError,
    PickAndPlace,
    concatenate,
)
from robots.checks import ArgumentValueError, check_number, check_vector
from robots.geometry import UP

__all__ = [
    "RELEASE_RADIUS",
    "CarryHeights",
    "carry_from_lift",
    "carry_heights",
    "carry_lifts",
    "contents_top",
    "hanging_length",
    "held_lowest",
    "lift_end_time",
    "pile_top",
    "release_motion",
    "scene_heights",
    "store_pick_place",
    "top_down",
]

#: The contents' top under a release is the highest cloth seen within this distance of the
#: release point, m: the hanging cloth lands about there (it swings a few centimetres).
RELEASE_RADIUS = 0.08


def hanging_length(world: np.ndarray, item: np.ndarray, point: np.ndarray) -> float:
    """How far the item grasped at ``point`` can hang below it, m: the largest horizontal
    distance from the grasp point to a seen point of its area (a cloth held at one point hangs
    at most as far as it reaches; folded cloth reaches farther than it is seen, hence the
    carry's clearance).

    Parameters
    ----------
    world : np.ndarray, shape (H, W, 3)
        World points of the overhead depth image, m (NaN where invalid).
    item : np.ndarray of bool, shape (H, W)
        The grasped item's segmented area.
    point : np.ndarray, shape (3,)
        World grasp point, m.
    """
    item = np.asarray(item, dtype=bool)
    if item.shape != world.shape[:2]:
        raise ArgumentValueError(f"item must have shape {world.shape[:2]}, got {item.shape}")
    seen = world[item][:, :2]
    seen = seen[np.isfinite(seen).all(axis=1)]
    if len(seen) == 0:
        return 0.0
    return float(np.linalg.norm(seen - np.asarray(point, dtype=float)[:2], axis=1).max())


def contents_top(
    world: np.ndarray, low: np.ndarray, high: np.ndarray, xy: np.ndarray, radius: float
) -> float:
    """Highest seen point inside the box ``(low, high)`` (a basket's interior) within
    ``radius`` (m) of ``xy`` horizontally, world z, m; the box's floor where nothing is seen
    above it there."""
    x, y, z = world[..., 0], world[..., 1], world[..., 2]
    with np.errstate(invalid="ignore"):
        near = (x - xy[0]) ** 2 + (y - xy[1]) ** 2 <= radius**2
        near &= (x >= low[0]) & (x <= high[0]) & (y >= low[1]) & (y <= high[1])
        near &= np.isfinite(z) & (z >= low[2]) & (z <= high[2])
    return float(z[near].max()) if near.any() else float(low[2])


@dataclass(frozen=True)
class CarryHeights:
    """World heights of the grasp frame on one storage carry, m.

    Attributes
    ----------
    hang : float
        Estimated hanging length of the held cloth (:func:`hanging_length`), m.
    carry_z : float
        The grasp frame's height over the transit.
    release_z : float
        The grasp frame's height where the gripper opens.
    lift_z : float or None
        Where the straight lift off the pick ends, the rest of the rise to ``carry_z`` left to
        the transit (:func:`carry_lifts`); None: the lift rises straight to ``carry_z``.
    touch_z : float or None
        Where a sweeping release's lowering stops going straight down and goes on down to
        ``release_z`` along the sweep (:func:`store_pick_place`), laying the hanging cloth
        along it; None: straight down to ``release_z``.
    contents_z : float or None
        The contents' top seen under the release point (:func:`contents_top`), world z, m.
    seen_hang : float or None
        With ``StoreConfig.hang_view``: the hanging length seen over the basket
        (:func:`~graphcloth.pipeline.store_hang.seen_release_z`), m; ``release_z`` is then
        the one it set. None: not looked at (or nothing seen).
    lift_hang : float or None
        With ``StoreConfig.hang_lift``: the hanging length seen over the pick right after
        the lift (:func:`~graphcloth.pipeline.store_hang.lift_carry_z`), m; ``carry_z`` is
        then the one it set. None: not looked at, or the cloth still lay on the pile.
    centre_shift : (float, float) or None
        With ``StoreConfig.hang_centre``: the level move over the basket before the lowering
        (:func:`~graphcloth.pipeline.store_hang.centring_shift`), world x, y, m.
    pile_z : float or None
        With ``StoreConfig.hang_lift``: the highest cloth seen on the table within
        :data:`~graphcloth.pipeline.store_hang.HANG_VIEW_RADIUS` of the pick before the
        grasp (:func:`pile_top`), world z, m: over the pick the held cloth is what hangs
        above it.
    """

    hang: float
    carry_z: float
    release_z: float
    lift_z: float | None = None
    touch_z: float | None = None
    contents_z: float | None = None
    seen_hang: float | None = None
    lift_hang: float | None = None
    pile_z: float | None = None
    centre_shift: tuple[float, float] | None = None

    def to_json(self) -> dict[str, float | list[float]]:
        keys = (
            "hang", "carry_z", "release_z", "lift_z", "touch_z", "contents_z", "seen_hang",
            "lift_hang", "pile_z",
        )  # fmt: skip
        out: dict = {
            k: round(float(getattr(self, k)), 4) for k in keys if getattr(self, k) is not None
        }
        if self.centre_shift is not None:
            out["centre_shift"] = [round(float(c), 4) for c in self.centre_shift]
        return out


def carry_heights(
    hang: float,
    *,
    pick_z: float,
    rim_z: float,
    contents_z: float,
    lift_height: float,
    clearance: float,
    lowest_release: float,
    highest_z: float,
    sweep: bool = False,
) -> CarryHeights:
    """The carry's heights for an item hanging ``hang`` (m) below the grasp frame.

    The transit at ``rim_z + hang + clearance``, at least ``lift_height`` over ``pick_z`` and
    at most ``highest_z`` (the arms' top-down reach); the release where the hanging length
    meets ``contents_z`` (the contents' top under the release point), no lower than
    ``lowest_release`` above it (the fingers stay clear of the contents), and at least 5 cm
    under the transit (the lowering is the move that slows the cloth down). World z, m.
    ``sweep``: the lowering goes straight
    down to where the hanging length meets the contents (``touch_z``) and on, moving sideways,
    to ``lowest_release`` over them (``release_z``): the cloth is laid along the way rather
    than heaped under the fingers.
    """
    check_number(hang, "hang", minimum=0.0)
    check_number(clearance, "clearance", minimum=0.0)
    check_number(lowest_release, "lowest_release", minimum=0.0)
    check_number(lift_height, "lift_height", minimum=0.0, low_open=True)
    carry_z = min(max(rim_z + hang + clearance, pick_z + lift_height), highest_z)
    touch_z = min(contents_z + max(hang, lowest_release), carry_z - 0.05)
    if sweep:
        laid = min(contents_z + lowest_release, carry_z - 0.05)
        return CarryHeights(float(hang), float(carry_z), float(laid), touch_z=float(touch_z))
    return CarryHeights(float(hang), float(carry_z), float(touch_z))


def carry_lifts(
    heights: CarryHeights | None, *, pick_z: float, lift_height: float
) -> list[CarryHeights | None]:
    """The carries a grasp tries in turn: ``heights`` with its straight lift to the carry
    height, then the same carry with the straight lift ending ``lift_height`` (m, > 0) over
    ``pick_z`` (world z, m) and the OMPL transit rising the rest of the way (where that lift
    is shorter). ``[None]`` (the fixed carry) where ``heights`` is None.

    A straight lift of 0.44-0.54 m (piles 10 cm high, items reaching 27-37 cm) found no
    motion in 10 of 31 held-out attempts (554-557): from the free-yaw IK solution the elbow
    meets the head 11-34 cm up, with the gripper turned 0 or 90 degrees IK leaves the line
    0.37-0.48 m up, beyond the fixed carry's 0.25 m; the transit, planned in joint space,
    goes round the head.
    """
    check_number(lift_height, "lift_height", minimum=0.0, low_open=True)
    if heights is None:
        return [None]
    lift_z = float(pick_z) + lift_height
    if lift_z >= heights.carry_z:
        return [heights]
    return [heights, replace(heights, lift_z=lift_z)]


def pile_top(world: np.ndarray, point: np.ndarray, radius: float, boxes: Iterable) -> float:
    """World height of the pile under and around a grasp, seen before the grasp, m.

    Parameters
    ----------
    world : np.ndarray, shape (H, W, 3)
        World points of the overhead view before the grasp, m (NaN where invalid).
    point : np.ndarray, shape (3,)
        The grasp point, world, m.
    radius : float
        Horizontal distance from ``point`` within which a seen point is the pile, m (> 0).
    boxes : iterable of (np.ndarray, np.ndarray)
        The baskets' footprints as (low, high) world corners, m: points inside them are not
        the pile.

    Returns
    -------
    float
        The highest such point's z, and at least the grasp point's z (the grasp point's z
        where nothing is seen there), m.
    """
    check_number(radius, "radius", minimum=0.0, low_open=True)
    x, y, z = world[..., 0], world[..., 1], world[..., 2]
    with np.errstate(invalid="ignore"):
        near = (x - point[0]) ** 2 + (y - point[1]) ** 2 <= radius**2
        near &= np.isfinite(z)
        for low, high in boxes:
            near &= ~((x >= low[0]) & (x <= high[0]) & (y >= low[1]) & (y <= high[1]))
    return float(max(z[near].max(), point[2])) if near.any() else float(point[2])


def scene_heights(
    scene, world: np.ndarray, item: np.ndarray, point: np.ndarray
) -> dict[str, CarryHeights]:
    """Per arm, the carry heights of a grasp at world ``point`` (m) on ``item`` (its area,
    (H, W) bool, in the overhead view of world points ``world`` (H, W, 3)): the hanging
    length seen, the rim, the contents seen under that arm's release point, and the
    :class:`~graphcloth.pipeline.store_config.StoreConfig`'s lift, clearances and highest
    carry of ``scene`` (a :class:`~graphcloth.pipeline.store_scene.StoreScene`)."""
    config = scene.config
    point = np.asarray(point, dtype=float)
    hang = hanging_length(world, item, point)
    heights = {}
    for arm, (low, high) in scene.baskets.items():
        contents = contents_top(world, low, high, scene.release_xy(arm), RELEASE_RADIUS)
        heights[arm] = carry_heights(
            hang, pick_z=float(point[2]), rim_z=scene.rim_z, contents_z=contents,
            lift_height=config.lift_height, clearance=config.carry_clearance,
            lowest_release=config.release_clearance,
            highest_z=scene.table_top_z + config.highest_carry,
            sweep=bool(np.any(config.release_sweep)),
        )  # fmt: skip
        heights[arm] = replace(heights[arm], contents_z=float(contents))
    if config.hang_lift:
        pile = pile_top(world, point, HANG_VIEW_RADIUS, scene.baskets.values())
        heights = {arm: replace(h, pile_z=pile) for arm, h in heights.items()}
    return heights


def held_lowest(pile, arm: str) -> float | None:
    """World height (m) of the lowest vertex of the items the arm holds, None where it holds
    none: what a grasp's record keeps of how far its cloth hung (the simulation's truth, not
    used to move)."""
    lowest = [
        float(v[:, 2].min())
        for v, cloth in zip(pile.vertices(), pile.clothes, strict=True)
        if cloth.grasped(arm)
    ]
    return min(lowest) if lowest else None


def store_pick_place(
    planner,
    pick_pose: np.ndarray,
    release: np.ndarray,
    heights: CarryHeights,
    *,
    start: np.ndarray,
    carry: Carry,
    approach_height: float = 0.1,
    timeout_s: float = 2.0,
    rng: int = 1,
    sweep: np.ndarray | None = None,
    hold: bool = False,
) -> PickAndPlace:
    """Down onto the pick, close, straight up to ``heights.carry_z`` (or to ``heights.lift_z``,
    then an OMPL transit to over the pick at ``heights.carry_z``), OMPL transit to over
    ``release`` (x, y) at ``heights.carry_z``, straight down to ``heights.release_z``, open,
    straight up ``approach_height``. With ``sweep``, the transit ends over ``release - sweep``
    and the lowering goes straight down to ``heights.touch_z``, then along a line to
    ``release`` at ``heights.release_z``. With ``hold``, the trajectory ends over the release
    at ``heights.carry_z``, the cloth still held (its lowering, planned all the same, is left
    to :func:`release_motion`).

    The Cartesian moves pass through their 1 cm waypoints (the held cloth's grasp point within
    ``carry.speed`` and ``carry.acceleration``); the transits stop at their vertices, as in
    :func:`planners.motion.pick_and_place` with ``timing="through"``.

    Parameters
    ----------
    planner : planners.motion.MotionPlanner
    pick_pose : np.ndarray, shape (4, 4) or (3,)
        The grasp frame at the grasp (a position is reached top-down, yaw free), m.
    release : np.ndarray, shape (2,) or (3,)
        World (x, y) of the release, m (a z is ignored: ``heights`` gives it).
    heights : CarryHeights
    start : np.ndarray, shape (7,)
        The arm's configuration, rad.
    carry : Carry
        Its speed and acceleration bound the held moves.
    approach_height : float
        Straight descent onto the pick and retreat after the release, m (> 0).
    timeout_s : float
        Time limit of each OMPL transit, s.
    rng : int
        Seeds IK and OMPL (the pick's transit ``rng``, the carry's ``rng + 1``, the rise's
        ``rng + 2``).
    sweep : np.ndarray, shape (2,), optional
        World (x, y) the grasp frame moves on its way down from ``heights.touch_z`` to the
        release, m (needs ``heights.touch_z``); None: straight down.
    hold : bool
        Stop over the release with the cloth held (no ``open`` event; ``place_q`` is the
        configuration there); not with ``sweep``.

    Raises
    ------
    planners.motion.MotionPlanningError
        As :func:`planners.motion.pick_and_place`.
    """
    check_number(approach_height, "approach_height", minimum=0.0, low_open=True)
    pick_pose = np.asarray(pick_pose, dtype=float)
    pick = pick_pose if pick_pose.shape == (3,) else pick_pose[:3, 3]
    lift_z = heights.carry_z if heights.lift_z is None else heights.lift_z
    if not pick[2] <= lift_z <= heights.carry_z or heights.release_z > heights.carry_z:
        raise ArgumentValueError(
            f"carry heights {heights.to_json()} must lie over the pick at z {pick[2]:.3f} m "
            "with the lift's end and the release under the carry"
        )
    shift = np.zeros(2) if sweep is None else check_vector(sweep, "sweep", length=2)
    if sweep is not None and heights.touch_z is None:
        raise ArgumentValueError("a sweeping release needs carry heights with a touch_z")
    if sweep is not None and hold:
        raise ArgumentValueError("a held carry ends over the release; it cannot sweep")
    above = pick_pose.copy()
    if above.shape == (3,):
        above[2] += approach_height
    else:
        above[2, 3] += approach_height
    start = planner.check_start(start)
    pre_pick = planner.solve_ik(above, q0=start, rng=rng)
    descend = planner.cartesian_path(pre_pick, -approach_height * UP)
    lift = planner.cartesian_path(descend[-1], (lift_z - pick[2]) * UP)
    risen = lift[-1]
    if lift_z < heights.carry_z:
        # the rest of the rise over the pick, to another IK solution (the lift's own runs the
        # elbow into the head or out of reach): away from the walls, so that the transit
        # crosses them at the carry height as the straight lift's does
        risen = planner.solve_ik(np.array([*pick[:2], heights.carry_z]), q0=lift[-1], rng=rng)
    over = np.array([release[0] - shift[0], release[1] - shift[1], heights.carry_z])
    pre_place = planner.solve_ik(over, q0=risen, rng=rng)
    if sweep is None:
        lower = planner.cartesian_path(pre_place, (heights.release_z - heights.carry_z) * UP)
    else:
        down = planner.cartesian_path(pre_place, (heights.touch_z - heights.carry_z) * UP)
        along = [*shift, heights.release_z - heights.touch_z]
        lower = np.concatenate([down, planner.cartesian_path(down[-1], along)[1:]])
    retreat = planner.cartesian_path(lower[-1], approach_height * UP)
    to_pick = planner.plan(start, pre_pick, timeout_s=timeout_s, rng=rng)
    transits = [to_pick]
    if lift_z < heights.carry_z:
        transits.append(planner.plan(lift[-1], risen, timeout_s=timeout_s, rng=rng + 2))
    transits.append(planner.plan(risen, pre_place, timeout_s=timeout_s, rng=rng + 1))

    def held(path: np.ndarray) -> JointTrajectory:
        return planner.time_path(
            path, through=True, tool_speed=carry.speed, tool_acceleration=carry.acceleration
        )

    parts = [
        to_pick.trajectory,
        planner.time_path(descend, through=True),
        held(lift),
        *(transit.trajectory for transit in transits[1:]),
    ]
    if hold:
        close = GripperEvent(float(parts[0].duration + parts[1].duration), planner.arm, "close")
        trajectory = replace(concatenate(parts), gripper_events=(close,))
        return PickAndPlace(trajectory, tuple(transits), descend[-1], np.array(pre_place))
    parts += [held(lower), planner.time_path(retreat, through=True)]
    # the fingers close where the descent ends and open where the lowering ends
    ends = np.cumsum([part.duration for part in parts])
    events = (
        GripperEvent(float(ends[1]), planner.arm, "close"),
        GripperEvent(float(ends[-2]), planner.arm, "open"),
    )
    trajectory = replace(concatenate(parts), gripper_events=events)
    return PickAndPlace(trajectory, tuple(transits), descend[-1], np.array(lower[-1], dtype=float))


def lift_end_time(trajectory: JointTrajectory) -> float:
    """When the straight lift of a held carry (:func:`store_pick_place` with ``hold``) ends,
    s: the first knot after the ``close`` event where the arm is at rest (each part of the
    carry is timed from rest to rest, and the lift is the part after the close).

    Raises
    ------
    ArgumentValueError
        The trajectory has no ``close`` event, or no rest after it short of its end.
    """
    close = [e.time for e in trajectory.gripper_events if e.action == "close"]
    if not close:
        raise ArgumentValueError("the trajectory has no close event")
    after = trajectory.times > close[0] + 1e-9
    resting = np.flatnonzero(after & np.all(trajectory.velocities == 0.0, axis=1))
    if len(resting) == 0 or trajectory.times[resting[0]] >= trajectory.times[-1]:
        raise ArgumentValueError("the trajectory does not come to rest after its close event")
    return float(trajectory.times[resting[0]])


def carry_from_lift(
    planner,
    lift_q: np.ndarray,
    release: np.ndarray,
    heights: CarryHeights,
    *,
    carry: Carry,
    timeout_s: float = 2.0,
    rng: int = 1,
) -> tuple[JointTrajectory, np.ndarray]:
    """The rest of a held carry from where its straight lift ended (``lift_q``, rad, shape
    (7,)), at the carry height ``heights.carry_z`` set there (:func:`store_hang.lift_carry_z`
    with ``StoreConfig.hang_lift``): straight up or down over the pick to ``carry_z`` (an OMPL
    transit to an IK solution there where the line finds none), an OMPL transit to over
    ``release`` (x, y, m) at ``carry_z``, stopping there with the cloth held. The lowering to
    ``heights.release_z`` is planned too (a grasp's motion is only run where all of it
    exists), left to :func:`release_motion`. Seeds as :func:`store_pick_place`'s (``rng``:
    IK and the carry's transit ``rng + 1``, the rise's ``rng + 2``).

    Returns
    -------
    trajectory : JointTrajectory
        From ``lift_q`` to over the release, no gripper event.
    place_q : np.ndarray, shape (7,)
        The configuration over the release, rad.

    Raises
    ------
    planners.motion.MotionPlanningError
        Where a line finds no IK solution or a transit no motion.
    """
    if heights.release_z > heights.carry_z or heights.touch_z is not None:
        raise ArgumentValueError(
            f"carry heights {heights.to_json()} must lower straight to a release under the carry"
        )
    lift_q = planner.check_start(lift_q)
    here = planner.robot.forward_kinematics(lift_q)[:3, 3]
    parts = []
    risen = lift_q
    if abs(heights.carry_z - here[2]) > 1e-3:
        try:
            line = planner.cartesian_path(lift_q, (heights.carry_z - here[2]) * UP)
            speed, acceleration = carry.speed, carry.acceleration
            parts.append(
                planner.time_path(
                    line, through=True, tool_speed=speed, tool_acceleration=acceleration
                )
            )
            risen = line[-1]
        except MotionPlanningError:
            risen = planner.solve_ik(np.array([*here[:2], heights.carry_z]), q0=lift_q, rng=rng)
            parts.append(planner.plan(lift_q, risen, timeout_s=timeout_s, rng=rng + 2).trajectory)
    over = np.array([release[0], release[1], heights.carry_z])
    pre_place = planner.solve_ik(over, q0=risen, rng=rng)
    planner.cartesian_path(pre_place, (heights.release_z - heights.carry_z) * UP)
    parts.append(planner.plan(risen, pre_place, timeout_s=timeout_s, rng=rng + 1).trajectory)
    return concatenate(parts), np.array(pre_place, dtype=float)


def release_motion(
    planner, start: np.ndarray, drop: float, carry: Carry, *, approach_height: float = 0.1,
    shift: np.ndarray | None = None,
) -> JointTrajectory:  # fmt: skip
    """From ``start`` (the arm's configuration, rad, shape (7,)), straight down ``drop`` (m,
    >= 0) with the held cloth, open, straight up ``approach_height`` (m, > 0): the release of
    a carry that stopped over the basket (:func:`store_pick_place` with ``hold``), timed as
    its lowering would have been (``carry``'s speed and acceleration through the 1 cm
    waypoints). ``shift`` (world x, y, m): first a level line that far, timed the same way
    (``StoreConfig.hang_centre``).

    Raises
    ------
    planners.motion.MotionPlanningError
        Where the straight lines find no IK solution.
    """
    check_number(drop, "drop", minimum=0.0)
    check_number(approach_height, "approach_height", minimum=0.0, low_open=True)
    start = planner.check_start(start)
    held = []
    if shift is not None and np.any(check_vector(shift, "shift", length=2)):
        held.append(planner.cartesian_path(start, [*shift, 0.0]))
        start = held[-1][-1]
    lower = planner.cartesian_path(start, -drop * UP) if drop > 0.0 else start[None, :]
    if len(lower) > 1:
        held.append(lower)
    retreat = planner.cartesian_path(lower[-1], approach_height * UP)
    parts = [
        planner.time_path(
            path, through=True, tool_speed=carry.speed, tool_acceleration=carry.acceleration
        )
        for path in held
    ]
    opened = sum(part.duration for part in parts)
    parts.append(planner.time_path(retreat, through=True))
    event = GripperEvent(float(opened), planner.arm, "open")
    return replace(concatenate(parts), gripper_events=(event,))


def top_down(position: np.ndarray, yaw: float | None) -> np.ndarray:
    """The grasp target: a position reached pointing down with the yaw IK finds (``yaw``
    None), or the pose (4, 4) pointing down with the fingers closing along world
    ``(sin yaw, -cos yaw, 0)``."""
    if yaw is None:
        return position
    c, s = np.cos(yaw), np.sin(yaw)
    pose = np.eye(4)
    pose[:3, :3] = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])
    pose[:3, 3] = position
    return pose
