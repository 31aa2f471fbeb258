"""One pick-and-place step of an episode: ground its pixels, plan its motion, execute it.

``pick and place pixels -> surface points (depth) -> grasp targets -> pick_and_place
(:func:`planners.motion.pick_and_place`) + the way home -> MuJoCo execution with the grasp
and release at the gripper events``. The step's record gets its arm, targets, release point,
grasped vertex and the wall time of each stage.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import mujoco
import numpy as np

from graphcloth.pipeline.config import StepOptions
from graphcloth.pipeline.grasping import grasp_targets
from graphcloth.pipeline.patch_turn import PatchTurn, carry_frames
from graphcloth.pipeline.perception import Observation, PerceptionError, surface_point
from graphcloth.pipeline.results import StepResult
from graphcloth.pipeline.scene import GarmentScene
from graphcloth.pipeline.scoring import placement_error
from planners.motion import (
    Carry,
    GripperEvent,
    JointTrajectory,
    MotionPlan,
    MotionPlanner,
    MotionPlanningError,
    PickAndPlace,
    execute_trajectory,
    pick_and_place,
)
from planners.task import Step
from planners.timing import timed
from robots.cloth_disturbances import MAX_SETTLE_S
from robots.execution import GripperCallback
from robots.rest import Rest
from robots.simulation import Simulation

__all__ = ["StepFailed", "StepNotStarted", "ease_release", "run_step"]

#: Simulated seconds between the executor's contact readings, s. A step reads no contacts
#: from its executions (it judges the grasp by the held vertex), and the executor's default
#: (10 ms: every 2-3 steps, one ``Simulation.track`` call and one contact read each) cost
#: ~0.3 CPU s of Python per fold step, most of it in the robot-only scene's 6-8 simulated
#: s. The arm is driven the same whatever the reading period (``execute_motion``).
CONTACT_PERIOD_S = 0.2

#: A slow opening (:func:`ease_release`) softens the hold in stages this long, simulated s,
#: up to this time constant of the grasp's ``connect`` constraints, s (they hold with twice
#: the time step, 8 ms): at 0.25 s the held vertices follow the gripper like a loose,
#: critically damped spring, so that the fold settles into its crease before it is let go.
EASE_STAGE_S = 0.05
EASE_TIMECONST_S = 0.25


class StepFailed(Exception):
    """A step could not be completed; its message is the reason."""


class StepNotStarted(StepFailed):
    """A step failed before the arm moved (its points or its motion): the cloth is untouched."""


def run_step(
    scene: GarmentScene,
    observation: Observation,
    step: Step,
    record: StepResult,
    *,
    options: StepOptions,
    seed: int,
    on_frame: Callable[[], None] | None = None,
) -> None:
    """Ground, plan and execute ``step`` into ``record``.

    Parameters
    ----------
    scene : GarmentScene
    observation : Observation
        The view the step's pixels refer to.
    step : planners.task.Step
        Pick and place pixels (and their graph nodes).
    record : StepResult
        Filled in place.
    options : StepOptions
    seed : int
        Seeds the pick and place (:func:`planners.motion.pick_and_place`); the way home uses
        ``seed + 2``.
    on_frame : callable, optional
        Called during execution about every 0.2 simulated seconds (video frames).

    Raises
    ------
    StepNotStarted
        Perception or motion planning failed: the arm did not move.
    StepFailed
        Nothing was grasped, or the grasp slipped.
    robots.simulation.SimulationError
        The simulation diverged.
    """
    with timed() as grounding:
        try:
            pick_surface = surface_point(observation, step.pick.xy)
            place_surface = surface_point(observation, step.place.xy)
            if options.max_carry is not None:
                place_surface = _within_reach(
                    observation, pick_surface, place_surface, options.max_carry
                )
        except PerceptionError as error:
            raise StepNotStarted(f"perception: {error}") from error
        targets = grasp_targets(
            pick_surface, place_surface, scene.table_top_z, release_height=options.release_height
        )
        record.arm = targets.arm
        record.pick_target_m = targets.pick.tolist()
        record.place_target_m = targets.place.tolist()
        releases = _releases(observation, targets.pick, targets.place, options)
    record.timings.perception_s += grounding.seconds
    # the arm on the pick's side first; the other one where that one cannot make the carry
    # (a long trousers fold runs the first arm out of collision-free IK near the place)
    arms = (targets.arm, *(arm for arm in scene.planners if arm != targets.arm))
    errors: list[MotionPlanningError] = []
    with timed() as planning:
        for arm in arms:
            planner = scene.planners[arm]
            try:
                motion, release, carry = _first_reachable(
                    planner, targets.pick, releases, start=scene.arm_q(arm), options=options,
                    seed=seed,
                )  # fmt: skip
                back = planner.plan(
                    motion.end_q, scene.home[arm], timeout_s=options.timeout_s, rng=seed + 2
                )
            except MotionPlanningError as error:
                errors.append(error)
                continue
            record.arm = arm
            record.release_m = release.tolist()
            break
    record.timings.motion_planning_s += planning.seconds
    if len(errors) == len(arms):
        error = errors[0]
        raise StepNotStarted(f"motion planning: {type(error).__name__}: {error}") from error
    grasp_problem: list[str] = []
    hold_offset: list[float] = []
    # the garment vertex under the place target, as the step's view saw it
    vertices = scene.cloth.vertices()
    turn = None
    if options.turn_patch:
        # the arc ends beyond the release where it slides back onto it
        beyond = release + carry.slide_back * _horizontal_direction(targets.pick, release)
        turn = PatchTurn(scene.cloth, record.arm, targets.pick, beyond)
    under = int(np.argmin(np.linalg.norm(vertices[:, :2] - targets.place[:2], axis=1)))
    under_seen = vertices[under].copy()

    def on_gripper(event: GripperEvent, simulation: Simulation) -> None:
        site = scene.grasp_site(event.arm)
        vertices = scene.cloth.vertices()
        if event.action == "close":
            held = scene.cloth.grasp(
                event.arm, site, options.grasp_radius, top_layer=options.top_layer,
                most=options.grasp_vertices,
            )  # fmt: skip
            if len(held) == 0:
                grasp_problem.append(
                    "nothing grasped: no garment vertex within "
                    f"{options.grasp_radius} m of the gripper"
                )
                return
            # held vertices come nearest first
            record.grasped_vertex = held[0]
            hold_offset.append(float(np.linalg.norm(vertices[held[0]] - site[:3, 3])))
            record.grasp_offset_m = placement_error(vertices[held[0]], site[:3, 3])
            if turn is not None:
                turn.hold(site[:3, 3], held)
        else:
            record.gripper_error_m = placement_error(site[:3, 3], release)
            record.place_drift_m = placement_error(vertices[under], under_seen)
            if record.grasped_vertex is not None:
                held_at = vertices[record.grasped_vertex]
                record.release_error_m = placement_error(held_at, targets.place)
                gap = np.linalg.norm(held_at - site[:3, 3])
                if gap > hold_offset[0] + options.slip_tolerance:
                    grasp_problem.append(
                        f"grasp slipped: the held vertex is {gap:.3f} m from the gripper, "
                        f"{hold_offset[0]:.3f} m at the grasp"
                    )
            scene.cloth.release(event.arm)

    try:
        with timed() as simulating:
            if options.robot_only_transits:
                rest = _execute_beside_cloth(
                    scene, motion, back, on_gripper, on_frame, options, turn
                )
            else:
                rest = _execute_with_cloth(scene, motion, back, on_gripper, on_frame, options, turn)
        record.rest = rest.note()
    finally:
        record.timings.simulation_s += simulating.seconds
    if grasp_problem:
        raise StepFailed(grasp_problem[0])


def _frames(on_frame: Callable[[], None] | None, scene: GarmentScene, robot: Simulation | None):
    """An ``on_frame`` for execution (None without frames); frames of the robot-only scene
    show the arm where it is there."""
    if on_frame is None:
        return None

    def frame(simulation: Simulation) -> None:
        if robot is not None:
            scene.simulation.copy_robot_state(robot)
        on_frame()

    return frame


def _execute_with_cloth(
    scene: GarmentScene,
    motion: PickAndPlace,
    back: MotionPlan,
    on_gripper: GripperCallback,
    on_frame: Callable[[], None] | None,
    options: StepOptions,
    turn: PatchTurn | None = None,
) -> Rest:
    """The whole step in the garment scene: pick and place (holding still before the
    release, :func:`_hold_before_release`), way home, settling (returned)."""
    carry, away = _split_at_release(motion.trajectory)
    run = {
        "on_gripper_event": on_gripper, "on_frame": _frames(on_frame, scene, None),
        "gripper_dwell_s": options.gripper_dwell_s, "start_tolerance": options.tracking_tolerance,
        "contact_period_s": CONTACT_PERIOD_S,
    }  # fmt: skip
    execute_trajectory(
        carry, scene.simulation, **{**run, **carry_frames(run["on_frame"], turn, scene.grasp_site)}
    )
    _hold_before_release(scene, motion.trajectory.gripper_events[1].arm, options)
    for trajectory in (away, back.trajectory):
        execute_trajectory(trajectory, scene.simulation, **run)
    return scene.settle(options.settle_s)


def _split_at_release(trajectory: JointTrajectory) -> tuple[JointTrajectory, JointTrajectory]:
    """A pick and place up to its release (with the grasp's event only) and from there on
    (the release's event at its start)."""
    close, release = trajectory.gripper_events
    carry, away = trajectory.split(release.time)
    carry = JointTrajectory(
        carry.joint_names, carry.times, carry.positions, carry.velocities, (close,)
    )
    away = JointTrajectory(
        away.joint_names, away.times, away.positions, away.velocities,
        (GripperEvent(float(away.times[0]), release.arm, release.action),),
    )  # fmt: skip
    return carry, away


def _hold_before_release(scene: GarmentScene, arm: str, options: StepOptions) -> None:
    """Hold the arm still at the release point for ``options.release_pause_s`` (less once
    the cloth rests), the held part still held, then ease the hold over
    ``options.release_open_s`` (:func:`ease_release`).

    The carry stops at its release point, but the part that hangs from the gripper still
    swings: let go at once, it lands where its swing carries it.
    """
    if options.release_pause_s > 0.0:
        scene.settle(options.release_pause_s)
    if options.release_open_s > 0.0:
        ease_release(scene, arm, options.release_open_s)


def ease_release(scene: GarmentScene, arm: str, seconds: float) -> None:
    """Open the gripper slowly: soften its hold on the cloth over ``seconds`` (simulated).

    A grasp holds its vertices by stiff ``connect`` constraints; letting go at once frees
    the fold's bent crease in one instant and it springs back. Here the constraints' time
    constant grows geometrically, stage by stage (:data:`EASE_STAGE_S`), up to
    :data:`EASE_TIMECONST_S`, the arm still, so that the held vertices drift to where the
    cloth holds them before they are free. The hold stays on (the caller lets go) and the
    constraints' stiffness is restored afterwards for the next grasp.
    """
    model = scene.simulation.model
    names = scene.cloth.garment.grasp_equalities[arm]
    held = [
        e for e in (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, n) for n in names)
        if scene.simulation.data.eq_active[e]
    ]  # fmt: skip
    stages = max(1, int(round(seconds / EASE_STAGE_S)))
    # whole time steps, as evenly as they go
    ends = np.round(np.linspace(0.0, seconds / model.opt.timestep, stages + 1)).astype(int)
    stiff = model.eq_solref[held].copy()
    try:
        for stage, steps in enumerate(np.diff(ends), start=1):
            scale = (EASE_TIMECONST_S / stiff[:, 0]) ** (stage / stages)
            model.eq_solref[held, 0] = stiff[:, 0] * scale
            scene.simulation.step(int(steps))
    finally:
        model.eq_solref[held] = stiff


def _execute_beside_cloth(
    scene: GarmentScene,
    motion: PickAndPlace,
    back: MotionPlan,
    on_gripper: GripperCallback,
    on_frame: Callable[[], None] | None,
    options: StepOptions,
    turn: PatchTurn | None = None,
) -> Rest:
    """The empty-handed motions in the robot-only scene, the carry beside the cloth.

    The way to the grasp and the gripper's closing run in :attr:`GarmentScene.robot_simulation`
    (the resting cloth cannot feel them); the carry, from the grasp to the release, runs in
    the garment scene; once the cloth is let go it settles for as long as the rest of the
    step took before (the gripper opening, the retreat, the way home and the settling; it
    stops once at rest), and the arm opens, retreats and goes home in the robot-only scene.
    Video frames show the arm where it is in either scene. Returns how the cloth's
    settling after the release ended.
    """
    robot = scene.robot_simulation
    close, release = motion.trajectory.gripper_events
    # the release itself happens beside the cloth; the robot-only scene opens the gripper
    pick_and_carry, away = _split_at_release(motion.trajectory)
    to_grasp, carry = pick_and_carry.split(close.time)

    def on_close(event: GripperEvent, simulation: Simulation) -> None:
        scene.simulation.copy_robot_state(robot)
        on_gripper(event, scene.simulation)

    run = {
        "gripper_dwell_s": options.gripper_dwell_s,
        "start_tolerance": options.tracking_tolerance,
        "contact_period_s": CONTACT_PERIOD_S,
    }
    robot.copy_robot_state(scene.simulation)
    execute_trajectory(
        to_grasp, robot, on_gripper_event=on_close, on_frame=_frames(on_frame, scene, robot), **run
    )
    scene.simulation.copy_robot_state(robot)
    carried = JointTrajectory(carry.joint_names, carry.times, carry.positions, carry.velocities)
    frames = carry_frames(_frames(on_frame, scene, None), turn, scene.grasp_site)
    execute_trajectory(carried, scene.simulation, **frames, **run)
    _hold_before_release(scene, release.arm, options)
    on_gripper(release, scene.simulation)
    rest_s = options.gripper_dwell_s + away.duration + back.trajectory.duration + options.settle_s
    rest = scene.settle(min(rest_s, MAX_SETTLE_S))
    robot.copy_robot_state(scene.simulation)
    for trajectory in (away, back.trajectory):
        execute_trajectory(trajectory, robot, on_frame=_frames(on_frame, scene, robot), **run)
    scene.simulation.copy_robot_state(robot)
    return rest


def _first_reachable(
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


def _releases(
    observation: Observation, pick: np.ndarray, place: np.ndarray, options: StepOptions
) -> list[np.ndarray]:
    """Release points (3,) to try in order for a carry from ``pick`` to ``place``, metres.

    First ``options.overfold`` beyond the place, away from the pick, where the overhead view
    sees the garment there (beyond its edge the held part, let go over the table, slides off
    the layers under it: trousers' hems placed on the waistband slid 7 cm on); then the place
    itself (an over-folded release can lie beyond the arm's reach); then the
    ``options.short_releases_m`` short of it (a target at the edge of the reach).
    """
    direction = _horizontal_direction(pick, place)
    releases = [place]
    overfolded = place + options.overfold * direction
    if options.overfold > 0.0 and _on_garment(observation, overfolded):
        releases.insert(0, overfolded)
    return releases + [place - short * direction for short in options.short_releases_m]


def _on_garment(observation: Observation, point: np.ndarray) -> bool:
    """Whether the overhead view sees the garment at the world ``point`` (3,) (False outside
    the image)."""
    u, v, _ = observation.camera.world_to_pixel(np.asarray(point, dtype=float))
    col, row = int(round(float(u))), int(round(float(v)))
    height, width = observation.mask.shape
    return bool(0 <= row < height and 0 <= col < width and observation.mask[row, col])


def _horizontal_direction(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Unit vector (3,) from ``start`` towards ``end`` in the horizontal plane (0 if above)."""
    offset = np.array([end[0] - start[0], end[1] - start[1], 0.0])
    length = float(np.linalg.norm(offset))
    return offset / length if length > 0.0 else offset


def _within_reach(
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
