"""Joint trajectories with gripper events, sampled with constant acceleration between knots."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from robots.checks import ArgumentTypeError, ArgumentValueError, as_float_array, check_number

#: Most samples :meth:`JointTrajectory.resample` makes (a minute at 1 ms is 60,000).
MAX_SAMPLES = 1_000_000

GRIPPER_ACTIONS = ("open", "close")


class TrajectorySample(NamedTuple):
    """Joint positions (rad) and velocities (rad/s) at sampled times (unpacks as a pair)."""

    positions: np.ndarray
    velocities: np.ndarray


class TrajectorySamples(NamedTuple):
    """Evenly spaced samples: ``times`` (s), ``positions`` (rad), ``velocities`` (rad/s)."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray


@dataclass(frozen=True)
class GripperEvent:
    """A gripper command at a time of the trajectory.

    Attributes
    ----------
    time : float
        Seconds from the trajectory's time origin.
    arm : str
        ``"left"`` or ``"right"``.
    action : str
        ``"open"`` or ``"close"``.
    """

    time: float
    arm: str
    action: str

    def __post_init__(self):
        if self.action not in GRIPPER_ACTIONS:
            raise ArgumentValueError(
                f"gripper action must be one of {GRIPPER_ACTIONS}, got {self.action!r}"
            )
        if not np.isfinite(self.time):
            raise ArgumentValueError(f"gripper event time must be finite, got {self.time}")


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Knots of a joint trajectory; between two knots each joint has constant acceleration.

    Attributes
    ----------
    joint_names : tuple of str
        Names of the joints, in the column order of ``positions``.
    times : np.ndarray, shape (K,)
        Strictly increasing knot times, seconds.
    positions : np.ndarray, shape (K, n)
        Joint positions at the knots, radians.
    velocities : np.ndarray, shape (K, n)
        Joint velocities at the knots, rad/s.
    gripper_events : tuple of GripperEvent
        Gripper commands, in time order, within ``[times[0], times[-1]]``.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    gripper_events: tuple[GripperEvent, ...] = field(default=())

    def __post_init__(self):
        times = np.asarray(self.times, dtype=np.float64)
        positions = np.asarray(self.positions, dtype=np.float64)
        velocities = np.asarray(self.velocities, dtype=np.float64)
        names = tuple(self.joint_names)
        n = len(names)
        if times.ndim != 1 or len(times) == 0:
            raise ArgumentValueError(
                f"times must be a non-empty 1-D array, got shape {times.shape}"
            )
        if positions.shape != (len(times), n) or velocities.shape != (len(times), n):
            raise ArgumentValueError(
                f"positions and velocities must have shape ({len(times)}, {n}), got "
                f"{positions.shape} and {velocities.shape}"
            )
        if np.any(np.diff(times) <= 0.0):
            raise ArgumentValueError("trajectory times must be strictly increasing")
        for array, label in (
            (times, "times"),
            (positions, "positions"),
            (velocities, "velocities"),
        ):
            if not np.all(np.isfinite(array)):
                raise ArgumentValueError(f"trajectory {label} contain non-finite values")
        events = tuple(self.gripper_events)
        for event in events:
            if not times[0] - 1e-12 <= event.time <= times[-1] + 1e-12:
                raise ArgumentValueError(
                    f"gripper event at {event.time} s lies outside the trajectory "
                    f"[{times[0]}, {times[-1]}] s"
                )
        if any(b.time < a.time for a, b in zip(events[:-1], events[1:], strict=True)):
            raise ArgumentValueError("gripper events must be in time order")
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "velocities", velocities)
        object.__setattr__(self, "gripper_events", events)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, JointTrajectory):
            return NotImplemented
        return (
            self.joint_names == other.joint_names
            and np.array_equal(self.times, other.times)
            and np.array_equal(self.positions, other.positions)
            and np.array_equal(self.velocities, other.velocities)
            and self.gripper_events == other.gripper_events
        )

    __hash__ = None

    @property
    def duration(self) -> float:
        """Seconds from the first to the last knot."""
        return float(self.times[-1] - self.times[0])

    def accelerations(self) -> np.ndarray:
        """Constant joint accelerations on each knot interval, shape (K - 1, n), rad/s^2."""
        return np.diff(self.velocities, axis=0) / np.diff(self.times)[:, None]

    def sample(self, times: np.ndarray | Sequence[float] | float) -> TrajectorySample:
        """Positions and velocities at given times.

        Parameters
        ----------
        times : float or array_like, shape (M,)
            Seconds, within ``[times[0], times[-1]]``.

        Returns
        -------
        TrajectorySample
            ``positions, velocities``, shape (M, n) (or (n,) for a scalar time).
        """
        query = as_float_array(times, "sample times")
        scalar = query.ndim == 0
        query = np.atleast_1d(query)
        inside = (query >= self.times[0] - 1e-12) & (query <= self.times[-1] + 1e-12)
        if not inside.all():  # NaN included
            raise ArgumentValueError(
                f"sample times must lie within [{self.times[0]}, {self.times[-1]}] s"
            )
        if len(self.times) == 1:
            positions = np.repeat(self.positions, len(query), axis=0)
            velocities = np.repeat(self.velocities, len(query), axis=0)
        else:
            index = np.clip(
                np.searchsorted(self.times, query, side="right") - 1, 0, len(self.times) - 2
            )
            tau = (query - self.times[index])[:, None]
            acceleration = self.accelerations()[index]
            velocities = self.velocities[index] + acceleration * tau
            positions = (
                self.positions[index] + self.velocities[index] * tau + 0.5 * acceleration * tau**2
            )
        if scalar:
            return TrajectorySample(positions[0], velocities[0])
        return TrajectorySample(positions, velocities)

    def resample(self, dt: float) -> TrajectorySamples:
        """Evenly spaced samples (the last one at the end time).

        Parameters
        ----------
        dt : float
            Sampling period, seconds.

        Returns
        -------
        TrajectorySamples
            ``times`` (M,), ``positions`` and ``velocities`` (M, n).
        """
        dt = check_number(dt, "dt", minimum=0.0, low_open=True)
        if self.duration / dt > MAX_SAMPLES:
            raise ArgumentValueError(
                f"dt = {dt:g} s gives more than {MAX_SAMPLES} samples of a {self.duration:g} s "
                "trajectory"
            )
        count = int(np.floor(self.duration / dt)) + 1
        times = self.times[0] + dt * np.arange(count)
        if times[-1] < self.times[-1] - 1e-12:
            times = np.append(times, self.times[-1])
        positions, velocities = self.sample(times)
        return TrajectorySamples(times, positions, velocities)

    def split(self, time: float) -> tuple[JointTrajectory, JointTrajectory]:
        """The trajectory before and after ``time`` (s), strictly inside its time span.

        Both halves keep this trajectory's times and share the knot at ``time`` (sampled
        there if it is not a knot; a knot within 1e-9 s is taken as it); a gripper event at
        ``time`` goes with the first half.
        """
        time = check_number(time, "split time")
        if not self.times[0] < time < self.times[-1]:
            raise ArgumentValueError(
                f"split time {time} s must lie inside ({self.times[0]}, {self.times[-1]}) s"
            )
        asked = time
        nearest = int(np.argmin(np.abs(self.times - time)))
        if abs(self.times[nearest] - time) <= 1e-9:
            time = float(self.times[nearest])  # a knot, up to rounding of summed durations
        position, velocity = self.sample(time)
        before = self.times < time
        after = self.times > time
        first = JointTrajectory(
            self.joint_names,
            np.append(self.times[before], time),
            np.vstack([self.positions[before], position]),
            np.vstack([self.velocities[before], velocity]),
            tuple(
                GripperEvent(min(e.time, time), e.arm, e.action)
                for e in self.gripper_events
                if e.time <= max(asked, time)
            ),
        )
        second = JointTrajectory(
            self.joint_names,
            np.insert(self.times[after], 0, time),
            np.vstack([position, self.positions[after]]),
            np.vstack([velocity, self.velocities[after]]),
            tuple(e for e in self.gripper_events if e.time > max(asked, time)),
        )
        return first, second

    def shifted(self, offset: float) -> JointTrajectory:
        """The same trajectory with every time (knots and gripper events) moved by ``offset`` s."""
        return JointTrajectory(
            self.joint_names,
            self.times + offset,
            self.positions,
            self.velocities,
            tuple(GripperEvent(e.time + offset, e.arm, e.action) for e in self.gripper_events),
        )

    def to_dict(self) -> dict:
        """Plain-JSON form (lists of floats; Python's float repr round-trips exactly)."""
        return {
            "joint_names": list(self.joint_names),
            "times": self.times.tolist(),
            "positions": self.positions.tolist(),
            "velocities": self.velocities.tolist(),
            "gripper_events": [
                {"time": e.time, "arm": e.arm, "action": e.action} for e in self.gripper_events
            ],
        }

    @classmethod
    def from_dict(cls, data: dict) -> JointTrajectory:
        """Inverse of :meth:`to_dict`; raises ValueError naming a missing or bad field."""
        missing = [k for k in ("joint_names", "times", "positions", "velocities") if k not in data]
        if missing:
            raise ArgumentValueError(f"trajectory JSON lacks the fields {missing}")
        n = len(data["joint_names"])
        positions = np.asarray(data["positions"], dtype=np.float64).reshape(-1, n)
        velocities = np.asarray(data["velocities"], dtype=np.float64).reshape(-1, n)
        events = tuple(
            GripperEvent(float(e["time"]), str(e["arm"]), str(e["action"]))
            for e in data.get("gripper_events", [])
        )
        return cls(
            tuple(data["joint_names"]), np.asarray(data["times"]), positions, velocities, events
        )

    def to_json(self) -> str:
        """JSON text of :meth:`to_dict`."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> JointTrajectory:
        """Trajectory from :meth:`to_json` text."""
        if not isinstance(text, str | bytes | bytearray):
            raise ArgumentTypeError(f"trajectory JSON must be text, got {type(text).__name__}")
        try:
            data = json.loads(text)
        except (ValueError, RecursionError) as exc:
            raise ArgumentValueError(f"trajectory JSON is malformed: {exc}") from exc
        if not isinstance(data, dict):
            raise ArgumentValueError("trajectory JSON must be an object")
        return cls.from_dict(data)

    def save(self, path: str | Path) -> None:
        """Write the JSON form to ``path``."""
        Path(path).write_text(self.to_json())

    @classmethod
    def load(cls, path: str | Path) -> JointTrajectory:
        """Read a trajectory written by :meth:`save`."""
        return cls.from_json(Path(path).read_text())


def concatenate(trajectories: Sequence[JointTrajectory]) -> JointTrajectory:
    """Join trajectories end to start into one, each shifted to start where the last ended.

    Consecutive trajectories must share joint names, and each must start at the position and
    velocity where the previous one ends (within 1e-9); the joining knot appears once.
    """
    if len(trajectories) == 0:
        raise ArgumentValueError("need at least one trajectory to concatenate")
    names = trajectories[0].joint_names
    times = [trajectories[0].times]
    positions = [trajectories[0].positions]
    velocities = [trajectories[0].velocities]
    events = list(trajectories[0].gripper_events)
    end = trajectories[0].times[-1]
    for index, part in enumerate(trajectories[1:], start=1):
        if part.joint_names != names:
            raise ArgumentValueError(
                f"trajectory {index} has joints {part.joint_names}, expected {names}"
            )
        if not (
            np.allclose(part.positions[0], positions[-1][-1], atol=1e-9)
            and np.allclose(part.velocities[0], velocities[-1][-1], atol=1e-9)
        ):
            raise ArgumentValueError(
                f"trajectory {index} does not start where trajectory {index - 1} ends"
            )
        moved = part.shifted(end - part.times[0])
        times.append(moved.times[1:])
        positions.append(moved.positions[1:])
        velocities.append(moved.velocities[1:])
        events.extend(moved.gripper_events)
        end = moved.times[-1]
    return JointTrajectory(
        names, np.concatenate(times), np.vstack(positions), np.vstack(velocities), tuple(events)
    )
