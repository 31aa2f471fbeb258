"""Running a :class:`JointTrajectory` in MuJoCo: tracking, gripper events, contacts with the scene.

The MuJoCo scene is built from the same obstacles the trajectory was planned against (the
coal geometries of a :class:`robots.baxter.BaxterModel`), so that a trajectory that is
collision-free for Pinocchio should also run in MuJoCo without touching anything. Robot geoms
never collide with each other in MuJoCo (self-collision is Pinocchio's job, see
:mod:`robots.mujoco_baxter`), so the contacts reported here are robot-versus-scene contacts.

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
from collections.abc import Callable, Collection
from dataclasses import dataclass

import coal
import mujoco
import numpy as np
import pinocchio as pin

from planners.motion.trajectory import GripperEvent, JointTrajectory
from robots.baxter import BaxterModel
from robots.mujoco_baxter import ROBOT_CONTYPE, baxter_spec
from robots.simulation import Simulation

#: Called at each gripper event: after a ``close`` once the fingers are shut (after the dwell),
#: before an ``open`` while they still hold (before the command), e.g. to attach or release
#: cloth vertices at the grasp point.
GripperCallback = Callable[[GripperEvent, Simulation], None]

#: Called every ``frame_period_s`` of simulated time, e.g. to render a video frame.
FrameCallback = Callable[[Simulation], None]

#: Largest difference (rad) between the simulated arm and the trajectory's first knot that
#: :func:`execute_trajectory` accepts at the start, by default.
START_TOLERANCE = 1e-3


@dataclass(frozen=True)
class SceneContact:
    """Contacts between one robot geom and one scene element, over an execution.

    Attributes
    ----------
    robot_geom, robot_body : str
        The robot's side.
    scene_geom, scene_body : str
        The scene's side (a geom; for a flex such as cloth, the flex name in both fields).
    first_time, last_time : float
        Seconds from the start of the execution at which the contact was first / last seen.
    samples : int
        Number of contact readings that saw it.
    max_normal_force : float
        Largest normal force seen, N.
    position : np.ndarray, shape (3,)
        World point of the first reading, metres.
    """

    robot_geom: str
    robot_body: str
    scene_geom: str
    scene_body: str
    first_time: float
    last_time: float
    samples: int
    max_normal_force: float
    position: np.ndarray

    def describe(self) -> str:
        """One line: which robot part touched what, when and how hard."""
        return (
            f"{self.robot_body}/{self.robot_geom} touches {self.scene_body}/{self.scene_geom} "
            f"at t = {self.first_time:.3f}-{self.last_time:.3f} s "
            f"(max {self.max_normal_force:.1f} N)"
        )


@dataclass(frozen=True, eq=False)
class ExecutionResult:
    """What happened when a trajectory ran in MuJoCo.

    Attributes
    ----------
    joint_names : tuple of str
        The trajectory's joints, in the column order of ``reference`` and ``actual``.
    times : np.ndarray, shape (K,)
        Simulated time of each step, seconds from the start of the execution (gripper dwells
        included, so later than the trajectory's own times after a gripper event).
    reference, actual : np.ndarray, shape (K, n)
        Commanded and reached joint positions after each step, radians.
    contacts : tuple of SceneContact
        Robot-versus-scene contacts not in the allowed names.
    allowed_contacts : tuple of SceneContact
        Robot-versus-scene contacts with allowed scene elements (e.g. the cloth being grasped).
    gripper_events : tuple of GripperEvent
        The events executed, in order.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray
    reference: np.ndarray
    actual: np.ndarray
    contacts: tuple[SceneContact, ...]
    allowed_contacts: tuple[SceneContact, ...]
    gripper_events: tuple[GripperEvent, ...]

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


def _quaternion(rotation: np.ndarray) -> list[float]:
    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(rotation, dtype=np.float64).ravel())
    return quaternion.tolist()


