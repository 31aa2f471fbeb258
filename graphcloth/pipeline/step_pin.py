"""A pinned pull: the other arm holds the garment down behind the pick while one arm pulls.

A flatten pull on a garment lying nearly flat takes up its slack at once and then slides the
garment whole over the table (the trousers' worst tuning steps: the far part moving 0.8-0.9
of the held vertex). Baxter has two arms: the arm not pulling pinches the garment at a point
``behind`` the pick, against the pull's direction, and holds still while the other pulls, so
that the cloth between them stretches rather than the whole garment sliding. The pin arm is
planned first, from where it is (parked) with the pulling arm parked; the pulling arm is then
planned with the pin arm locked where it pins (:func:`robots.baxter.load_baxter`'s
``locked_q``), so that coal checks every configuration of the pull against the pinning arm's
links. After the pull's release the pin lets go, the pulling arm goes home, and the pin arm
retreats straight up and goes home with the pulling arm parked again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graphcloth.pipeline.grasping import grasp_targets
from graphcloth.pipeline.perception import Observation, PerceptionError, surface_point
from planners.motion import JointTrajectory, MotionPlanner
from planners.motion.trajectory import concatenate
from robots.baxter import arm_joint_names, load_baxter
from robots.checks import ArgumentValueError, check_number
from robots.geometry import UP
from robots.scene import Workcell, workcell_obstacles

__all__ = ["PIN_APPROACH_M", "PIN_TURNS_DEG", "PinMotion", "pin_arms", "pin_points", "plan_pin"]

#: The pin arm descends onto its pinch and retreats from it straight, this far, metres.
PIN_APPROACH_M = 0.1
#: The directions a pin is tried in, degrees from straight against the pull, in order: a pin
#: straight behind a pull along the table's depth has the arms' forearms cross (on the tuning
#: seeds closer than about 16 cm the pulling arm's IK converged only into the pinning arm).
PIN_TURNS_DEG = (0.0, 45.0, -45.0, 90.0, -90.0)
#: Where the point ``behind`` the pick lies off the garment (a pull from an edge into the
#: garment), the pin is tried nearer the pick along the same line, down to this share.
PIN_NEAREST_SHARE = 0.5


@dataclass(frozen=True, eq=False)
class PinMotion:
    """The pin arm's motions and the pulling arm's planner beside it.

    Attributes
    ----------
    arm : str
        The pinning arm.
    target : np.ndarray, shape (3,)
        World position of its grasp frame at the pinch, metres.
    q : np.ndarray, shape (7,)
        Its configuration at the pinch, radians.
    to_pin : JointTrajectory
        From where it stands to above the pinch, then straight down onto it.
    away : JointTrajectory
        Straight up from the pinch, then home.
    pull_planner : MotionPlanner
        The pulling arm's planner, the pin arm locked at ``q`` (an obstacle).
    """

    arm: str
    target: np.ndarray
    q: np.ndarray
    to_pin: JointTrajectory
    away: JointTrajectory
    pull_planner: MotionPlanner


def pin_points(
    observation: Observation,
    pick_surface: np.ndarray,
    place_surface: np.ndarray,
    behind_m: float,
    table_top_z: float,
) -> list[np.ndarray]:
    """Where the pin arm's grasp frame may pinch: on the garment ``behind_m`` behind the pick.

    Parameters
    ----------
    observation : Observation
        The view the pull was planned on.
    pick_surface, place_surface : np.ndarray, shape (3,)
        The pull's pick and place surface points, world frame, metres.
    behind_m : float
        Horizontal distance of the pin from the pick (metres, > 0).
    table_top_z : float
        Height of the table top, metres: the pinch goes as deep below the surface as a pull's
        (:func:`~graphcloth.pipeline.grasping.grasp_targets`).

    Returns
    -------
    list of np.ndarray, shape (3,)
        Grasp frame positions to try in order: straight against the pull first, then turned
        from it by each of :data:`PIN_TURNS_DEG` (one pin per direction; where the point lies
        off the garment, the first point on it nearer the pick, down to
        :data:`PIN_NEAREST_SHARE` of ``behind_m``). Empty where the garment has none (the pull
        is not pinned) or the pull has no horizontal direction.
    """
    behind_m = check_number(behind_m, "behind_m", minimum=0.0, low_open=True)
    pick = np.asarray(pick_surface, dtype=float)
    place = np.asarray(place_surface, dtype=float)
    if pick.shape != (3,) or place.shape != (3,) or not np.isfinite([*pick, *place]).all():
        raise ArgumentValueError("pick and place surface points must be finite 3-vectors")
    along = np.array([place[0] - pick[0], place[1] - pick[1]])
    length = float(np.linalg.norm(along))
    if length == 0.0:
        return []
    back = -along / length
    height, width = observation.mask.shape
    pins = []
    for turn in np.radians(PIN_TURNS_DEG):
        cos, sin = np.cos(turn), np.sin(turn)
        direction = np.array([cos * back[0] - sin * back[1], sin * back[0] + cos * back[1], 0.0])
        for share in np.linspace(1.0, PIN_NEAREST_SHARE, 6):
            point = pick + share * behind_m * direction
            col, row = observation.camera.world_to_pixel(point[None, :])[0, :2]
            inside = 0 <= col < width and 0 <= row < height
            if not inside or not observation.mask[int(row), int(col)]:
                continue
            try:
                surface = surface_point(observation, (float(col), float(row)))
            except PerceptionError:
                continue
            pins.append(grasp_targets(surface, surface, table_top_z).pick)
            break
    return pins


def pin_arms(pick: np.ndarray, pin: np.ndarray) -> tuple[str, str]:
    """(pulling arm, pinning arm): the pin arm on its side of the pick (left for the larger
    world y), so that neither arm reaches across the other."""
    return ("right", "left") if pin[1] >= pick[1] else ("left", "right")


def plan_pin(
    planner: MotionPlanner,
    target: np.ndarray,
    *,
    start: np.ndarray,
    home: np.ndarray,
    pull_arm: str,
    workcell: Workcell,
    timeout_s: float,
    seed: int,
) -> PinMotion:
    """Plan the pin arm onto ``target`` and back, and the pulling arm's planner beside it.

    Parameters
    ----------
    planner : MotionPlanner
        The pin arm's planner (the pulling arm parked, as it is while the pin arm moves).
    target : np.ndarray, shape (3,)
        The pinch (:func:`pin_points`), reached top-down, metres.
    start, home : np.ndarray, shape (7,)
        The pin arm's configuration now and where it goes afterwards, radians.
    pull_arm : str
        The other arm, ``"left"`` or ``"right"``.
    workcell : robots.scene.Workcell
        The obstacles of the pulling arm's planner (:func:`robots.scene.workcell_obstacles`).
    timeout_s : float
        OMPL time limit of each transit, seconds.
    seed : int
        Seeds IK and OMPL (the way home: ``seed + 1``).

    Returns
    -------
    PinMotion

    Raises
    ------
    planners.motion.MotionPlanningError
        No collision-free motion onto the pinch or back.
    """
    target = np.asarray(target, dtype=float)
    above = target + PIN_APPROACH_M * UP
    pre = planner.solve_ik(above, q0=planner.robot.neutral(), rng=seed)
    descend = planner.cartesian_path(pre, -PIN_APPROACH_M * UP)
    retreat = planner.cartesian_path(descend[-1], PIN_APPROACH_M * UP)
    to_pre = planner.plan(start, pre, timeout_s=timeout_s, rng=seed)
    back = planner.plan(retreat[-1], home, timeout_s=timeout_s, rng=seed + 1)
    q = np.array(descend[-1], dtype=float)
    pin_arm = planner.robot.arm
    locked = dict(zip(arm_joint_names(pin_arm), q.tolist(), strict=True))
    pull_robot = load_baxter(pull_arm, locked_q=locked).add_obstacles(workcell_obstacles(workcell))
    return PinMotion(
        arm=pin_arm,
        target=target,
        q=q,
        to_pin=concatenate([to_pre.trajectory, planner.time_path(descend, through=True)]),
        away=concatenate([planner.time_path(retreat, through=True), back.trajectory]),
        pull_planner=MotionPlanner(pull_robot),
    )
