"""One bin pick carried out in the simulation, and what it did.

:func:`execute_pick` runs a chosen pick's motion (:mod:`graphcloth.pipeline.bin_motion`) with
the gripper closing and opening at its events: with ``bob_step`` a close on nothing goes lower
and closes again (:mod:`~.bin_bob`); with ``drag_check`` or ``lift_hold_s`` the arm stops at the
end of the lift, the wrist's load and the overhead depth are read (:mod:`~.bin_drag`), and with
``drag_check`` a drag seen lets the item go over the cart; then the carry to the drop-off mat
and the settle. The pick is scored against the simulation: it succeeds when exactly one item
left the cart. The episode (:mod:`graphcloth.pipeline.bin_picking`) chooses the pick; this
module executes and scores it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from graphcloth.pipeline.bin_bob import bob_down
from graphcloth.pipeline.bin_motion import PickMotion
from graphcloth.pipeline.bin_results import PickOutcome
from graphcloth.pipeline.bin_scene import ARM, BinScene
from planners.motion import MotionPlanningError, execute_trajectory
from planners.motion.execute import EXECUTION_START_TOLERANCE
from planners.timing import timed
from robots.rest import Rest

__all__ = ["CARRY_START_TOLERANCE", "execute_pick"]

#: How far the arm may be from the carry's first knot after the lift and the look, rad.
CARRY_START_TOLERANCE = 0.01


def execute_pick(
    scene: BinScene,
    motion: PickMotion,
    outcome: PickOutcome,
    *,
    seed: int,
    looked: tuple[np.ndarray, list[np.ndarray]],
    chosen_box: int,
    released_last: bool,
    on_frame: Callable[[], None] | None = None,
) -> tuple[float, Rest]:
    """Run the pick ``motion`` in ``scene``'s simulation and fill ``outcome`` with what it did.

    Parameters
    ----------
    scene : BinScene
    motion : PickMotion
        The chosen pick's motion (:func:`~graphcloth.pipeline.bin_motion.plan_pick_motion`).
    outcome : PickOutcome
        The pick's record so far; its grasp, lift, drag, release and scoring fields are set
        here (``held_items``, ``removed_items``, ``success``, ``reason``, ...).
    seed : int
        The episode's motion seed (a way home after a release plans with ``seed + 5 k + 3``,
        ``k`` the pick).
    looked : ((H, W) heights, list of (H, W) bool)
        The pick's picture: the heights and each box's pixels (the drag check's before).
    chosen_box : int
        The picked box, an index into ``looked``'s boxes.
    released_last : bool
        The previous pick was let go over the cart: this one carries what it holds whatever
        the drag check sees (one release in a row).
    on_frame : callable, optional
        Called about every 0.2 simulated seconds while the arm moves (video frames).

    Returns
    -------
    simulation_s : float
        Seconds the motion and the settle took to simulate (the step's ``simulation_s``).
    rest : robots.rest.Rest
        How the cloth came to rest after the pick (before the next picture).
    """
    from robots.pile_grasp import close_gripper, open_gripper

    config = scene.config
    before = scene.in_cart()
    on_mat = scene.on_drop_off()
    held: list[tuple[int, ...]] = []
    closed_at: list[np.ndarray] = []  # the cloth's vertices as the fingers closed

    def close() -> tuple[int, ...]:
        closed_at.append(np.concatenate(scene.pile.vertices()))
        outcome.closed_frame_m = [round(float(c), 5) for c in scene.grasp_site()[:3, 3]]
        grasp = close_gripper(scene.pile, ARM, scene.grasp_site(), depth=None)
        held.append(grasp.items)
        return grasp.items

    def on_gripper(event, simulation) -> None:
        if event.action == "close":
            close()
        else:
            open_gripper(scene.pile, event.arm)

    def frame(simulation) -> None:
        on_frame()

    def run(trajectory, tolerance: float = EXECUTION_START_TOLERANCE) -> None:
        execute_trajectory(
            trajectory, scene.simulation, on_gripper_event=on_gripper,
            on_frame=None if on_frame is None else frame, start_tolerance=tolerance,
        )  # fmt: skip

    data = scene.simulation.data
    with timed() as simulating:
        start = data.time
        trajectory, tolerance = motion.trajectory, EXECUTION_START_TOLERANCE
        if config.bob_step is not None:
            approach, trajectory = motion.split_at_close()
            run(approach)
            if not held[-1]:  # the fingers closed fully: lower and close again
                lowest = scene.cart.floor_z + config.lowest_grasp
                bob = bob_down(
                    scene.planner, scene.arm_q, float(scene.grasp_site()[2, 3]), lowest,
                    config.bob_step, run=run, close=close,
                    release=lambda: open_gripper(scene.pile, ARM),
                )  # fmt: skip
                outcome.bobs, outcome.bob_depth_m = bob.closes, round(bob.depth_m, 5)
            # the rest starts where the first close was, up to the arm's tracking lag
            tolerance = CARRY_START_TOLERANCE
        if config.drag_check or config.lift_hold_s > 0.0:
            lift, carry = trajectory.split(motion.lifted_s)
            run(lift, tolerance)
            if config.lift_hold_s > 0.0:  # the arm still, what hangs loosely falls back
                scene.pile.settle(
                    scene.simulation, config.lift_hold_s, rest_speed=1e-12,
                    min_seconds=config.lift_hold_s, air_drag=0.0,
                )  # fmt: skip
            outcome.lifted_items = _came_up(scene, closed_at)
            outcome.lift_load_n = _load(scene)
            # looked at whenever the lift stops (recorded); acted on with drag_check
            seen = bool(held and held[-1]) and _dragged(scene, outcome, looked, chosen_box)
            heavy = config.drag_load is not None and outcome.lift_load_n > config.drag_load
            outcome.heavy = bool(held and held[-1]) and heavy
            seen = seen or outcome.heavy
            # one release in a row: the pick after one carries what it holds (a pair
            # that came up twice is caught together, and releasing it again spends the
            # budget for nothing)
            if config.drag_check and seen and not released_last:
                open_gripper(scene.pile, ARM)
                outcome.released = True
                try:
                    carry = scene.planner.plan(
                        scene.arm_q(), scene.home, timeout_s=config.timeout_s,
                        rng=seed + 5 * outcome.pick + 3,
                    ).trajectory  # fmt: skip
                except MotionPlanningError as error:  # home by way of the release pose
                    outcome.drag["home"] = f"{type(error).__name__}: {error}"
            # the carry starts where the lift stopped, up to the arm's tracking lag under
            # the cloth's pull (a few mrad), not from a fresh start
            run(carry, tolerance=CARRY_START_TOLERANCE)
        else:
            run(trajectory, tolerance)
        outcome.robot_time_s = float(data.time - start)
        scene.pile.settle(scene.simulation, config.settle_s, min_seconds=0.2)
        rest = scene.come_to_rest()
    _score(scene, outcome, list(held[-1]) if held else [], before, on_mat)
    return simulating.seconds, rest


def _score(
    scene: BinScene, outcome: PickOutcome, items: list, before: np.ndarray, on_mat: np.ndarray
) -> None:
    """The pick's result from the simulation: what the fingers held, what left the cart
    (``before``: in the cart before the pick) and reached the mat (``on_mat``: there before)."""
    config = scene.config
    outcome.held_items = items
    outcome.removed_items = [int(i) for i in np.flatnonzero(before & ~scene.in_cart())]
    outcome.delivered_items = [int(i) for i in np.flatnonzero(~on_mat & scene.on_drop_off())]
    outcome.success = len(outcome.removed_items) == 1
    outcome.double = len(items) > 1
    outcome.empty = not items
    if outcome.empty:
        outcome.reason = "empty grasp: no cloth between the fingertip pads"
    elif outcome.released:
        boxes = outcome.drag["dragged"] if outcome.drag else []
        outcome.reason = (
            f"drag seen after the lift (boxes {boxes} emptied; wrist "
            f"{outcome.lift_load_n:.3f} N, limit {config.drag_load}): released into the cart"
        )
    elif not outcome.removed_items:
        outcome.reason = f"items {items} held but none left the cart"
    elif not outcome.success:
        outcome.reason = f"items {outcome.removed_items} left the cart together"


def _dragged(
    scene: BinScene,
    outcome: PickOutcome,
    looked: tuple[np.ndarray, list[np.ndarray]],
    chosen_box: int,
) -> bool:
    """The robot's drag check: the overhead depth after the lift against the pick's
    picture (:func:`graphcloth.pipeline.bin_drag.drag_check`)."""
    from graphcloth.pipeline.bin_drag import drag_check

    config = scene.config
    heights, parts = looked
    after = scene.heights(scene.view())
    check = drag_check(
        heights, after, parts, chosen_box, drop=config.drag_drop,
        share=config.drag_share, min_seen=max(1, config.min_box_px // 2),
    )  # fmt: skip
    outcome.drag = check.to_json()
    with np.errstate(invalid="ignore"):  # the arm and the hanging item, seen higher
        outcome.drag["hanging_px"] = int(np.sum(after > heights + config.drag_drop))
    return check.seen


def _load(scene: BinScene) -> float:
    """The wrist's reading of the hanging cloth's weight, N (:func:`gripper_load`)."""
    import mujoco

    from graphcloth.pipeline.bin_drag import gripper_load

    pile, model = scene.pile, scene.simulation.model
    ids = [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name)
        for cloth in pile.clothes
        for name in cloth.garment.grasp_equalities.get(ARM, ())
    ]
    return round(gripper_load(model, scene.simulation.data, ids), 4)


def _came_up(scene: BinScene, closed_at: list[np.ndarray]) -> list[int]:
    """Ground truth for scoring the drag check (the simulator's, not the robot's): items
    with a tenth of their vertices 3 cm or more above where they were at the (last) close."""
    if not closed_at:
        return []
    now = scene.pile.vertices()
    sizes = np.cumsum([0] + [len(v) for v in now])
    rise = np.concatenate(now)[:, 2] - closed_at[-1][:, 2]
    return [k for k in range(len(now)) if np.mean(rise[sizes[k] : sizes[k + 1]] >= 0.03) >= 0.1]
