"""Running a planned :class:`JointTrajectory` in MuJoCo: a thin layer over
:mod:`robots.execution`.

The trajectory is sampled every simulation time step between its gripper events and handed
to :func:`robots.execution.execute_motion`, which tracks it, times the gripper events and
logs robot-versus-scene contacts (:mod:`robots.contacts`). The MuJoCo scene of a planning
model holds exactly the obstacles it was planned against (:func:`robots.execution.scene_spec`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Collection

import numpy as np

from planners.motion.trajectory import GripperEvent, JointTrajectory
from robots.baxter import BaxterModel
from robots.checks import ArgumentValueError
from robots.contacts import SceneContact
from robots.execution import (
    EXECUTION_START_TOLERANCE,
    ExecutionResult,
    FrameCallback,
    GripperCallback,
    execute_motion,
    scene_simulation,
    scene_spec,
)
from robots.simulation import Simulation

__all__ = [
    "EXECUTION_START_TOLERANCE",
    "ExecutionResult",
    "FrameCallback",
    "GripperCallback",
    "SceneContact",
    "execute_in_scene",
    "execute_trajectory",
    "sample_pieces",
    "scene_simulation",
    "scene_spec",
]


def sample_pieces(trajectory: JointTrajectory, dt: float) -> list[np.ndarray]:
    """Positions every ``dt`` between gripper events: one piece more than there are events.

    Each piece is sampled at ``0, dt, 2 dt, ...`` from its start up to its end rounded up to
    a whole step (the last samples hold the end, where the trajectory is at rest or about to
    stop), so that the simulation's steps land exactly on the samples.

    Parameters
    ----------
    trajectory : JointTrajectory
    dt : float
        Simulation time step, seconds.

    Returns
    -------
    list of np.ndarray, each shape (K_i, n)
        Radians.
    """
    boundaries = [event.time for event in trajectory.gripper_events]
    starts = [trajectory.times[0], *boundaries]
    ends = [*boundaries, trajectory.times[-1]]
    pieces = []
    for begin, end in zip(starts, ends, strict=True):
        steps = math.ceil((end - begin) / dt - 1e-9)
        times = np.minimum(begin + dt * np.arange(steps + 1), end)
        positions, _ = trajectory.sample(times)
        pieces.append(positions)
    return pieces


def execute_trajectory(
    trajectory: JointTrajectory,
    simulation: Simulation,
    *,
    on_gripper_event: GripperCallback | None = None,
    on_frame: FrameCallback | None = None,
    allowed_contacts: Collection[str] = (),
    gripper_dwell_s: float = 0.5,
    contact_period_s: float = 0.01,
    frame_period_s: float = 0.2,
    start_tolerance: float = EXECUTION_START_TOLERANCE,
) -> ExecutionResult:
    """Run a trajectory (with its gripper events) in a MuJoCo simulation.

    Samples the trajectory at the simulation's time step (:func:`sample_pieces`) and runs it
    with :func:`robots.execution.execute_motion`; the options are its options, and
    ``on_gripper_event`` receives the trajectory's own :class:`GripperEvent` objects.

    Parameters
    ----------
    trajectory : JointTrajectory
        Joints named as in the simulation; the simulated arm must already be at its first knot
        (within ``start_tolerance``, radians; default :data:`EXECUTION_START_TOLERANCE`).
    simulation : Simulation
        Compiled scene and state; its state advances.

    Returns
    -------
    ExecutionResult
        ``gripper_events`` are the trajectory's.

    Raises
    ------
    ValueError
        Joints the simulation does not drive, the arm not at the trajectory's start, or bad
        settings.
    robots.simulation.SimulationError
        The simulation diverged.
    """
    unknown = [name for name in trajectory.joint_names if name not in simulation.joint_names]
    if unknown:
        raise ArgumentValueError(f"trajectory joints {unknown} are not driven by the simulation")
    events: tuple[GripperEvent, ...] = tuple(trajectory.gripper_events)
    return execute_motion(
        simulation,
        trajectory.joint_names,
        sample_pieces(trajectory, float(simulation.model.opt.timestep)),
        events,
        on_gripper_event=on_gripper_event,
        on_frame=on_frame,
        allowed_contacts=allowed_contacts,
        gripper_dwell_s=gripper_dwell_s,
        contact_period_s=contact_period_s,
        frame_period_s=frame_period_s,
        start_tolerance=start_tolerance,
    )


def execute_in_scene(
    trajectory: JointTrajectory,
    robot: BaxterModel,
    *,
    cache: os.PathLike | str | None = None,
    **options,
) -> ExecutionResult:
    """Run a trajectory in MuJoCo among the obstacles it was planned against.

    Builds :func:`robots.execution.scene_simulation` for ``robot``, puts the arm at the
    trajectory's first knot (the other joints at ``robot.reference_q``) and calls
    :func:`execute_trajectory` with ``options``.

    Parameters
    ----------
    trajectory : JointTrajectory
        Over ``robot.joint_names``.
    robot : BaxterModel
        The model the trajectory was planned with, obstacles added.
    cache : path, optional
        Mesh cache folder.
    **options
        Keyword options of :func:`execute_trajectory`.
    """
    if list(trajectory.joint_names) != list(robot.joint_names):
        raise ArgumentValueError(
            f"trajectory joints {list(trajectory.joint_names)} differ from the model's "
            f"{robot.joint_names}"
        )
    simulation = scene_simulation(robot, cache=cache)
    simulation.set_joint_positions(robot.to_full_q(trajectory.positions[0]))
    return execute_trajectory(trajectory, simulation, **options)
