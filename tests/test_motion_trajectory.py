import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.motion.time_parameterisation import MERGE_DISTANCE, time_parameterise
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate

NAMES = ("a", "b", "c")
VELOCITY = np.array([1.5, 1.5, 4.0])
ACCELERATION = np.array([3.0, 2.0, 8.0])


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=3, max_size=3),
        min_size=2,
        max_size=6,
    )
)
def test_timed_path_respects_limits_and_passes_through_waypoints(waypoints):
    path = np.array(waypoints)
    trajectory = time_parameterise(path, NAMES, VELOCITY, ACCELERATION)
    assert np.all(np.abs(trajectory.velocities) <= VELOCITY * (1 + 1e-9))
    if len(trajectory.times) > 1:
        assert np.all(np.abs(trajectory.accelerations()) <= ACCELERATION * (1 + 1e-9))
    # Every waypoint is a knot at rest, in order.
    kept = [path[0]]
    for q in path[1:]:
        if np.max(np.abs(q - kept[-1])) > MERGE_DISTANCE:
            kept.append(q)
    rest = np.all(trajectory.velocities == 0.0, axis=1)
    np.testing.assert_allclose(trajectory.positions[rest], np.array(kept), atol=1e-12)
    # Between waypoints the trajectory stays on the straight segment.
    samples, _ = trajectory.sample(np.linspace(0.0, trajectory.times[-1], 97))
    for q in samples:
        distances = []
        for p0, p1 in zip(kept[:-1], kept[1:], strict=True):
            d = p1 - p0
            s = np.clip(np.dot(q - p0, d) / np.dot(d, d), 0.0, 1.0)
            distances.append(np.linalg.norm(p0 + s * d - q))
        assert len(kept) == 1 or min(distances) < 1e-9


def test_one_segment_profile_is_time_optimal_for_a_triangle():
    # A short move that never reaches the speed limit: t = 2 sqrt(d / a) for the limiting joint.
    trajectory = time_parameterise(
        np.array([[0.0, 0, 0], [0.5, 0, 0]]), NAMES, VELOCITY, ACCELERATION
    )
    assert trajectory.duration == pytest.approx(2.0 * np.sqrt(0.5 / 3.0))
    peak = np.max(np.abs(trajectory.velocities[:, 0]))
    assert peak == pytest.approx(np.sqrt(0.5 * 3.0))


def test_sample_reproduces_knots_and_constant_acceleration():
    trajectory = time_parameterise(
        np.array([[0.0, 0, 0], [2.0, 1.0, -1.0]]), NAMES, VELOCITY, ACCELERATION
    )
    positions, velocities = trajectory.sample(trajectory.times)
    np.testing.assert_allclose(positions, trajectory.positions, atol=1e-12)
    np.testing.assert_allclose(velocities, trajectory.velocities, atol=1e-12)
    with pytest.raises(ValueError, match="within"):
        trajectory.sample(trajectory.times[-1] + 1.0)


def test_json_round_trip_is_exact(tmp_path):
    trajectory = time_parameterise(
        np.array([[0.1, 0.2, 0.3], [1.0 / 3.0, -0.7, 2.0], [0.0, 0.0, 0.0]]),
        NAMES,
        VELOCITY,
        ACCELERATION,
    )
    trajectory = JointTrajectory(
        trajectory.joint_names,
        trajectory.times,
        trajectory.positions,
        trajectory.velocities,
        (GripperEvent(0.5, "left", "close"),),
    )
    assert JointTrajectory.from_json(trajectory.to_json()) == trajectory
    trajectory.save(tmp_path / "t.json")
    assert JointTrajectory.load(tmp_path / "t.json") == trajectory


def test_concatenate_shifts_times_and_events():
    first = time_parameterise(np.array([[0.0, 0, 0], [1.0, 0, 0]]), NAMES, VELOCITY, ACCELERATION)
    second = time_parameterise(
        np.array([[1.0, 0, 0], [1.0, 1.0, 0]]), NAMES, VELOCITY, ACCELERATION
    )
    second = JointTrajectory(
        NAMES,
        second.times,
        second.positions,
        second.velocities,
        (GripperEvent(0.0, "left", "open"),),
    )
    whole = concatenate([first, second])
    assert whole.duration == pytest.approx(first.duration + second.duration)
    assert whole.gripper_events[0].time == pytest.approx(first.duration)
    with pytest.raises(ValueError, match="does not start"):
        concatenate([first, first])


def test_bad_trajectories_are_refused():
    with pytest.raises(ValueError, match="strictly increasing"):
        JointTrajectory(NAMES, np.array([0.0, 0.0]), np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="shape"):
        JointTrajectory(NAMES, np.array([0.0, 1.0]), np.zeros((2, 2)), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="outside"):
        JointTrajectory(
            NAMES,
            np.array([0.0, 1.0]),
            np.zeros((2, 3)),
            np.zeros((2, 3)),
            (GripperEvent(2.0, "left", "open"),),
        )
    with pytest.raises(ValueError, match="gripper action"):
        GripperEvent(0.0, "left", "squeeze")
    with pytest.raises(ValueError, match="lacks"):
        JointTrajectory.from_json('{"times": [0.0]}')
    with pytest.raises(ValueError, match="positive"):
        time_parameterise(np.zeros((2, 3)), NAMES, np.array([1.0, 0.0, 1.0]), ACCELERATION)
