"""One bin pick carried out in the simulation, and what it did.

:func:`execute_pick` runs a chosen pick's motion (:mod:`graphcloth.pipeline.bin_motion`) with
the gripper closing and opening at its events: with ``bob_step`` a close on nothing goes lower
and closes again (:mod:`~.bin_bob`); then the lift, the carry to the drop-off mat and the
settle. The pick is scored against the simulation: it succeeds when exactly one item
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
from planners.motion import execute_trajectory
from planners.motion.execute import EXECUTION_START_TOLERANCE
from planners.timing import timed
from robots.rest import Rest

__all__ = ["CARRY_START_TOLERANCE", "execute_pick"]

#: How far the arm may be from the rest of the cycle's first knot after the bobs, rad.
CARRY_START_TOLERANCE = 0.01


def execute_pick(
    scene: BinScene,
    motion: PickMotion,
    outcome: PickOutcome,
    *,
    on_frame: Callable[[], None] | None = None,
) -> tuple[float, Rest]:
    """Run the pick ``motion`` in ``scene``'s simulation and fill ``outcome`` with what it did.

    Parameters
    ----------
    scene : BinScene
    motion : PickMotion
        The chosen pick's motion (:func:`~graphcloth.pipeline.bin_motion.plan_pick_motion`).
    outcome : PickOutcome
        The pick's record so far; its grasp, bob and scoring fields are set here
        (``held_items``, ``removed_items``, ``success``, ``reason``, ...).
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

    def close() -> tuple[int, ...]:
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
    outcome.held_items = items
    outcome.removed_items = [int(i) for i in np.flatnonzero(before & ~scene.in_cart())]
    outcome.delivered_items = [int(i) for i in np.flatnonzero(~on_mat & scene.on_drop_off())]
    outcome.success = len(outcome.removed_items) == 1
    outcome.double = len(items) > 1
    outcome.empty = not items
    if outcome.empty:
        outcome.reason = "empty grasp: no cloth between the fingertip pads"
    elif not outcome.removed_items:
        outcome.reason = f"items {items} held but none left the cart"
    elif not outcome.success:
        outcome.reason = f"items {outcome.removed_items} left the cart together"
