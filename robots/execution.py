"""Running sampled joint motion in MuJoCo: tracking, gripper events, contacts with the scene.

The input is plain: joint positions sampled every simulation time step, in pieces separated by
gripper events (anything with ``time``, ``arm`` and ``action``, e.g. :class:`GripperCommand`
or ``planners.motion.GripperEvent``). ``planners.motion.execute`` samples a planned
``JointTrajectory`` into such pieces.

The MuJoCo scene for a planning model is built from the same obstacle descriptions the
planner checks (:attr:`robots.baxter.BaxterModel.obstacles`, see :func:`scene_spec`), so that
a motion that is collision-free for Pinocchio should also run in MuJoCo without touching
anything. Robot geoms never collide with each other in MuJoCo (self-collision is Pinocchio's
job, see :mod:`robots.mujoco_baxter`), so the contacts reported are robot-versus-scene ones.

Contacts are read every ``contact_period_s`` of simulated time (default 10 ms, five 2 ms
steps): the arm is position-controlled and stiff, so a real collision pushes it for far
longer than that and is seen.

Gripper callbacks are timed for acting on what the gripper holds (e.g. attaching cloth
vertices to it): after a ``close`` once the dwell has let the fingers shut, and before an
``open`` while they still hold.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from robots.baxter import BaxterModel
from robots.checks import ArgumentValueError
from robots.contacts import ContactLog, SceneContact
from robots.mujoco_baxter import baxter_spec
from robots.obstacles import add_obstacles_to_spec
from robots.simulation import Simulation

__all__ = [
    "EXECUTION_START_TOLERANCE",
    "ExecutionResult",
    "FrameCallback",
    "GripperCallback",
    "GripperCommand",
    "GripperEventLike",
    "execute_motion",
    "scene_simulation",
    "scene_spec",
]

#: Largest difference (radians) between the simulated arm and the motion's first sample that
#: :func:`execute_motion` accepts at the start, by default.
EXECUTION_START_TOLERANCE = 1e-3


class GripperEventLike(Protocol):
    """What an executor needs of a gripper event: when, which arm, ``"open"`` or ``"close"``."""

    @property
    def time(self) -> float: ...

    @property
    def arm(self) -> str: ...

    @property
    def action(self) -> str: ...


@dataclass(frozen=True)
class GripperCommand:
    """A gripper event: at ``time`` (s), ``arm`` (``"left"`` / ``"right"``) does ``action``
    (``"open"`` / ``"close"``)."""

    time: float
    arm: str
    action: str

    def __post_init__(self) -> None:
        if self.action not in ("open", "close"):
            raise ArgumentValueError(
                f"gripper action must be 'open' or 'close', got {self.action!r}"
            )


#: Called at each gripper event: after a ``close`` once the fingers are shut (after the dwell),
#: before an ``open`` while they still hold (before the command), e.g. to attach or release
#: cloth vertices at the grasp point. Receives the event as it was given.
GripperCallback = Callable[[GripperEventLike, Simulation], None]

#: Called every ``frame_period_s`` of simulated time, e.g. to render a video frame.
FrameCallback = Callable[[Simulation], None]


@dataclass(frozen=True, eq=False)
class ExecutionResult:
    """What happened when a motion ran in MuJoCo.

    Attributes
    ----------
    joint_names : tuple of str
        The motion's joints, in the column order of ``reference`` and ``actual``.
    times : np.ndarray, shape (K,)
        Simulated time of each step, seconds from the start of the execution (gripper dwells
        included, so later than the motion's own times after a gripper event).
    reference, actual : np.ndarray, shape (K, n)
        Commanded and reached joint positions after each step, radians.
    contacts : tuple of SceneContact
        Robot-versus-scene contacts not in the allowed names.
    allowed_contacts : tuple of SceneContact
        Robot-versus-scene contacts with allowed scene elements (e.g. the cloth being grasped).
    gripper_events : tuple
        The events executed, in order, as they were given.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    reference: np.ndarray
    actual: np.ndarray
    contacts: tuple[SceneContact, ...]
    allowed_contacts: tuple[SceneContact, ...]
    gripper_events: tuple[GripperEventLike, ...]

    @property
    def tracking_errors(self) -> np.ndarray:
        """Largest absolute joint error after each step, shape (K,), radians."""
        return np.max(np.abs(self.actual - self.reference), axis=1)

    @property
    def max_tracking_error(self) -> float:
        """Largest absolute joint error over the execution, radians."""
        return float(self.tracking_errors.max())

    @property
    def final_error(self) -> float:
        """Largest absolute joint error after the last step, radians."""
        return float(self.tracking_errors[-1])


def scene_spec(robot: BaxterModel, *, cache: os.PathLike | str | None = None):
    """Baxter in MuJoCo among exactly the obstacles of ``robot`` (nothing else, no floor).

    Parameters
    ----------
    robot : BaxterModel
        Arm (or whole-robot) model with its scene obstacles added; each
        :class:`robots.obstacles.Obstacle` becomes a MuJoCo geom (:func:`add_obstacles_to_spec`).
    cache : path, optional
        Mesh cache folder (see :func:`robots.mesh_cache.cache_dir`).

    Returns
    -------
    mujoco.MjSpec
    """
    return add_obstacles_to_spec(baxter_spec(cache=cache), robot.obstacles)


def scene_simulation(robot: BaxterModel, *, cache: os.PathLike | str | None = None) -> Simulation:
    """A :class:`Simulation` of :func:`scene_spec`, robot held at ``robot.reference_q``."""
    simulation = Simulation(scene_spec(robot, cache=cache).compile(), robot.full_joint_names)
    simulation.set_joint_positions(robot.reference_q)
    return simulation


def _check_settings(simulation: Simulation, settings: dict[str, float], periods: dict[str, float]):
    for label, value in settings.items():
        if not value >= 0.0 or not math.isfinite(value):
            raise ArgumentValueError(f"{label} must be >= 0, got {value}")
    dt = float(simulation.model.opt.timestep)
    for label, period in periods.items():
        if not period >= dt or not math.isfinite(period):
            raise ArgumentValueError(
                f"{label} must be at least the time step ({dt} s), got {period}"
            )


def execute_motion(
    simulation: Simulation,
    joint_names: Sequence[str],
    pieces: Sequence[np.ndarray],
    gripper_events: Sequence[GripperEventLike] = (),
    *,
    on_gripper_event: GripperCallback | None = None,
    on_frame: FrameCallback | None = None,
    allowed_contacts: Collection[str] = (),
    gripper_dwell_s: float = 0.5,
    contact_period_s: float = 0.01,
    frame_period_s: float = 0.2,
    start_tolerance: float = EXECUTION_START_TOLERANCE,
) -> ExecutionResult:
    """Run sampled joint motion (with its gripper events) in a MuJoCo simulation.

    The arm follows each piece, one sample per simulation time step. After piece ``i`` comes
    gripper event ``i``: the gripper is commanded (``close``: 0, ``open``: 1) and the arm
    holds still for ``gripper_dwell_s`` while the fingers move; ``on_gripper_event`` is called
    after that dwell for a ``close`` (the fingers are shut) and before the command for an
    ``open`` (they still hold).

    Parameters
    ----------
    simulation : Simulation
        Compiled scene and state; its state advances. The simulated arm must already be at
        the first sample (within ``start_tolerance``), e.g. after
        ``simulation.set_joint_positions``; the arm is steered onto the motion from where it is.
    joint_names : sequence of str
        The joints of the samples' columns, driven by ``simulation``.
    pieces : sequence of np.ndarray, each shape (K_i, n)
        ``len(gripper_events) + 1`` pieces of joint positions (radians), sample ``k`` of a
        piece at ``k`` time steps after its start (its first sample where the previous piece
        ended).
    gripper_events : sequence of GripperEventLike
        In order; event ``i`` follows piece ``i``.
    on_gripper_event : callable (event, Simulation) -> None, optional
        Called at each event, timed as above.
    on_frame : callable (Simulation) -> None, optional
        Called every ``frame_period_s`` of simulated time from the start of the execution
        (gripper dwells included), e.g. to render a video frame.
    allowed_contacts : collection of str
        Names of scene geoms, bodies or flexes the robot is expected to touch (e.g. cloth).
    gripper_dwell_s : float
        Seconds held still at each gripper event (>= 0).
    contact_period_s : float
        Simulated seconds between contact readings (at least one time step).
    frame_period_s : float
        Simulated seconds between ``on_frame`` calls (at least one time step; rounded to
        whole steps).
    start_tolerance : float
        Largest joint difference between the simulated arm and the first sample, radians
        (>= 0; default :data:`EXECUTION_START_TOLERANCE`). A motion planned from where the
        previous one ended starts within the previous one's tracking error of the arm.

    Returns
    -------
    ExecutionResult

    Raises
    ------
    ValueError
        Joints the simulation does not drive, the arm not at the motion's start, pieces that
        do not match the events, or bad settings.
    robots.simulation.SimulationError
        The simulation diverged.
    """
    names = list(joint_names)
    unknown = [name for name in names if name not in simulation.joint_names]
    if unknown:
        raise ArgumentValueError(f"motion joints {unknown} are not driven by the simulation")
    if len(pieces) != len(gripper_events) + 1:
        raise ArgumentValueError(
            f"need one more piece than gripper events, got {len(pieces)} pieces and "
            f"{len(gripper_events)} events"
        )
    pieces = [np.asarray(piece, dtype=np.float64) for piece in pieces]
    if any(piece.ndim != 2 or piece.shape[1] != len(names) or not len(piece) for piece in pieces):
        raise ArgumentValueError(f"each piece must have shape (K >= 1, {len(names)})")
    _check_settings(
        simulation,
        {"gripper_dwell_s": gripper_dwell_s, "start_tolerance": start_tolerance},
        {"contact_period_s": contact_period_s, "frame_period_s": frame_period_s},
    )
    dt = float(simulation.model.opt.timestep)
    columns = [simulation.joint_names.index(name) for name in names]
    offset = np.max(np.abs(simulation.joint_positions()[columns] - pieces[0][0]))
    if offset > start_tolerance:
        raise ArgumentValueError(
            f"the simulated arm is {offset:.3g} rad from the motion's start (at most "
            f"{start_tolerance} accepted); set it there first (Simulation.set_joint_positions)"
        )
    contact_steps = max(1, int(round(contact_period_s / dt)))
    frame_steps = max(1, int(round(frame_period_s / dt)))
    log = ContactLog(simulation.model, allowed_contacts)
    began = simulation.time
    times, reference, actual = [], [], []
    done = 0  # steps run since the start of the execution

    def follow(positions: np.ndarray) -> None:
        # Simulation.track runs whole steps between samples dt apart, in windows that end
        # where contacts are read (every contact_steps steps) or a frame is due (every
        # frame_steps steps), both counted from the start of the execution.
        nonlocal done
        first = 0
        while first < len(positions) - 1:
            to_contact = contact_steps - done % contact_steps
            to_frame = frame_steps - done % frame_steps
            count = min(to_contact, to_frame, len(positions) - 1 - first)
            last = first + count
            window_times = dt * np.arange(count + 1)
            window = positions[first : last + 1]
            if last + 1 < len(positions):
                # track drops the velocity feed-forward at a window's last sample (it takes
                # the arm to be stopping there); a window that ends mid-motion gets one more
                # sample half a step on, along the next segment, so that the arm is driven
                # exactly as by one track call over the whole piece
                window_times = np.append(window_times, window_times[-1] + 0.5 * dt)
                halfway = 0.5 * (positions[last] + positions[last + 1])
                window = np.vstack([window, halfway])
            result = simulation.track(window_times, window, names)
            times.append(result.times + (simulation.time - began - result.times[-1]))
            reference.append(result.reference)
            actual.append(result.actual)
            first += count
            done += count
            if done % contact_steps == 0:
                log.read(simulation.data, simulation.time - began)
            if on_frame is not None and done % frame_steps == 0:
                on_frame(simulation)

    hold_steps = int(round(gripper_dwell_s / dt))
    events: list[GripperEventLike | None] = [*gripper_events, None]
    for positions, event in zip(pieces, events, strict=True):
        follow(positions)
        if event is None:
            continue
        if event.action == "open" and on_gripper_event is not None:
            on_gripper_event(event, simulation)
        simulation.set_gripper(event.arm, 0.0 if event.action == "close" else 1.0)
        follow(np.repeat(positions[-1:], hold_steps + 1, axis=0))
        if event.action == "close" and on_gripper_event is not None:
            on_gripper_event(event, simulation)
    if not times:
        raise ArgumentValueError("the motion is shorter than one simulation time step")
    contacts = log.split()
    return ExecutionResult(
        joint_names=tuple(names),
        times=np.concatenate(times),
        reference=np.vstack(reference),
        actual=np.vstack(actual),
        contacts=contacts.unexpected,
        allowed_contacts=contacts.allowed,
        gripper_events=tuple(gripper_events),
    )
