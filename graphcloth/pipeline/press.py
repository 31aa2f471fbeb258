"""A press of a fold's crease after its release: the closed gripper comes down onto the flap.

Across the 4 cm mesh a fold's crease stands as an arch 3-5 cm high that leans after the release
and pushes or draws the flap along the layer under it (the record's thirteenth and fourteenth
passes). The press: once the held part is let go, the gripper, its fingers still closed,
rises :data:`PRESS_CLEARANCE_M` over the release, moves over the press point (the crease's
top, :func:`crease_top`, or the place), comes straight down until a pad at its fingertips
(:func:`add_press_pads`) lies just above the layer under the place, holds still, and rises
again. The pad is the only part of the robot that touches the cloth, and only on the way
down and in the hold (:func:`pads_touching`); the garment scene's cloth otherwise ignores the
robot (``robot_contact=False``). Off by default (``FoldConfig.press_crease``): it lost on
the tuning seeds, and the arch stands again once the pad rises (the record's eighteenth
pass).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import mujoco
import numpy as np

from graphcloth.pipeline.grasping import MIN_GRASP_HEIGHT
from planners.motion import JointTrajectory, MotionPlanner
from robots.baxter_joints import ARMS, GRASP_POINT_BEHIND_ENDPOINT
from robots.checks import ArgumentValueError
from robots.cloth_model import ROBOTLESS_CONTYPE

__all__ = [
    "PAD_HALF_SIZE",
    "PRESS_CLEARANCE_M",
    "PRESS_SPEED",
    "Press",
    "add_press_pads",
    "crease_top",
    "pad_geom_name",
    "pads_off",
    "pads_touching",
    "plan_press",
]

#: The pad's half sizes (m): a 3 x 3 cm block 3 cm tall about the closed fingertips, tall
#: enough that cloth pushed aside by it slides off its side rather than folding over its top.
PAD_HALF_SIZE = (0.04, 0.04, 0.015)
#: How far the pad reaches past the fingertips (the gripper body's origin) along its axis, m.
PAD_BEYOND_TIPS = 0.004
#: The pad's lowest point below the grasp frame at the press, metres (the frame 1.5 cm behind
#: the fingertips).
PAD_BELOW_FRAME = GRASP_POINT_BEHIND_ENDPOINT + PAD_BEYOND_TIPS
#: The pad's contacts with the cloth: its own (priority over the cloth's), stiff at twice the
#: fold scene's 4 ms time step, so that the arm's stiff drive does not push it through a
#: layer.
PAD_SOLREF = (0.008, 1.0)
#: The pad's sliding friction: low, so that the cloth it pushed aside slides off its sides as
#: it rises instead of rising with it (a sliding friction of 1 lifted the flap 9 cm).
PAD_FRICTION = 0.05
#: The gripper rises this far above the release before it moves over the flap, metres: the
#: arch stands up to 5.3 cm over the table and the pad would push it aside on the way.
PRESS_CLEARANCE_M = 0.06
#: The grasp frame's speed (m/s) and acceleration (m/s^2) on the press's moves.
PRESS_SPEED = 0.1
PRESS_ACCELERATION = 0.5
#: The crease's top is looked for this near the line from the place to the fold line, m.
CREASE_HALF_WIDTH_M = 0.03
#: ... and no nearer the place than this along it, m (about half a mesh edge).
NODE_CLEARANCE_M = 0.02


def pad_geom_name(arm: str) -> str:
    """The press pad's geom on the arm's gripper."""
    return f"{arm}_press_pad"


def add_press_pads(spec: mujoco.MjSpec) -> None:
    """Add a press pad to each gripper of a Baxter spec, in place.

    The pad is a massless box at the fingertips (hidden in geom group 4) that accepts the
    cloth (conaffinity :data:`robots.cloth_model.ROBOTLESS_CONTYPE`) and has no type bit of
    its own: MuJoCo sets up a flex's collisions with the geoms it may meet when it compiles,
    so the pad must meet the cloth in the spec. :func:`pads_off` turns it off in the compiled
    model, and :func:`pads_touching` on for a press.
    """
    for arm in ARMS:
        geom = spec.body(f"{arm}_gripper").add_geom()
        geom.name = pad_geom_name(arm)
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = list(PAD_HALF_SIZE)
        geom.pos = [0.0, 0.0, PAD_BEYOND_TIPS - PAD_HALF_SIZE[2]]
        geom.priority = 1
        geom.solref = list(PAD_SOLREF)
        geom.friction = [PAD_FRICTION, 0.005, 0.0001]
        geom.contype = 0
        geom.conaffinity = ROBOTLESS_CONTYPE
        geom.mass = 0.0
        geom.group = 4


def pads_off(model: mujoco.MjModel) -> None:
    """Let the press pads of a compiled model (:func:`add_press_pads`) touch nothing."""
    for arm in ARMS:
        model.geom_conaffinity[_pad_id(model, arm)] = 0


def _pad_id(model: mujoco.MjModel, arm: str) -> int:
    pad = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, pad_geom_name(arm))
    if pad < 0:
        raise ArgumentValueError(
            f"the model has no press pad for the {arm} arm (add_press_pads builds them)"
        )
    return int(pad)


@contextmanager
def pads_touching(model: mujoco.MjModel, arm: str) -> Iterator[int]:
    """Let the cloth collide with the arm's press pad inside the block (yields its geom id).

    The cloth's flex has contype :data:`robots.cloth_model.ROBOTLESS_CONTYPE`; the pad accepts
    it (conaffinity) and has no type bit of its own, so it meets the cloth and nothing else.
    """
    pad = _pad_id(model, arm)
    model.geom_conaffinity[pad] = ROBOTLESS_CONTYPE
    try:
        yield pad
    finally:
        model.geom_conaffinity[pad] = 0


@dataclass(frozen=True, eq=False)
class Press:
    """A planned press (:func:`plan_press`).

    Attributes
    ----------
    down : JointTrajectory
        From the release: up, over the press point, down onto it (the pad touching).
    up : JointTrajectory
        Straight back up to the clearance height.
    back : JointTrajectory
        Over the release and down to it, the way it came, where the step's retreat starts
        (the pad clear of the cloth).
    point : np.ndarray, shape (3,)
        The grasp frame's lowest point, world, metres.
    """

    down: JointTrajectory
    up: JointTrajectory
    back: JointTrajectory
    point: np.ndarray


def crease_top(
    vertices: np.ndarray,
    pick: np.ndarray,
    release: np.ndarray,
    place: np.ndarray,
    *,
    half_width: float = CREASE_HALF_WIDTH_M,
    short_m: float = NODE_CLEARANCE_M,
) -> np.ndarray:
    """The crease's top a press comes down on: the highest cloth vertex on the flap.

    The flap lies between the fold line (halfway between the pick and the release) and the
    place; the candidates lie within ``half_width`` of that segment, no nearer the place than
    ``short_m`` along it (the node itself is not pressed). The cloth's vertices stand for a
    depth view of the flap without the arm in it.

    Parameters
    ----------
    vertices : np.ndarray, shape (V, 3)
        The cloth's vertices, world, metres.
    pick, release, place : np.ndarray, shape (3,)
        The grasp frame at the pick and at the release, and the place target, metres.
    half_width, short_m : float
        Metres.

    Returns
    -------
    np.ndarray, shape (3,)
        The vertex's position; where no vertex is in the strip, the flap's middle at the
        place's height.
    """
    place = np.asarray(place, dtype=float)
    fold = 0.5 * (np.asarray(pick, float) + np.asarray(release, float))
    towards = fold[:2] - place[:2]
    length = float(np.hypot(*towards))
    if length <= short_m:
        raise ArgumentValueError(
            f"the place lies {length:.3f} m from the fold line: no flap to press"
        )
    towards /= length
    offset = vertices[:, :2] - place[:2]
    along = offset @ towards
    across = np.abs(offset @ np.array([-towards[1], towards[0]]))
    strip = np.flatnonzero((along >= short_m) & (along <= length) & (across <= half_width))
    if len(strip) == 0:
        middle = place.copy()
        middle[:2] += 0.5 * length * towards
        return middle
    return np.array(vertices[strip[np.argmax(vertices[strip, 2])]], dtype=float)


def plan_press(
    planner: MotionPlanner,
    release_q: np.ndarray,
    release: np.ndarray,
    target: np.ndarray,
    under_z: float,
    table_top_z: float,
    *,
    pad_above: float = 0.004,
) -> Press:
    """Plan a press at ``target`` (horizontally) from the arm at the release.

    Parameters
    ----------
    planner : MotionPlanner
        The arm that made the fold.
    release_q : np.ndarray, shape (7,)
        The arm at the release, radians.
    release : np.ndarray, shape (3,)
        The grasp frame at the release, world, metres.
    target : np.ndarray, shape (2,) or (3,)
        Where to press (its x, y; e.g. :func:`crease_top`), world, metres.
    under_z : float
        Height of the surface the step's view saw under the place (the layer the flap is laid
        on), metres.
    table_top_z : float
        Metres; the grasp frame stays :data:`~graphcloth.pipeline.grasping.MIN_GRASP_HEIGHT`
        above it, as at a pick.
    pad_above : float
        The pad's lowest point comes down to this far above ``under_z``, metres (>= 0): on the
        flap's layer, which lies on the seen surface.

    Returns
    -------
    Press

    Raises
    ------
    planners.motion.MotionPlanningError
        A move has no IK solution or collides.
    ValueError
        ``pad_above`` negative.
    """
    if not (np.isfinite(pad_above) and pad_above >= 0.0):
        raise ArgumentValueError(f"pad_above must be >= 0, got {pad_above}")
    release = np.asarray(release, dtype=float)
    target = np.asarray(target, dtype=float)
    point = np.array([target[0], target[1], 0.0])
    point[2] = max(under_z + pad_above + PAD_BELOW_FRAME, table_top_z + MIN_GRASP_HEIGHT)
    high = release[2] + PRESS_CLEARANCE_M
    over_release = np.array([release[0], release[1], high])
    over_point = np.array([point[0], point[1], high])
    across = planner.cartesian_waypoints(release_q, np.array([over_release, over_point]))
    descent = planner.cartesian_path(across[-1], point - over_point)
    # back the way it came, joint for joint: the step's retreat starts at the release
    down = np.vstack([across, descent[1:]])
    up, back = descent[::-1].copy(), across[::-1].copy()

    def timed(path: np.ndarray) -> JointTrajectory:
        return planner.time_path(
            path, through=True, tool_speed=PRESS_SPEED, tool_acceleration=PRESS_ACCELERATION
        )

    return Press(timed(down), timed(up), timed(back), point)
