"""Time parameterisation of a piecewise-linear joint path within velocity and acceleration limits.

Each straight segment gets a trapezoidal (or triangular) speed profile along the segment,
starting and ending at rest; the slowest joint sets the speed. The trajectory therefore passes
through every waypoint and stays exactly on the checked straight edges (a blended or spline
timing would leave them and void the collision checks). Each segment takes the shortest time
that this profile allows within the limits.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planners.motion.trajectory import JointTrajectory
from robots.checks import ArgumentValueError, as_float_array, check_number

#: The URDF gives velocity limits only; accelerations are bounded by reaching full speed in
#: this many seconds from rest (acceleration limit = velocity limit / this).
DEFAULT_TIME_TO_FULL_SPEED_S = 0.5


#: Consecutive waypoints closer than this in every joint (radians) are merged into one.
MERGE_DISTANCE = 1e-12


def default_acceleration_limit(velocity_limit: np.ndarray) -> np.ndarray:
    """Acceleration limits (rad/s^2) for velocity limits (rad/s): full speed in 0.5 s."""
    return np.asarray(velocity_limit, dtype=np.float64) / DEFAULT_TIME_TO_FULL_SPEED_S


def _check_limits(limit: np.ndarray, n: int, label: str) -> np.ndarray:
    limit = as_float_array(limit, label)
    if limit.shape != (n,):
        raise ArgumentValueError(f"{label} must have shape ({n},), got {limit.shape}")
    if not np.all(np.isfinite(limit)) or np.any(limit <= 0.0):
        raise ArgumentValueError(f"{label} must be positive and finite, got {limit}")
    return limit


@dataclass(frozen=True, eq=False)
class SegmentProfile:
    """Knots of a rest-to-rest profile along one straight segment (:func:`segment_profile`).

    Attributes
    ----------
    times : np.ndarray, shape (3,) or (4,)
        Knot times from 0, seconds (triangle: start, peak, end; trapezoid adds cruise end).
    fractions : np.ndarray
        Path fraction s in [0, 1] at each knot.
    speeds : np.ndarray
        ds/dt at each knot, 1/s.
    """

    times: np.ndarray
    fractions: np.ndarray
    speeds: np.ndarray


def segment_profile(
    displacement: np.ndarray, velocity_limit: np.ndarray, acceleration_limit: np.ndarray
) -> SegmentProfile:
    """Knots of the rest-to-rest trapezoidal profile along one straight segment.

    Parameters
    ----------
    displacement : np.ndarray, shape (n,)
        ``q_end - q_start``, radians (not all zero).
    velocity_limit, acceleration_limit : np.ndarray, shape (n,)
        rad/s and rad/s^2.

    Returns
    -------
    SegmentProfile
    """
    magnitude = np.abs(displacement)
    moving = magnitude > 0.0
    if not np.any(moving):
        raise ArgumentValueError("segment has zero length")
    # a joint that moves by a denormal amount gives an infinite ratio, which the minimum
    # passes over: the largest joint move exceeds MERGE_DISTANCE, so its ratio is finite
    with np.errstate(over="ignore"):
        speed_max = float(np.min(velocity_limit[moving] / magnitude[moving]))
        accel_max = float(np.min(acceleration_limit[moving] / magnitude[moving]))
    if speed_max**2 / accel_max >= 1.0:
        # The limit speed is never reached: accelerate over the first half, brake over the other.
        t_half = float(np.sqrt(1.0 / accel_max))
        return SegmentProfile(
            np.array([0.0, t_half, 2.0 * t_half]),
            np.array([0.0, 0.5, 1.0]),
            np.array([0.0, accel_max * t_half, 0.0]),
        )
    t_ramp = speed_max / accel_max
    s_ramp = 0.5 * speed_max * t_ramp
    t_cruise = (1.0 - 2.0 * s_ramp) / speed_max
    return SegmentProfile(
        np.array([0.0, t_ramp, t_ramp + t_cruise, 2.0 * t_ramp + t_cruise]),
        np.array([0.0, s_ramp, 1.0 - s_ramp, 1.0]),
        np.array([0.0, speed_max, speed_max, 0.0]),
    )


def time_parameterise(
    path: np.ndarray,
    joint_names: Sequence[str],
    velocity_limit: np.ndarray,
    acceleration_limit: np.ndarray,
) -> JointTrajectory:
    """Time a piecewise-linear joint path within velocity and acceleration limits.

    Parameters
    ----------
    path : np.ndarray, shape (K, n)
        Waypoints, radians; a waypoint within ``MERGE_DISTANCE`` of the previous one is dropped.
    joint_names : sequence of str, length n
    velocity_limit : np.ndarray, shape (n,)
        rad/s.
    acceleration_limit : np.ndarray, shape (n,)
        rad/s^2.

    Returns
    -------
    JointTrajectory
        Starts at time 0 and at rest, stops at rest at every waypoint; every knot velocity is
        within ``velocity_limit`` and every interval's constant acceleration within
        ``acceleration_limit``.
    """
    path = as_float_array(path, "path")
    names = tuple(joint_names)
    if path.ndim != 2 or path.shape[1] != len(names) or len(path) == 0:
        raise ArgumentValueError(f"path must have shape (K >= 1, {len(names)}), got {path.shape}")
    if not np.all(np.isfinite(path)):
        raise ArgumentValueError("path contains non-finite values")
    n = len(names)
    velocity_limit = _check_limits(velocity_limit, n, "velocity_limit")
    acceleration_limit = _check_limits(acceleration_limit, n, "acceleration_limit")
    times = [np.zeros(1)]
    positions = [path[:1]]
    velocities = [np.zeros((1, n))]
    now = 0.0
    start = path[0]
    for end in path[1:]:
        displacement = end - start
        if np.max(np.abs(displacement)) <= MERGE_DISTANCE:
            continue
        profile = segment_profile(displacement, velocity_limit, acceleration_limit)
        times.append(now + profile.times[1:])
        segment_positions = start + profile.fractions[1:, None] * displacement
        segment_positions[-1] = end
        positions.append(segment_positions)
        velocities.append(profile.speeds[1:, None] * displacement)
        now += float(profile.times[-1])
        start = end
    return JointTrajectory(
        names, np.concatenate(times), np.vstack(positions), np.vstack(velocities)
    )


#: Longest distance (radians, joint-space Euclidean) by which a path timed through its knots
#: (:func:`time_parameterise_through`) cuts a corner, by default: about 1 mm at Baxter's
#: gripper, half the planner's default 2 mm clearance.
DEFAULT_CORNER_DEVIATION = 1e-3

#: A corner blend uses at most this share of each segment beside it, so that at least half of
#: every segment is straight (where the path speed changes).
BLEND_SHARE = 0.25

#: Straight pieces shorter than this (radians) are merged into their neighbours.
MIN_PIECE = 1e-10


def merged_waypoints(path: np.ndarray) -> np.ndarray:
    """``path`` (K, n) without the waypoints within ``MERGE_DISTANCE`` of the one before."""
    path = as_float_array(path, "path")
    if path.ndim != 2 or len(path) == 0:
        raise ArgumentValueError(f"path must have shape (K >= 1, n), got {path.shape}")
    kept = [path[0]]
    for point in path[1:]:
        if np.max(np.abs(point - kept[-1])) > MERGE_DISTANCE:
            kept.append(point)
    return np.array(kept)


def _segment_caps(
    units: np.ndarray, limit: np.ndarray, extra: np.ndarray | None, label: str
) -> np.ndarray:
    """Largest path-parameter rate (speed or acceleration) per segment within joint limits."""
    with np.errstate(divide="ignore"):
        caps = np.min(np.where(units != 0.0, limit / np.abs(units), np.inf), axis=1)
    if extra is not None:
        extra = as_float_array(extra, label)
        if extra.shape != caps.shape:
            raise ArgumentValueError(f"{label} must have shape {caps.shape}, got {extra.shape}")
        if np.any(np.isnan(extra)) or np.any(extra <= 0.0):
            raise ArgumentValueError(f"{label} must be positive, got {extra}")
        caps = np.minimum(caps, extra)
    return caps


def _straight_pieces(
    start: float, end: float, length: float, acceleration: float, cruise: float
) -> list[tuple[float, float]]:
    """(distance, speed) at the knots after the start of a straight part: the fastest way
    from speed ``start`` to ``end`` over ``length`` within ``acceleration`` and ``cruise``
    (rise, cruise, fall; a triangle where the cruise speed is not reached)."""
    peak = float(np.sqrt(0.5 * (start**2 + end**2) + acceleration * length))
    peak = max(min(peak, cruise), start, end)
    rising = (peak**2 - start**2) / (2.0 * acceleration)
    falling = (peak**2 - end**2) / (2.0 * acceleration)
    knots = [(length, end)]
    # inner knots this close to their neighbours would make times that do not strictly
    # increase (a triangle's rise meets its fall at one point)
    gap = 1e-6 * length
    for distance in (length - falling, rising):
        if gap < distance < knots[0][0] - gap:
            knots.insert(0, (distance, peak))
    return knots


def time_parameterise_through(
    path: np.ndarray,
    joint_names: Sequence[str],
    velocity_limit: np.ndarray,
    acceleration_limit: np.ndarray,
    *,
    max_deviation: float = DEFAULT_CORNER_DEVIATION,
    segment_speed_limit: np.ndarray | None = None,
    segment_acceleration_limit: np.ndarray | None = None,
) -> JointTrajectory:
    """Time a piecewise-linear joint path through its waypoints, without stopping at each.

    The path is followed at a path speed (rate of joint-space arc length) that starts and
    ends at rest and changes only on straight parts, as fast as the limits allow (a forward
    and a backward pass over the waypoints, as in time-optimal path parameterisation). Each
    interior waypoint is passed at constant path speed along a parabolic blend from one
    segment's direction to the next's, which uses at most :data:`BLEND_SHARE` of either
    segment and cuts the corner by at most ``max_deviation``; the path speed at a corner is
    the highest at which the blend's acceleration stays within ``acceleration_limit``. A
    blend lies in the triangle of its corner and the two points where it leaves the
    segments, so it stays within ``max_deviation`` of the straight edges.

    Parameters
    ----------
    path : np.ndarray, shape (K, n)
        Waypoints, radians; a waypoint within ``MERGE_DISTANCE`` of the previous one is dropped.
    joint_names : sequence of str, length n
    velocity_limit : np.ndarray, shape (n,)
        rad/s.
    acceleration_limit : np.ndarray, shape (n,)
        rad/s^2.
    max_deviation : float
        Largest corner cut, radians (joint-space Euclidean distance, > 0).
    segment_speed_limit, segment_acceleration_limit : np.ndarray, shape (M,), optional
        Further limits on the path speed (rad/s) and its rate of change (rad/s^2) on each of
        the ``M`` segments left after merging, e.g. from a limit on the gripper's speed.

    Returns
    -------
    JointTrajectory
        Starts at time 0 at rest at ``path[0]`` and ends at rest at ``path[-1]``; every knot
        velocity is within ``velocity_limit`` and every interval's constant acceleration
        within ``acceleration_limit``.
    """
    path = as_float_array(path, "path")
    names = tuple(joint_names)
    if path.ndim != 2 or path.shape[1] != len(names) or len(path) == 0:
        raise ArgumentValueError(f"path must have shape (K >= 1, {len(names)}), got {path.shape}")
    if not np.all(np.isfinite(path)):
        raise ArgumentValueError("path contains non-finite values")
    n = len(names)
    velocity_limit = _check_limits(velocity_limit, n, "velocity_limit")
    acceleration_limit = _check_limits(acceleration_limit, n, "acceleration_limit")
    if not (np.isfinite(max_deviation) and max_deviation > 0.0):
        raise ArgumentValueError(f"max_deviation must be positive and finite, got {max_deviation}")
    points = merged_waypoints(path)
    if len(points) == 1:
        return JointTrajectory(names, np.zeros(1), points, np.zeros((1, n)))
    steps = np.diff(points, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    units = steps / lengths[:, None]
    speed_cap = _segment_caps(units, velocity_limit, segment_speed_limit, "segment_speed_limit")
    accel_cap = _segment_caps(
        units, acceleration_limit, segment_acceleration_limit, "segment_acceleration_limit"
    )
    m = len(lengths)
    # corner i joins segment i - 1 and segment i (i = 1 .. m - 1); none at the path's ends
    blend = np.zeros(m + 1)
    knot_cap = np.zeros(m + 1)
    for i in range(1, m):
        turn = units[i] - units[i - 1]
        cut = float(np.linalg.norm(turn))
        fastest = min(speed_cap[i - 1], speed_cap[i])
        # a blend of length b at path speed v accelerates each joint by v^2 |turn_j| / (2 b):
        # it is made as long as the fastest passage needs, within BLEND_SHARE of both
        # segments and the deviation (its midpoint lies b * |turn| / 4 from the corner)
        with np.errstate(divide="ignore"):
            bend = float(np.min(np.where(turn != 0.0, acceleration_limit / np.abs(turn), np.inf)))
            length = min(
                BLEND_SHARE * min(lengths[i - 1], lengths[i]),
                4.0 * max_deviation / cut if cut > 0.0 else np.inf,
                0.5 * fastest**2 / bend,
            )
        if length > MIN_PIECE:
            blend[i] = length
            knot_cap[i] = min(fastest, float(np.sqrt(2.0 * length * bend)))
        else:
            # (almost) straight on: no blend, the velocity turns by at most fastest * |turn|
            knot_cap[i] = fastest
    straight = lengths - blend[:-1] - blend[1:]
    speed = knot_cap.copy()
    for i in range(m):  # forward: reachable from the start
        speed[i + 1] = min(speed[i + 1], np.sqrt(speed[i] ** 2 + 2.0 * accel_cap[i] * straight[i]))
    for i in range(m - 1, -1, -1):  # backward: able to stop at the end
        speed[i] = min(speed[i], np.sqrt(speed[i + 1] ** 2 + 2.0 * accel_cap[i] * straight[i]))
    times, positions, velocities = [0.0], [points[0]], [np.zeros(n)]
    for i in range(m):
        origin = points[i] + blend[i] * units[i]
        covered, rate = 0.0, speed[i]
        for distance, next_rate in _straight_pieces(
            speed[i], speed[i + 1], straight[i], accel_cap[i], speed_cap[i]
        ):
            times.append(times[-1] + 2.0 * (distance - covered) / (rate + next_rate))
            positions.append(origin + distance * units[i])
            velocities.append(next_rate * units[i])
            covered, rate = distance, next_rate
        if i + 1 < m and blend[i + 1] > 0.0:
            # the blend about corner i + 1, at constant path speed
            times.append(times[-1] + 2.0 * blend[i + 1] / speed[i + 1])
            positions.append(points[i + 1] + blend[i + 1] * units[i + 1])
            velocities.append(speed[i + 1] * units[i + 1])
    positions[-1] = points[-1]
    return JointTrajectory(names, np.array(times), np.array(positions), np.array(velocities))


def slow_end_caps(
    tool: np.ndarray, ratio: np.ndarray, caps: np.ndarray | None, tool_end: tuple[float, float]
) -> np.ndarray:
    """Per-segment path-speed caps with a slower end, for :func:`time_parameterise_through`.

    Parameters
    ----------
    tool : np.ndarray, shape (M + 1, 3)
        The grasp frame at the path's waypoints, metres.
    ratio : np.ndarray, shape (M,)
        Joint-space length per metre of grasp-frame travel on each segment, rad/m.
    caps : np.ndarray, shape (M,), optional
        Path-speed caps already set, rad/s (default none).
    tool_end : (float, float)
        ``(length, speed)``: the segments that end within ``length`` metres (> 0) of the
        path's end, along ``tool``, are capped at a grasp-frame ``speed``, m/s (> 0).

    Returns
    -------
    np.ndarray, shape (M,)
        Path-speed caps, rad/s (inf where nothing caps a segment).
    """
    if len(tool_end) != 2:
        raise ArgumentValueError(f"tool_end must be (length, speed), got {tool_end!r}")
    length = check_number(tool_end[0], "tool_end length", minimum=0.0, low_open=True)
    speed = check_number(tool_end[1], "tool_end speed", minimum=0.0, low_open=True)
    steps = np.linalg.norm(np.diff(tool, axis=0), axis=1)
    # grasp-frame distance from each segment's end to the path's end
    remaining = np.cumsum(steps[::-1])[::-1] - steps
    capped = np.full(len(steps), np.inf) if caps is None else np.array(caps, dtype=float)
    slow = remaining < length
    capped[slow] = np.minimum(capped[slow], speed * ratio[slow])
    return capped
