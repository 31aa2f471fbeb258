"""Baxter's joints by name: arms, fingers, grasp frames, and the ready and parked poses.

Plain names and numbers (no Pinocchio or MuJoCo), shared by the Pinocchio model
(:mod:`robots.baxter`) and the MuJoCo model (:mod:`robots.mujoco_baxter`).
"""

from __future__ import annotations

from robots.checks import ArgumentValueError

__all__ = [
    "ARMS",
    "FINGER_OPEN",
    "GRASP_POINT_BEHIND_ENDPOINT",
    "PARKED_POSE",
    "READY_POSE",
    "arm_joint_names",
    "check_arm",
    "finger_joint_names",
    "finger_positions",
    "grasp_frame_name",
]

ARMS: tuple[str, str] = ("left", "right")
_ARM_JOINT_SUFFIXES = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
_FINGER_PREFIX = {"left": "l_gripper", "right": "r_gripper"}

#: Opening of each finger joint when the gripper is fully open (URDF limit), metres.
FINGER_OPEN = 0.020833
#: The grasp point lies this far behind the URDF's ``<arm>_gripper`` endpoint frame, along the
#: approach (z) axis: the centre of the fingertip pads, between the fingertips. Metres.
GRASP_POINT_BEHIND_ENDPOINT = 0.015

#: Ready pose of one arm in front of the robot above the table, elbow up (Baxter SDK's
#: "untucked" pose), ordered as ``arm_joint_names``. Radians.
READY_POSE: dict[str, tuple[float, ...]] = {
    "left": (-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50),
    "right": (0.08, -1.0, 1.19, 1.94, -0.67, 1.03, 0.50),
}
#: Parked pose of an arm that is locked out of the way: turned outwards and hanging at the
#: robot's side, gripper near (x, |y|, z) = (0.06, 0.74, -0.59) m, clear of the table
#: (x >= 0.45 m) and of the other arm's workspace. Radians, ordered as ``arm_joint_names``.
PARKED_POSE: dict[str, tuple[float, ...]] = {
    "left": (0.8, 0.6, 0.0, 0.5, 0.0, 0.5, 0.0),
    "right": (-0.8, 0.6, 0.0, 0.5, 0.0, 0.5, 0.0),
}


def check_arm(arm: str) -> str:
    """``arm`` itself if it is ``"left"`` or ``"right"``; ValueError otherwise."""
    if arm not in ARMS:
        raise ArgumentValueError(f"unknown arm {arm!r}; expected one of {ARMS}")
    return arm


def arm_joint_names(arm: str) -> list[str]:
    """Names of one arm's 7 revolute joints, shoulder to wrist.

    Parameters
    ----------
    arm : {"left", "right"}

    Returns
    -------
    list of str
        ``["<arm>_s0", "<arm>_s1", "<arm>_e0", "<arm>_e1", "<arm>_w0", "<arm>_w1", "<arm>_w2"]``.
    """
    check_arm(arm)
    return [f"{arm}_{suffix}" for suffix in _ARM_JOINT_SUFFIXES]


def finger_joint_names(arm: str) -> list[str]:
    """Names of one gripper's two prismatic finger joints (left finger, right finger)."""
    prefix = _FINGER_PREFIX[check_arm(arm)]
    return [f"{prefix}_l_finger_joint", f"{prefix}_r_finger_joint"]


def finger_positions(opening: float) -> tuple[float, float]:
    """Finger joint positions for a gripper opening.

    Parameters
    ----------
    opening : float
        0 (closed) to 1 (fully open).

    Returns
    -------
    tuple of float
        (left finger, right finger) joint positions in metres; the fingers move symmetrically.
    """
    if not 0.0 <= opening <= 1.0:
        raise ArgumentValueError(f"gripper opening must be within [0, 1], got {opening}")
    return FINGER_OPEN * opening, -FINGER_OPEN * opening


def grasp_frame_name(arm: str) -> str:
    """Name of the frame at the grasp point of one gripper (added to the URDF's frames)."""
    return f"{check_arm(arm)}_grasp_point"
