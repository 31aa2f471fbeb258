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
from robots.checks import ArgumentValueError, as_float_array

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
