"""Where a step's carry may end and which of them the arm reaches: release points (the
over-fold beyond the place, the place, short of it), the carry cut to a reach, the first
reachable pick and place."""

from __future__ import annotations

import dataclasses

import numpy as np

from graphcloth.pipeline.config import StepOptions
from graphcloth.pipeline.perception import Observation, surface_point
from planners.motion import Carry, MotionPlanner, MotionPlanningError, PickAndPlace, pick_and_place

__all__ = [
    "first_reachable",
    "horizontal_direction",
    "on_garment",
    "releases_to_try",
    "within_reach",
]


def first_reachable(
    planner: MotionPlanner,
    pick: np.ndarray,
    releases: list[np.ndarray],
    *,
    start: np.ndarray,
    options: StepOptions,
    seed: int,
) -> tuple[PickAndPlace, np.ndarray, Carry]:
    """The pick and place from ``pick`` to the first of ``releases`` the arm can reach, that
    release and its carry.

    Each release is tried with ``options.carry``, then, where that slides back, without the
    slide (whose arc ends beyond the release: at the edge of the reach, the trousers' waist,
    it is the slide the arm cannot make); each from the arm's IK branch where it stands, then
    from the ready pose's (a carry that ran the elbow into Baxter's head from one branch
    clears it from the other). Raises the last one's
    :class:`~planners.motion.MotionPlanningError` if none is reachable.
    """
    carries = [options.carry]
    if options.carry.slide_back > 0.0:
        carries.append(dataclasses.replace(options.carry, slide_back=0.0))
    attempts = [
        (release, carry, ik) for release in releases for carry in carries
        for ik in (None, planner.robot.neutral())
    ]  # fmt: skip
    for release, carry, ik in attempts[:-1]:
        try:
            motion = _pick_and_place(planner, pick, release, start, options, carry, seed, ik)
            return motion, release, carry
        except MotionPlanningError:
            continue
    release, carry, ik = attempts[-1]
    return _pick_and_place(planner, pick, release, start, options, carry, seed, ik), release, carry


def _pick_and_place(
    planner: MotionPlanner,
    pick: np.ndarray,
    release: np.ndarray,
    start: np.ndarray,
    options: StepOptions,
    carry: Carry,
    seed: int,
    ik_start: np.ndarray | None,
) -> PickAndPlace:
    return pick_and_place(
        planner, pick, release, start=start, carry=carry, timeout_s=options.timeout_s,
        rng=seed, timing=options.timing, ik_start=ik_start,
    )  # fmt: skip


def releases_to_try(
    observation: Observation, pick: np.ndarray, place: np.ndarray, options: StepOptions
) -> list[np.ndarray]:
    """Release points (3,) to try in order for a carry from ``pick`` to ``place``, metres.

    First ``options.overfold`` beyond the place, away from the pick, where the overhead view
    sees the garment there (beyond its edge the held part, let go over the table, slides off
    the layers under it: trousers' hems placed on the waistband slid 7 cm on); then the place
    itself (an over-folded release can lie beyond the arm's reach); then the
    ``options.short_releases_m`` short of it (a target at the edge of the reach).
    """
    direction = horizontal_direction(pick, place)
    releases = [place]
    overfolded = place + options.overfold * direction
    if options.overfold > 0.0 and on_garment(observation, overfolded):
        releases.insert(0, overfolded)
    return releases + [place - short * direction for short in options.short_releases_m]


def on_garment(observation: Observation, point: np.ndarray) -> bool:
    """Whether the overhead view sees the garment at the world ``point`` (3,) (False outside
    the image)."""
    u, v, _ = observation.camera.world_to_pixel(np.asarray(point, dtype=float))
    col, row = int(round(float(u))), int(round(float(v)))
    height, width = observation.mask.shape
    return bool(0 <= row < height and 0 <= col < width and observation.mask[row, col])


def horizontal_direction(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Unit vector (3,) from ``start`` towards ``end`` in the horizontal plane (0 if above)."""
    offset = np.array([end[0] - start[0], end[1] - start[1], 0.0])
    length = float(np.linalg.norm(offset))
    return offset / length if length > 0.0 else offset


def within_reach(
    observation: Observation, pick: np.ndarray, place: np.ndarray, max_carry: float
) -> np.ndarray:
    """``place``, or the surface point ``max_carry`` metres from ``pick`` on the way to it."""
    offset = place[:2] - pick[:2]
    distance = float(np.hypot(*offset))
    if distance <= max_carry:
        return place
    xy = pick[:2] + offset * (max_carry / distance)
    u, v, _ = observation.camera.world_to_pixel(np.array([xy[0], xy[1], place[2]]))
    return surface_point(observation, (u, v))
