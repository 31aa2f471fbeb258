"""A fold or flatten step's execution in MuJoCo: the carry, the release, the settling.

:func:`execute_beside_cloth` runs the empty-handed motions in the robot-only scene and the
carry in the garment scene; :func:`execute_with_cloth` runs all of it in the garment scene.
The grasp and the release happen at the trajectory's gripper events (the caller's
``on_gripper``).
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from graphcloth.pipeline.config import StepOptions
from graphcloth.pipeline.patch_turn import PatchTurn, carry_frames
from graphcloth.pipeline.scene import GarmentScene
from planners.motion import (
    GripperEvent,
    JointTrajectory,
    MotionPlan,
    PickAndPlace,
    execute_trajectory,
)
from robots.cloth_disturbances import MAX_SETTLE_S
from robots.execution import GripperCallback
from robots.rest import Rest
from robots.simulation import Simulation

__all__ = [
    "CONTACT_PERIOD_S",
    "EASE_STAGE_S",
    "EASE_TIMECONST_S",
    "ease_release",
    "execute_beside_cloth",
    "execute_with_cloth",
    "split_at_release",
]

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


def execute_with_cloth(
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
    carry, away = split_at_release(motion.trajectory)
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


def split_at_release(trajectory: JointTrajectory) -> tuple[JointTrajectory, JointTrajectory]:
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


def execute_beside_cloth(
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
    pick_and_carry, away = split_at_release(motion.trajectory)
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
