"""Running a planned arm trajectory in MuJoCo, with the gripper events acted out on the cloth."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planners.motion import GripperEvent, JointTrajectory
from robots.simulation import Simulation

__all__ = ["ExecutionReport", "execute_trajectory"]


@dataclass(frozen=True)
class ExecutionReport:
    """How a trajectory ran.

    Attributes
    ----------
    simulated_s : float
        Simulated time, seconds (trajectory plus gripper pauses).
    max_tracking_error : float
        Largest joint error over the run, radians.
    """

    simulated_s: float
    max_tracking_error: float


def _pieces(start: float, stop: float, length: float) -> list[tuple[float, float]]:
    """``[start, stop]`` cut into pieces of about ``length`` (none shorter than half of it)."""
    count = max(1, int(round((stop - start) / length)))
    edges = np.linspace(start, stop, count + 1)
    return list(zip(edges[:-1], edges[1:], strict=True))


def execute_trajectory(
    simulation: Simulation,
    trajectory: JointTrajectory,
    *,
    on_gripper: Callable[[GripperEvent], None] | None = None,
    on_frame: Callable[[], None] | None = None,
    frame_period: float = 0.2,
    gripper_pause: float = 0.3,
    sample_period: float = 0.02,
) -> ExecutionReport:
    """Track ``trajectory`` from the simulation's current state, acting out its gripper events.

    At each gripper event the arm stops on its reference; the gripper is commanded (closed to
    0 or opened to 1) and held for ``gripper_pause`` seconds, and ``on_gripper(event)`` is
    called after a close (once the fingers are shut) and before an open (while they still hold),
    so that the caller can attach or release cloth there.

    Parameters
    ----------
    simulation : Simulation
    trajectory : JointTrajectory
        Starts where the arm is (its first knot is tracked from there).
    on_gripper : callable, optional
        Called with each :class:`GripperEvent`.
    on_frame : callable, optional
        Called about every ``frame_period`` simulated seconds (e.g. to render a video frame).
    frame_period, gripper_pause, sample_period : float
        Seconds (> 0); ``sample_period`` spaces the trajectory samples that are tracked
        (linear interpolation in between).

    Returns
    -------
    ExecutionReport

    Raises
    ------
    robots.simulation.SimulationError
        The simulation diverged.
    """
    for label, value in (
        ("frame_period", frame_period),
        ("gripper_pause", gripper_pause),
        ("sample_period", sample_period),
    ):
        if not value > 0:
            raise ValueError(f"{label} must be positive, got {value}")
    began = simulation.time
    worst = 0.0
    t0 = float(trajectory.times[0])
    cuts = [t0] + [float(e.time) for e in trajectory.gripper_events] + [float(trajectory.times[-1])]
    events: list[GripperEvent | None] = [*trajectory.gripper_events, None]
    names = list(trajectory.joint_names)
    for (start, stop), event in zip(zip(cuts[:-1], cuts[1:], strict=True), events, strict=True):
        if stop - start > simulation.model.opt.timestep:
            for a, b in _pieces(start, stop, frame_period):
                count = max(2, int(np.ceil((b - a) / sample_period)) + 1)
                times = np.linspace(a, b, count)
                positions, _ = trajectory.sample(times)
                result = simulation.track(times - a, positions, names)
                if len(result.times):
                    worst = max(worst, result.max_error)
                if on_frame is not None:
                    on_frame()
        if event is None:
            continue
        if event.action == "open" and on_gripper is not None:
            on_gripper(event)
        simulation.set_gripper(event.arm, 0.0 if event.action == "close" else 1.0)
        for a, b in _pieces(0.0, gripper_pause, min(frame_period, gripper_pause)):
            simulation.hold(b - a)
            if on_frame is not None:
                on_frame()
        if event.action == "close" and on_gripper is not None:
            on_gripper(event)
    return ExecutionReport(simulation.time - began, worst)
