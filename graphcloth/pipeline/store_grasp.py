"""One storage attempt's motion: pick the plan's first point, carry, release, go home.

:func:`execute_grasp` plans the pick-and-place with the arm on the item's side (the other arm,
a lower lift, the next yaw where it finds no motion), runs it in MuJoCo with the gripper model
(:func:`robots.pile_grasp.close_gripper`) closing and opening on the trajectory's gripper
events, plans the arm home, lets the pile settle and fills in the attempt's
:class:`~graphcloth.pipeline.store_results.GraspOutcome`: which items were held, stored,
fallen, and the failure's reason. The episode (:mod:`graphcloth.pipeline.storing`) chooses the
point and calls it once an attempt. With ``StoreConfig.hang_view`` the carry stops over the
basket and the held cloth is looked at before the lowering (:mod:`graphcloth.pipeline.store_hang`);
with ``hang_lift`` also right after the lift, over the pick, the rest of the carry set from
what is seen there; ``hang_wait_s`` and ``hang_centre`` wait while the seen cloth moves and
move the release under its centre.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from graphcloth.pipeline.results import StepResult
from graphcloth.pipeline.store_carry import (
    CarryHeights,
    carry_from_lift,
    carry_lifts,
    held_lowest,
    lift_end_time,
    release_motion,
    store_pick_place,
    top_down,
)
from graphcloth.pipeline.store_hang import (
    HANG_VIEW_FLOOR,
    HANG_WAIT_STEP,
    centring_shift,
    held_cloth,
    lift_carry_z,
    seen_release_z,
    still,
)
from graphcloth.pipeline.store_results import GraspOutcome
from graphcloth.pipeline.store_scene import StoreScene
from planners.motion import (
    Carry,
    JointTrajectory,
    MotionPlanningError,
    execute_trajectory,
    pick_and_place,
)
from planners.timing import timed
from robots.execution import EXECUTION_START_TOLERANCE

__all__ = ["execute_grasp"]


def execute_grasp(
    scene: StoreScene,
    pick,
    tip: float,
    heights: dict | None,
    outcome: GraspOutcome,
    record: StepResult,
    *,
    attempt: int,
    seed: int,
    on_frame: Callable[[], None] | None = None,
) -> None:
    """Pick at the plan's first point with the fingertips at world height ``tip``, carry (at
    ``heights[arm]``, or the fixed lift and release), release, go home.

    Parameters
    ----------
    scene : StoreScene
    pick : planners.task.pick.Pick
        The plan's first pick (its ``world`` point, m).
    tip : float
        World height of the fingertips at the grasp, m.
    heights : dict or None
        Per arm, the hanging carry's heights (:func:`store_carry.scene_heights`); None: the
        fixed carry.
    outcome : GraspOutcome
        Filled in: arm, carry, held, stored and fallen items, success, reason, robot time.
    record : StepResult
        Filled in: arm, targets (m) and the motion planning and simulation times (s).
    attempt : int
        The attempt's index ``k``: motion planning is seeded ``seed + 3 k`` (home: ``+ 2``).
    seed : int
        The episode's motion planning seed.
    on_frame : callable, optional
        Called about every 0.2 simulated seconds while the arm moves.
    """
    from robots.pile_grasp import BAXTER_GRIPPER, close_gripper, open_gripper

    config = scene.config
    surface = np.asarray(pick.world, dtype=float)
    # the fingertips' lowest reach came from LOWEST_GRASP_HEIGHT, so the frame is above it
    target = np.array([surface[0], surface[1], tip + BAXTER_GRIPPER.pad_length / 2.0])
    # the arm on the item's side picks it and drops it in its own basket; where that arm
    # finds no motion, the other arm (and its basket) is tried; per arm, a hanging carry whose
    # straight lift finds no motion at any yaw lifts lower, rising in the transit
    first = "left" if target[1] >= 0.0 else "right"
    arms = (first, "left" if first == "right" else "right")
    tried: list[str] = []
    options = [
        (a, lift, yaw)
        for a in arms
        for lift in carry_lifts(
            None if heights is None else heights[a],
            pick_z=float(target[2]),
            lift_height=config.lift_height,
        )  # fmt: skip
        for yaw in config.grasp_yaws
    ]
    hold = False
    for arm, lift, yaw in options:
        release_z = scene.rim_z + config.release_height if lift is None else lift.release_z
        place = np.array([*scene.release_xy(arm), release_z])
        planner = scene.planner(arm)
        carry = Carry(
            "transit", lift_height=config.lift_height, speed=config.carry_speed,
            acceleration=config.carry_acceleration,
        )  # fmt: skip
        try:
            with timed() as planning:
                if heights is None:
                    motion = pick_and_place(
                        planner, top_down(target, yaw), place, start=scene.arm_q(arm),
                        carry=carry, timeout_s=config.timeout_s, rng=seed + 3 * attempt,
                        timing=config.timing,
                    )  # fmt: skip
                else:
                    # with the hang view, a carry that lowers straight down stops over the
                    # basket, the held cloth is looked at and the lowering set from it
                    hold = config.hang_view and lift.touch_z is None
                    motion = store_pick_place(
                        planner, top_down(target, yaw), place, lift,
                        start=scene.arm_q(arm), carry=carry, timeout_s=config.timeout_s,
                        rng=seed + 3 * attempt,
                        sweep=scene.sweep_xy(arm) if lift.touch_z is not None else None,
                        hold=hold,
                    )  # fmt: skip
            break
        except MotionPlanningError as error:
            turned = "free yaw" if yaw is None else f"yaw {np.degrees(yaw):.0f} deg"
            if lift is not None and lift.lift_z is not None:
                turned += f", lift to {lift.lift_z - target[2]:.2f} m"
            tried.append(f"{arm} arm, {turned}: {type(error).__name__}: {error}")
        finally:
            record.timings.motion_planning_s += planning.seconds
    else:
        outcome.reason = "motion planning: " + "; ".join(tried)
        return
    outcome.arm = arm
    if lift is not None:
        outcome.carry = lift.to_json()
    record.arm = arm
    record.pick_target_m, record.place_target_m = target.tolist(), place.tolist()
    record.release_m = place.tolist()
    before, on_table = scene.stored(), ~scene.fallen()
    held: list[tuple[int, ...]] = []

    def on_gripper(event, simulation) -> None:
        if event.action == "close":
            site = scene.grasp_site(event.arm)
            grasp = close_gripper(scene.pile, event.arm, site, depth=None)
            held.append(grasp.items)
            outcome.grasp_height_m = float(site[2, 3] - scene.table_top_z)
            under = _cloth_under(scene.pile, site)
            if under is not None:
                outcome.cloth_under_m = under - scene.table_top_z
            if grasp.top_z is not None:
                outcome.cloth_top_m = float(grasp.top_z - scene.table_top_z)
        else:
            site = scene.grasp_site(event.arm)
            lowest = held_lowest(scene.pile, event.arm)
            if lowest is not None:
                outcome.hung_m = float(site[2, 3] - lowest)
                outcome.held_box_m = _held_box(scene.pile, event.arm)
            open_gripper(scene.pile, event.arm)

    def frame(simulation) -> None:
        on_frame()

    data = scene.simulation.data
    frames = None if on_frame is None else frame
    with timed() as simulating:
        start_time = data.time
        place_q = motion.place_q
        if hold and config.hang_lift:
            # the held cloth looked at right after the straight lift, over the pick: the rest
            # of the carry at the height its seen hang needs
            up, rest = motion.trajectory.split(lift_end_time(motion.trajectory))
            execute_trajectory(up, scene.simulation, on_gripper_event=on_gripper, on_frame=frames)
            rest, lift, place_q, tolerance = _lift_look(
                scene, arm, lift, float(target[2]) + config.lift_height, up, rest, place_q,
                outcome, carry, seed + 3 * attempt, frames,
            )  # fmt: skip
            execute_trajectory(
                rest, scene.simulation, on_frame=frames, start_tolerance=tolerance
            )  # fmt: skip
        else:
            execute_trajectory(
                motion.trajectory, scene.simulation, on_gripper_event=on_gripper, on_frame=frames
            )  # fmt: skip
        if hold:
            release, tolerance = _seen_release(scene, arm, lift, place_q, outcome, carry, frames)
            execute_trajectory(
                release, scene.simulation, on_gripper_event=on_gripper, on_frame=frames,
                start_tolerance=tolerance,
            )  # fmt: skip
        # home from where the arm stopped (its tracking leaves it a little off the plan's
        # end): out of the camera's view before the next look
        with timed() as planning:
            try:
                back = planner.plan(
                    scene.arm_q(arm), scene.home[arm], timeout_s=config.timeout_s,
                    rng=seed + 3 * attempt + 2,
                )  # fmt: skip
            except MotionPlanningError as error:
                back, outcome.home_failure = None, f"{type(error).__name__}: {error}"
        record.timings.motion_planning_s += planning.seconds
        if back is not None:
            execute_trajectory(back.trajectory, scene.simulation, on_frame=frames)
        outcome.robot_time_s = float(data.time - start_time)
        scene.pile.settle(scene.simulation, config.settle_s, min_seconds=0.2)
    record.timings.simulation_s += simulating.seconds - planning.seconds
    items = list(held[0]) if held else []
    outcome.held_items = items
    outcome.stored_items = [int(i) for i in np.flatnonzero(scene.stored() & ~before)]
    outcome.fallen_items = [int(i) for i in np.flatnonzero(scene.fallen() & on_table)]
    outcome.success = bool(outcome.stored_items)
    outcome.empty = not items
    outcome.double = len(items) > 1
    outcome.wrong_item = bool(items) and outcome.intended_item not in items
    record.placed_correctly = outcome.success
    if outcome.empty:
        outcome.reason = "empty grasp: no cloth between the fingertip pads"
        if outcome.cloth_under_m is not None:
            gap = outcome.fingertips_m - outcome.cloth_under_m
            outcome.reason += f"; the cloth under them lay {gap:.3f} m below the planned fingertips"
    elif not outcome.success:
        outcome.reason = f"items {items} held but none ended in the basket"
    if outcome.fallen_items:
        fell = f"items {outcome.fallen_items} fell off the table onto the floor"
        outcome.reason = fell if outcome.reason is None else f"{outcome.reason}; {fell}"


def _start_tolerance(scene: StoreScene, arm: str, planned: np.ndarray) -> float:
    """The start tolerance (rad) to run a motion planned from ``planned`` (rad, (7,)) with:
    the arm's tracking leaves it a little off a plan's end."""
    offset = float(np.abs(scene.arm_q(arm) - np.asarray(planned, dtype=float)).max())
    return max(EXECUTION_START_TOLERANCE, offset + 1e-6)


def _look(
    scene: StoreScene, arm: str, floor_z: float, planned: np.ndarray, joints, frames
) -> np.ndarray:
    """The held cloth seen by the hang view (:func:`store_hang.held_cloth` over ``floor_z``,
    world m), with ``StoreConfig.hang_wait_s``: looked at again every
    :data:`~graphcloth.pipeline.store_hang.HANG_WAIT_STEP` simulated s, the arm held still at
    ``planned`` (rad, its plan's end; ``joints`` its joint names), while it still moves
    (:func:`store_hang.still`), up to that wait; the last look's points, (N, 3)."""

    def seen() -> np.ndarray:
        view = scene.hang_view(arm)
        grasp = scene.grasp_site(arm)[:3, 3]
        return held_cloth(view.camera.depth_to_points(view.depth), grasp, floor_z)

    planned = np.asarray(planned, dtype=float)
    still_arm = np.zeros((2, len(planned)))
    hold = JointTrajectory(joints, [0.0, HANG_WAIT_STEP], [planned, planned], still_arm)
    cloth = seen()
    waited = 0.0
    while waited + HANG_WAIT_STEP <= scene.config.hang_wait_s + 1e-9:
        execute_trajectory(
            hold, scene.simulation, on_frame=frames,
            start_tolerance=_start_tolerance(scene, arm, planned),
        )  # fmt: skip
        waited += HANG_WAIT_STEP
        before, cloth = cloth, seen()
        if still(before, cloth):
            break
    return cloth


def _lift_look(
    scene: StoreScene, arm: str, lift, lowest_z: float, up: JointTrajectory,
    rest: JointTrajectory, place_q: np.ndarray, outcome: GraspOutcome, carry: Carry,
    rng: int, frames,
) -> tuple[JointTrajectory, CarryHeights, np.ndarray, float]:  # fmt: skip
    """After the straight lift (``up`` run), the hang view's lowest cloth hanging clear of the
    pile (over ``lift.pile_z``, the pile seen around the pick before the grasp) sets the
    carry height (:func:`store_hang.lift_carry_z`) and the release planned under it; the
    rest of the carry is planned from the lift's end at that height
    (:func:`store_carry.carry_from_lift`). Where it differs from the planned carry by less
    than 1 cm, or the new one finds no motion, the planned ``rest`` stays (and its
    ``place_q``). Returns the rest to run, its carry heights, the configuration over the
    release (rad) and the start tolerance (rad) to run the rest with; ``outcome.carry``
    records the hang seen (``lift_hang``) and the heights."""
    config = scene.config
    lift_q = np.array(up.positions[-1], dtype=float)
    resting_z = lift.pile_z
    cloth = _look(scene, arm, resting_z + HANG_VIEW_FLOOR, lift_q, up.joint_names, frames)
    grasp = scene.grasp_site(arm)[:3, 3]
    bottom = float(cloth[:, 2].min()) if len(cloth) else None
    grasp_z = float(grasp[2])
    carry_z, hang = lift_carry_z(
        bottom, grasp_z=grasp_z, resting_z=resting_z, rim_z=scene.rim_z,
        clearance=config.carry_clearance,
        lowest_z=min(lowest_z, scene.table_top_z + config.highest_carry),
        highest_z=scene.table_top_z + config.highest_carry,
    )  # fmt: skip
    planned = replace(lift, lift_hang=hang)
    outcome.carry = planned.to_json()
    if abs(carry_z - lift.carry_z) < 0.01:
        return rest, planned, place_q, _start_tolerance(scene, arm, lift_q)
    length = lift.hang if hang is None else hang
    release_z = min(lift.contents_z + max(length, config.release_clearance), carry_z - 0.05)
    heights = replace(planned, carry_z=carry_z, release_z=release_z, lift_z=None)
    try:
        moved, over = carry_from_lift(
            scene.planner(arm), lift_q, scene.release_xy(arm), heights, carry=carry,
            timeout_s=config.timeout_s, rng=rng,
        )  # fmt: skip
    except MotionPlanningError:
        return rest, planned, place_q, _start_tolerance(scene, arm, lift_q)
    outcome.carry = heights.to_json()
    return moved, heights, over, _start_tolerance(scene, arm, lift_q)


def _seen_release(
    scene: StoreScene, arm: str, lift, planned: np.ndarray, outcome: GraspOutcome, carry: Carry,
    frames=None,
) -> tuple[JointTrajectory, float]:  # fmt: skip
    """The release of a carry held over the basket, and the start tolerance (rad) to run it
    with: the hang view's lowest cloth under the fingers sets the lowering
    (:func:`store_hang.seen_release_z`; the planned release where nothing is seen or the seen
    one finds no straight line); ``outcome.carry`` records it. It starts where the arm is,
    or, where the arm's tracking has left it past a joint limit (held-out pile 661), at the
    planned configuration over the basket (``planned``), the arm that far from it."""
    planner = scene.planner(arm)
    floor = max(scene.rim_z, lift.contents_z) + HANG_VIEW_FLOOR
    # with hang_wait_s, looked at again while the cloth still swings
    cloth = _look(scene, arm, floor, planned, planner.robot.joint_names, frames)
    grasp = scene.grasp_site(arm)[:3, 3]
    bottom = float(cloth[:, 2].min()) if len(cloth) else None
    release_z, hang = seen_release_z(
        bottom, grasp_z=float(grasp[2]), contents_z=lift.contents_z,
        lowest_release=scene.config.release_clearance, planned_z=lift.release_z,
    )  # fmt: skip
    start, tolerance = scene.arm_q(arm), EXECUTION_START_TOLERANCE
    try:
        planner.check_start(start)
    except MotionPlanningError:
        tolerance = max(tolerance, float(np.abs(start - planned).max()) + 1e-6)
        start = planned
    shift = centring_shift(cloth, grasp) if scene.config.hang_centre else np.zeros(2)
    try:
        motion = release_motion(planner, start, float(grasp[2]) - release_z, carry, shift=shift)
    except MotionPlanningError:
        shift = np.zeros(2)
        try:
            motion = release_motion(planner, start, float(grasp[2]) - release_z, carry)
        except MotionPlanningError:
            release_z, hang = lift.release_z, None
            drop = max(float(grasp[2]) - release_z, 0.0)
            motion = release_motion(planner, start, drop, carry)
    moved = tuple(shift.tolist()) if scene.config.hang_centre else None
    outcome.carry = replace(lift, release_z=release_z, seen_hang=hang, centre_shift=moved).to_json()
    return motion, tolerance


def _held_box(pile, arm: str) -> list[float]:
    """World (x min, y min, x max, y max) of the vertices of the items ``arm`` holds, m (the
    simulation's record of where the held cloth is at the open, not used to move)."""
    held = np.concatenate(
        [v for v, cloth in zip(pile.vertices(), pile.clothes, strict=True) if cloth.grasped(arm)]
    )
    return [round(float(c), 4) for c in (*held[:, :2].min(axis=0), *held[:, :2].max(axis=0))]


def _cloth_under(pile, site: np.ndarray) -> float | None:
    """World height (m) of the highest cloth under the open pads' footprint (any height;
    grown by the cloth's 3 mm radius), None where no cloth lies under them. The cloth is its
    surface, as :func:`robots.pile_grasp.close_gripper` sees it (mesh edges are longer than
    the pads are wide)."""
    from robots.pile_grasp import BAXTER_GRIPPER, surface_points

    points = np.concatenate(
        [
            surface_points(v, cloth.garment.triangles)[0]
            for v, cloth in zip(pile.vertices(), pile.clothes, strict=True)
        ]
    )
    local = (points - site[:3, 3]) @ site[:3, :3]
    half = np.array([BAXTER_GRIPPER.pad_width, BAXTER_GRIPPER.opening]) / 2.0 + 0.003
    under = np.all(np.abs(local[:, :2]) <= half, axis=1)
    return float(points[under, 2].max()) if under.any() else None