def _add_geometry(body: mujoco.MjsBody, name: str, geometry, placement: pin.SE3) -> None:
    """One coal primitive as a MuJoCo geom of ``body``, at ``placement`` in the world."""
    geom = body.add_geom()
    geom.name = name
    geom.rgba = [0.55, 0.55, 0.6, 1.0]
    rotation, translation = placement.rotation, placement.translation
    if isinstance(geometry, coal.Box):
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = np.asarray(geometry.halfSide, dtype=np.float64).tolist()
    elif isinstance(geometry, coal.Sphere):
        geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
        geom.size = [float(geometry.radius), 0.0, 0.0]
    elif isinstance(geometry, coal.Cylinder):
        geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        geom.size = [float(geometry.radius), float(geometry.halfLength), 0.0]
    elif isinstance(geometry, coal.Capsule):
        geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.size = [float(geometry.radius), float(geometry.halfLength), 0.0]
    elif isinstance(geometry, coal.Halfspace):
        # The solid side {x : n.x <= d} of the half-space is below a MuJoCo plane whose z axis
        # is n and whose origin is the point d n; the plane is infinite (size 0).
        normal = np.asarray(geometry.n, dtype=np.float64)
        normal_world = rotation @ normal
        translation = translation + rotation @ (float(geometry.d) * normal)
        axis_z = normal_world / np.linalg.norm(normal_world)
        helper = np.array([1.0, 0.0, 0.0]) if abs(axis_z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        axis_x = np.cross(helper, axis_z)
        axis_x /= np.linalg.norm(axis_x)
        rotation = np.column_stack([axis_x, np.cross(axis_z, axis_x), axis_z])
        geom.type = mujoco.mjtGeom.mjGEOM_PLANE
        geom.size = [0.0, 0.0, 1.0]
    else:
        raise ValueError(
            f"obstacle {name!r}: {type(geometry).__name__} has no MuJoCo counterpart here; "
            "expected a coal Box, Sphere, Cylinder, Capsule or Halfspace"
        )
    geom.pos = np.asarray(translation, dtype=np.float64).tolist()
    geom.quat = _quaternion(rotation)


def add_obstacles_to_spec(spec: mujoco.MjSpec, robot: BaxterModel) -> mujoco.MjSpec:
    """Add the scene obstacles of ``robot`` to ``spec`` as static bodies, in place.

    Parameters
    ----------
    spec : mujoco.MjSpec
        A Baxter spec (:func:`robots.mujoco_baxter.baxter_spec` or a scene built on it).
    robot : BaxterModel
        Its ``obstacle_names`` name coal primitives fixed in the world (``add_obstacles``); each
        becomes a body and a geom of the same name.

    Returns
    -------
    mujoco.MjSpec
        ``spec`` itself.

    Raises
    ------
    ValueError
        An obstacle's name is already taken in the spec, or its geometry is not a primitive.
    """
    objects = robot.collision_model
    for name in robot.obstacle_names:
        if spec.body(name) is not None or spec.geom(name) is not None:
            raise ValueError(f"the MuJoCo spec already has a body or geom named {name!r}")
        geometry_object = objects.geometryObjects[objects.getGeometryId(name)]
        body = spec.worldbody.add_body(name=name)
        _add_geometry(body, name, geometry_object.geometry, geometry_object.placement)
    return spec


def scene_spec(robot: BaxterModel, *, cache: os.PathLike | str | None = None) -> mujoco.MjSpec:
    """Baxter in MuJoCo among exactly the obstacles of ``robot`` (nothing else, no floor).

    Parameters
    ----------
    robot : BaxterModel
        Arm (or whole-robot) model with its scene obstacles added.
    cache : path, optional
        Mesh cache folder (see :func:`robots.mesh_cache.cache_dir`).
    """
    return add_obstacles_to_spec(baxter_spec(cache=cache), robot)


def scene_simulation(robot: BaxterModel, *, cache: os.PathLike | str | None = None) -> Simulation:
    """A :class:`Simulation` of :func:`scene_spec`, robot held at ``robot.reference_q``."""
    simulation = Simulation(scene_spec(robot, cache=cache).compile(), robot.full_joint_names)
    simulation.set_joint_positions(robot.reference_q)
    return simulation


class _ContactLog:
    """Robot-versus-scene contacts gathered over an execution, one entry per element pair."""

    def __init__(self, model: mujoco.MjModel, allowed: Collection[str]):
        self.model = model
        self.allowed = set(allowed)
        self.robot_geoms = model.geom_contype == ROBOT_CONTYPE
        self.entries: dict[tuple[str, str], SceneContact] = {}
        self.allowed_pairs: set[tuple[str, str]] = set()
        self._force = np.zeros(6)

    def _geom_names(self, geom: int) -> tuple[str, str]:
        # URDF collision geoms are unnamed: name them by index.
        name = self.model.geom(geom).name or f"geom {geom}"
        return name, self.model.body(self.model.geom_bodyid[geom]).name

    def _scene_side(self, contact, side: int) -> tuple[str, str]:
        geom = int(contact.geom[side])
        if geom >= 0:
            return self._geom_names(geom)
        flex = self.model.flex(int(contact.flex[side])).name
        return flex, flex

    def read(self, data: mujoco.MjData, time: float) -> None:
        # A scene with cloth has hundreds of cloth-versus-table contacts: keep only the
        # penetrating robot-versus-scene ones with array operations before looking at each.
        geoms = data.contact.geom[: data.ncon]
        robot_side = (geoms >= 0) & self.robot_geoms[np.maximum(geoms, 0)]
        touching = data.contact.dist[: data.ncon] <= 0.0
        for index in np.flatnonzero(touching & (robot_side[:, 0] != robot_side[:, 1])):
            contact = data.contact[int(index)]
            geoms = contact.geom
            robot, scene = (0, 1) if robot_side[index, 0] else (1, 0)
            robot_names = self._geom_names(int(geoms[robot]))
            scene_names = self._scene_side(contact, scene)
            mujoco.mj_contactForce(self.model, data, int(index), self._force)
            key = (robot_names[0], scene_names[0])
            if self.allowed & set(scene_names):
                self.allowed_pairs.add(key)
            previous = self.entries.get(key)
            force = float(self._force[0])
            if previous is None:
                self.entries[key] = SceneContact(
                    *robot_names, *scene_names, time, time, 1, force, contact.pos.copy()
                )
            else:
                self.entries[key] = SceneContact(
                    *robot_names,
                    *scene_names,
                    previous.first_time,
                    time,
                    previous.samples + 1,
                    max(previous.max_normal_force, force),
                    previous.position,
                )

    def split(self) -> tuple[tuple[SceneContact, ...], tuple[SceneContact, ...]]:
        """(unexpected, allowed) contacts, each in order of first appearance."""
        ordered = sorted(self.entries.items(), key=lambda item: item[1].first_time)
        unexpected = tuple(c for key, c in ordered if key not in self.allowed_pairs)
        allowed = tuple(c for key, c in ordered if key in self.allowed_pairs)
        return unexpected, allowed


def _pieces(trajectory: JointTrajectory, dt: float) -> list[tuple[np.ndarray, GripperEvent | None]]:
    """Positions every ``dt`` between gripper events, each piece followed by its event.

    Each piece is sampled at ``0, dt, 2 dt, ...`` from its start up to its end rounded up to
    a whole step (the last samples hold the end, where the trajectory is at rest or about to
    stop), so that the simulation's steps land exactly on the samples.
    """
    boundaries = [event.time for event in trajectory.gripper_events]
    starts = [trajectory.times[0], *boundaries]
    ends = [*boundaries, trajectory.times[-1]]
    events: list[GripperEvent | None] = [*trajectory.gripper_events, None]
    pieces = []
    for begin, end, event in zip(starts, ends, events, strict=True):
        steps = math.ceil((end - begin) / dt - 1e-9)
        times = np.minimum(begin + dt * np.arange(steps + 1), end)
        positions, _ = trajectory.sample(times)
        pieces.append((positions, event))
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
    start_tolerance: float = START_TOLERANCE,
) -> ExecutionResult:
    """Run a trajectory (with its gripper events) in a MuJoCo simulation.

    The arm follows the trajectory sampled at the simulation's time step. At each gripper
    event the gripper is commanded (``close``: 0, ``open``: 1) and the arm holds still for
    ``gripper_dwell_s`` while the fingers move; ``on_gripper_event`` is called after that
    dwell for a ``close`` (the fingers are shut) and before the command for an ``open`` (they
    still hold).

    Parameters
    ----------
    trajectory : JointTrajectory
        Joints named as in the simulation; the simulated arm must already be at its first knot
        (within ``start_tolerance``), e.g. after ``simulation.set_joint_positions``; the arm
        is steered onto the trajectory from where it is.
    simulation : Simulation
        Compiled scene and state; its state advances.
    on_gripper_event : callable (GripperEvent, Simulation) -> None, optional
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
        Largest joint difference between the simulated arm and the first knot, radians
        (>= 0; default :data:`START_TOLERANCE`). A trajectory planned from where the previous
        one ended starts within the previous one's tracking error of the arm.

    Returns
    -------
    ExecutionResult

    Raises
    ------
    ValueError
        Joints the simulation does not drive, the arm not at the trajectory's start, or bad
        settings.
    robots.simulation.SimulationError
        The simulation diverged.
    """
    names = list(trajectory.joint_names)
    unknown = [name for name in names if name not in simulation.joint_names]
    if unknown:
        raise ValueError(f"trajectory joints {unknown} are not driven by the simulation")
    for label, value in (
        ("gripper_dwell_s", gripper_dwell_s),
        ("start_tolerance", start_tolerance),
    ):
        if not value >= 0.0 or not math.isfinite(value):
            raise ValueError(f"{label} must be >= 0, got {value}")
    dt = float(simulation.model.opt.timestep)
    for label, period in (
        ("contact_period_s", contact_period_s),
        ("frame_period_s", frame_period_s),
    ):
        if not period >= dt or not math.isfinite(period):
            raise ValueError(f"{label} must be at least the time step ({dt} s), got {period}")
    columns = [simulation.joint_names.index(name) for name in names]
    offset = np.max(np.abs(simulation.joint_positions()[columns] - trajectory.positions[0]))
    if offset > start_tolerance:
        raise ValueError(
            f"the simulated arm is {offset:.3g} rad from the trajectory's start (at most "
            f"{start_tolerance} accepted); set it there first (Simulation.set_joint_positions)"
        )
    contact_steps = max(1, int(round(contact_period_s / dt)))
    frame_steps = max(1, int(round(frame_period_s / dt)))
    log = _ContactLog(simulation.model, allowed_contacts)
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
    for positions, event in _pieces(trajectory, dt):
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
        raise ValueError("the trajectory is shorter than one simulation time step")
    unexpected, allowed = log.split()
    return ExecutionResult(
        joint_names=tuple(names),
        times=np.concatenate(times),
        reference=np.vstack(reference),
        actual=np.vstack(actual),
        contacts=unexpected,
        allowed_contacts=allowed,
        gripper_events=trajectory.gripper_events,
    )


def execute_in_scene(
    trajectory: JointTrajectory,
    robot: BaxterModel,
    *,
    cache: os.PathLike | str | None = None,
    **options,
) -> ExecutionResult:
    """Run a trajectory in MuJoCo among the obstacles it was planned against.

    Builds :func:`scene_simulation` for ``robot``, puts the arm at the trajectory's first knot
    (the other joints at ``robot.reference_q``) and calls :func:`execute_trajectory` with
    ``options``.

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
        raise ValueError(
            f"trajectory joints {list(trajectory.joint_names)} differ from the model's "
            f"{robot.joint_names}"
        )
    simulation = scene_simulation(robot, cache=cache)
    simulation.set_joint_positions(robot.to_full_q(trajectory.positions[0]))
    return execute_trajectory(trajectory, simulation, **options)
