"""Baxter as a MuJoCo model, generated from the same URDF as the Pinocchio model.

MuJoCo reads the URDF itself (links, joint axes, limits, damping, inertias, the finger mimic
joints as equality constraints); this module points the URDF's meshes at STL copies in the
cache (:mod:`robots.mesh_cache`), keeps every link as a body (so frames match Pinocchio's),
then adds what the URDF lacks: position actuators, gravity compensation, grasp-point sites
and the collision filter that lets the robot touch the scene but not itself (self-collision
is the motion planner's job, checked with Pinocchio).

The result is an ``mujoco.MjSpec`` that scene code extends with more bodies before compiling.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np

from robots.assets import baxter_assets
from robots.baxter_joints import (
    ARMS,
    FINGER_OPEN,
    GRASP_POINT_BEHIND_ENDPOINT,
    arm_joint_names,
    finger_joint_names,
    grasp_frame_name,
)
from robots.checks import ArgumentValueError
from robots.mesh_cache import cache_dir, converted_mesh

#: Collision bits of the robot's geoms: they collide with scene geoms (MuJoCo's default
#: contype = conaffinity = 1, cloth included) and not with each other.
ROBOT_CONTYPE = 2
ROBOT_CONAFFINITY = 1
#: Geom group of the robot's visual meshes (collision geoms are group 0).
VISUAL_GROUP = 1
TIMESTEP = 0.002


@dataclass(frozen=True)
class ActuatorGains:
    """Position-actuator stiffness per joint group.

    Attributes
    ----------
    shoulder_elbow : float
        s0, s1, e0, e1 (N m / rad).
    wrist : float
        w0, w1, w2 (N m / rad).
    head : float
        head_pan (N m / rad).
    finger : float
        Gripper finger (N / m).
    damping_ratio : float
        Velocity gain set for this damping ratio of each joint's own inertia (1 = critical).
    armature : float
        Rotor inertia added to each arm joint (kg m^2); keeps the stiff wrist stable at the
        2 ms time step.
    """

    shoulder_elbow: float = 1500.0
    wrist: float = 400.0
    head: float = 50.0
    finger: float = 2000.0
    damping_ratio: float = 1.0
    armature: float = 0.01


def grasp_site_name(arm: str) -> str:
    """Name of the MuJoCo site at a gripper's grasp point (same name as Pinocchio's frame)."""
    return grasp_frame_name(arm)


def gripper_actuator_name(arm: str) -> str:
    """Name of the actuator that drives one gripper's fingers (control: finger opening, m)."""
    return f"{arm}_gripper"


def _urdf_for_mujoco(cache: os.PathLike | str | None) -> str:
    """The URDF text with STL meshes from the cache and MuJoCo compiler options."""
    assets = baxter_assets()
    folder = cache_dir(cache)
    tree = ET.parse(assets.urdf)
    root = tree.getroot()
    converted: dict[str, str] = {}
    for mesh in root.iter("mesh"):
        uri = mesh.get("filename")
        if uri not in converted:
            converted[uri] = str(converted_mesh(assets.resolve_mesh(uri), folder))
        mesh.set("filename", converted[uri])
    extension = ET.Element("mujoco")
    ET.SubElement(
        extension,
        "compiler",
        # keep fixed links as bodies (frames as in Pinocchio) and the visual meshes
        fusestatic="false",
        discardvisual="false",
        strippath="false",
        # some URDF link inertias violate the triangle inequality by rounding
        balanceinertia="true",
    )
    root.insert(0, extension)
    return ET.tostring(root, encoding="unicode")


def _robot_bodies(spec: mujoco.MjSpec) -> list[mujoco.MjsBody]:
    return [body for body in spec.bodies if body.name != "world"]


def baxter_spec(
    *, cache: os.PathLike | str | None = None, gains: ActuatorGains | None = None
) -> mujoco.MjSpec:
    """Baxter as an editable MuJoCo spec (not yet compiled).

    Parameters
    ----------
    cache : path, optional
        Folder for the converted meshes (see :func:`robots.mesh_cache.cache_dir`).
    gains : ActuatorGains, optional
        Actuator gains; defaults track smooth trajectories within a few milliradians.

    Returns
    -------
    mujoco.MjSpec
        World = Baxter's base frame. One position actuator per arm joint (named as the joint,
        force limited by the URDF effort) and for ``head_pan``; one per gripper
        (:func:`gripper_actuator_name`, control = left-finger opening in metres, the right
        finger mirrors it by the URDF's mimic constraint); gravity compensated; sites at the
        grasp points (:func:`grasp_site_name`).
    """
    gains = ActuatorGains() if gains is None else gains
    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(cache))
    spec.modelname = "baxter"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    for body in _robot_bodies(spec):
        body.gravcomp = 1.0
    for geom in spec.geoms:
        if geom.contype or geom.conaffinity:
            geom.contype = ROBOT_CONTYPE
            geom.conaffinity = ROBOT_CONAFFINITY
        else:
            geom.group = VISUAL_GROUP
    for arm in ARMS:
        for name in arm_joint_names(arm):
            joint = spec.joint(name)
            joint.armature = gains.armature
            stiffness = gains.wrist if name[-2] == "w" else gains.shoulder_elbow
            _add_position_actuator(spec, name, name, stiffness, gains.damping_ratio)
        finger = finger_joint_names(arm)[0]
        actuator = _add_position_actuator(
            spec, gripper_actuator_name(arm), finger, gains.finger, gains.damping_ratio
        )
        actuator.ctrlrange = [0.0, FINGER_OPEN]
        site = spec.body(f"{arm}_gripper").add_site()
        site.name = grasp_site_name(arm)
        site.pos = [0.0, 0.0, -GRASP_POINT_BEHIND_ENDPOINT]
        site.size = [0.005, 0.005, 0.005]
        site.group = 3
    _add_position_actuator(spec, "head_pan", "head_pan", gains.head, gains.damping_ratio)
    return spec


def _add_position_actuator(
    spec: mujoco.MjSpec, name: str, joint_name: str, stiffness: float, damping_ratio: float
) -> mujoco.MjsActuator:
    joint = spec.joint(joint_name)
    actuator = spec.add_actuator()
    actuator.name = name
    actuator.target = joint_name
    actuator.trntype = mujoco.mjtTrn.mjTRN_JOINT
    actuator.set_to_position(kp=stiffness, dampratio=damping_ratio)
    actuator.ctrlrange = list(joint.range)
    actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    effort = float(joint.actfrcrange[1]) if joint.actfrclimited else 0.0
    if effort > 0.0:
        actuator.forcerange = [-effort, effort]
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    return actuator


def write_mjcf(spec: mujoco.MjSpec, path: os.PathLike | str) -> None:
    """Write a spec as an MJCF file (mesh paths absolute), e.g. to open in MuJoCo's viewer.

    Parameters
    ----------
    spec : mujoco.MjSpec
        From :func:`baxter_spec` or a scene builder.
    path : path
        Output ``.xml`` file.
    """
    spec.compile()
    with open(path, "w", encoding="utf-8") as file:
        file.write(spec.to_xml())


def joint_qpos_indices(model: mujoco.MjModel, names: list[str]) -> np.ndarray:
    """Indices into ``MjData.qpos`` of the named (1-dof) joints, in the given order."""
    indices = []
    for name in names:
        joint_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if joint_id < 0:
            raise ArgumentValueError(f"the MuJoCo model has no joint named {name!r}")
        indices.append(int(model.jnt_qposadr[joint_id]))
    return np.array(indices, dtype=int)
