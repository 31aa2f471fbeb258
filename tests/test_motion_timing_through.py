"""Timing a path through its waypoints (planners.motion.time_parameterisation)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.motion.time_parameterisation import (
    merged_waypoints,
    time_parameterise,
    time_parameterise_through,
)

NAMES = ("a", "b", "c")
VELOCITY = np.array([1.5, 1.5, 4.0])
ACCELERATION = np.array([3.0, 2.0, 8.0])


def _distance_to_polyline(points: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance of each point (M, n) to the polyline ``path`` (K, n)."""
    best = np.full(len(points), np.inf)
    for start, end in zip(path[:-1], path[1:], strict=True):
        along = end - start
        u = np.clip((points - start) @ along / (along @ along), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - start - u[:, None] * along, axis=1))
    return best


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=3, max_size=3),
        min_size=2,
        max_size=12,
    ),
    st.floats(1e-4, 0.1),
)
def test_through_timing_keeps_limits_and_stays_near_the_path(waypoints, deviation):
    path = np.array(waypoints)
    trajectory = time_parameterise_through(
        path, NAMES, VELOCITY, ACCELERATION, max_deviation=deviation
    )
    assert np.all(np.abs(trajectory.velocities) <= VELOCITY * (1 + 1e-9))
    kept = merged_waypoints(path)
    np.testing.assert_array_equal(trajectory.positions[0], kept[0])
    np.testing.assert_array_equal(trajectory.positions[-1], kept[-1])
    assert not trajectory.velocities[0].any() and not trajectory.velocities[-1].any()
    if len(kept) == 1:
        return
    assert np.all(np.abs(trajectory.accelerations()) <= ACCELERATION * (1 + 1e-9))
    samples, _ = trajectory.sample(np.linspace(0.0, trajectory.times[-1], 301))
    assert _distance_to_polyline(samples, kept).max() <= deviation * (1 + 1e-9) + 1e-12
    # never slower than stopping at every waypoint
    stopped = time_parameterise(path, NAMES, VELOCITY, ACCELERATION)
    assert trajectory.duration <= stopped.duration * (1 + 1e-9)


def test_one_segment_is_the_rest_to_rest_profile():
    path = np.array([[0.0, 0, 0], [0.5, 0.2, -0.1]])
    through = time_parameterise_through(path, NAMES, VELOCITY, ACCELERATION)
    stopped = time_parameterise(path, NAMES, VELOCITY, ACCELERATION)
    assert through.duration == pytest.approx(stopped.duration, rel=1e-12)


def test_collinear_waypoints_are_passed_at_speed():
    line = np.linspace([0.0, 0.0, 0.0], [1.0, 0.5, 0.0], 51)
    through = time_parameterise_through(line, NAMES, VELOCITY, ACCELERATION)
    one = time_parameterise_through(line[[0, -1]], NAMES, VELOCITY, ACCELERATION)
    stopped = time_parameterise(line, NAMES, VELOCITY, ACCELERATION)
    assert through.duration == pytest.approx(one.duration, rel=1e-9)
    assert stopped.duration > 4.0 * through.duration
    # no knot in between is at rest
    assert np.all(np.abs(through.velocities[1:-1]).max(axis=1) > 0.0)


def test_a_dense_arc_is_not_stopped_at_its_knots():
    angle = np.linspace(0.0, np.pi, 80)
    arc = np.column_stack([np.cos(angle), np.sin(angle), 0.2 * angle]) * 0.5
    through = time_parameterise_through(arc, NAMES, VELOCITY, ACCELERATION)
    stopped = time_parameterise(arc, NAMES, VELOCITY, ACCELERATION)
    assert stopped.duration > 3.0 * through.duration
    speeds = np.linalg.norm(through.velocities, axis=1)
    assert np.count_nonzero(speeds == 0.0) == 2  # at rest only at the ends


def test_a_reversal_stops_on_the_path():
    path = np.array([[0.0, 0, 0], [0.3, 0, 0], [0.1, 0, 0]])
    trajectory = time_parameterise_through(path, NAMES, VELOCITY, ACCELERATION)
    samples, _ = trajectory.sample(np.linspace(0.0, trajectory.duration, 200))
    assert samples[:, 0].max() <= 0.3 + 1e-12
    assert np.abs(samples[:, 1:]).max() == 0.0


def test_segment_speed_limits_bound_the_path_speed():
    line = np.linspace([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 11)
    caps = np.full(10, 0.2)
    caps[5:] = 0.1
    trajectory = time_parameterise_through(
        line, NAMES, VELOCITY, ACCELERATION, segment_speed_limit=caps
    )
    samples, velocities = trajectory.sample(np.linspace(0.0, trajectory.duration, 500))
    fast = samples[:, 0] < 0.5 - 1e-9
    assert np.abs(velocities[fast, 0]).max() <= 0.2 + 1e-9
    assert np.abs(velocities[~fast, 0]).max() <= 0.1 + 1e-9
    # the second half alone takes at least its length over its cap
    assert trajectory.duration >= 0.5 / 0.2 + 0.5 / 0.1 - 1e-9


def test_bad_through_arguments_are_refused():
    path = np.array([[0.0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0]])
    with pytest.raises(ValueError, match="max_deviation"):
        time_parameterise_through(path, NAMES, VELOCITY, ACCELERATION, max_deviation=0.0)
    with pytest.raises(ValueError, match="segment_speed_limit must have shape"):
        time_parameterise_through(
            path, NAMES, VELOCITY, ACCELERATION, segment_speed_limit=np.ones(3)
        )
    with pytest.raises(ValueError, match="segment_acceleration_limit must be positive"):
        time_parameterise_through(
            path, NAMES, VELOCITY, ACCELERATION, segment_acceleration_limit=np.array([1.0, -1])
        )
    with pytest.raises(ValueError, match="non-finite"):
        time_parameterise_through(path * np.nan, NAMES, VELOCITY, ACCELERATION)


def test_split_shares_the_knot_and_keeps_the_events():
    from planners.motion.trajectory import GripperEvent, JointTrajectory

    timed = time_parameterise(np.array([[0.0, 0, 0], [0.5, 0, 0], [0.5, 0.4, 0]]), NAMES,
                              VELOCITY, ACCELERATION)  # fmt: skip
    middle = float(timed.times[np.argmax(np.all(timed.velocities == 0, axis=1)[1:]) + 1])
    events = (GripperEvent(middle, "left", "close"), GripperEvent(timed.duration, "left", "open"))
    whole = JointTrajectory(NAMES, timed.times, timed.positions, timed.velocities, events)
    first, second = whole.split(middle + 1e-12)  # summed durations round: snaps to the knot
    assert first.times[-1] == second.times[0] == middle
    np.testing.assert_array_equal(first.positions[-1], second.positions[0])
    assert [e.action for e in first.gripper_events] == ["close"]
    assert [e.action for e in second.gripper_events] == ["open"]
    inside = 0.5 * (timed.times[1] + timed.times[2])
    first, second = whole.split(inside)
    np.testing.assert_allclose(first.positions[-1], whole.sample(inside).positions)
    assert first.duration + second.duration == pytest.approx(whole.duration)
    with pytest.raises(ValueError, match="inside"):
        whole.split(whole.duration)
