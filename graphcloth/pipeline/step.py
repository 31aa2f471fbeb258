"""One pick-and-place step of an episode: ground its pixels, plan its motion, execute it.

``pick and place pixels -> surface points (depth) -> grasp targets -> pick_and_place
(:func:`planners.motion.pick_and_place`) + the way home -> MuJoCo execution with the grasp
and release at the gripper events``. The step's record gets its arm, targets, release point,
grasped vertex and the wall time of each stage. Where the carry may end:
:mod:`~graphcloth.pipeline.step_targets`; its execution:
:mod:`~graphcloth.pipeline.step_execution`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from graphcloth.pipeline.config import StepOptions
from graphcloth.pipeline.grasping import grasp_targets
from graphcloth.pipeline.patch_turn import PatchTurn
from graphcloth.pipeline.perception import Observation, PerceptionError, surface_point
from graphcloth.pipeline.results import StepResult
from graphcloth.pipeline.scene import GarmentScene
from graphcloth.pipeline.scoring import placement_error
from graphcloth.pipeline.step_execution import execute_beside_cloth, execute_with_cloth
from graphcloth.pipeline.step_targets import (
    first_reachable,
    horizontal_direction,
    releases_to_try,
    within_reach,
)
from planners.motion import GripperEvent, MotionPlanningError
from planners.task import Step
from planners.timing import timed
from robots.simulation import Simulation

__all__ = ["StepFailed", "StepNotStarted", "run_step"]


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
                place_surface = within_reach(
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
        releases = releases_to_try(observation, targets.pick, targets.place, options)
    record.timings.perception_s += grounding.seconds
    # the arm on the pick's side first; the other one where that one cannot make the carry
    # (a long trousers fold runs the first arm out of collision-free IK near the place)
    arms = (targets.arm, *(arm for arm in scene.planners if arm != targets.arm))
    errors: list[MotionPlanningError] = []
    with timed() as planning:
        for arm in arms:
            planner = scene.planners[arm]
            try:
                motion, release, carry = first_reachable(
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
        beyond = release + carry.slide_back * horizontal_direction(targets.pick, release)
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
                rest = execute_beside_cloth(
                    scene, motion, back, on_gripper, on_frame, options, turn
                )
            else:
                rest = execute_with_cloth(scene, motion, back, on_gripper, on_frame, options, turn)
        record.rest = rest.note()
    finally:
        record.timings.simulation_s += simulating.seconds
    if grasp_problem:
        raise StepFailed(grasp_problem[0])
