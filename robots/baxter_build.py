"""Building Baxter's whole-robot Pinocchio models from example-robot-data's URDF and SRDF: the
grasp frames, the configuration locked joints are held at, and the collision pairs kept once
joints are locked. :func:`robots.baxter.load_baxter` assembles a :class:`~robots.baxter.BaxterModel`
from these."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from robots.assets import baxter_assets
from robots.baxter_joints import (
    ARMS,
    GRASP_POINT_BEHIND_ENDPOINT,
    PARKED_POSE,
    READY_POSE,
    arm_joint_names,
    finger_joint_names,
    finger_positions,
    grasp_frame_name,
)
from robots.checks import ArgumentValueError, check_choice

#: Where the finger's own mesh ends along the finger (``extended_narrow.DAE``'s bounds in the
#: finger link's frame, z from 0 to 0.1120 m; the fingertip pad is a separate link below).
FINGER_MESH_END = 0.1120

#: The URDF's collision box of each finger body: (half sides, m), its centre 0.0615 m along the
#: finger, so its far end at 0.11785 m, 5.85 mm past the finger's mesh and 1.65 mm past the
#: fingertip pad's cylinder (the lowest point of the real finger).
URDF_FINGER_BOX = (0.005, 0.00675, 0.05635)

#: The finger collision boxes: ``"urdf"`` as written, ``"mesh"`` trimmed to the finger's mesh.
FINGER_BOXES = ("urdf", "mesh")


def add_grasp_frames(model: pin.Model) -> None:
    """Add each arm's grasp frame, ``GRASP_POINT_BEHIND_ENDPOINT`` behind its gripper's
    endpoint, to ``model``."""
    for arm in ARMS:
        endpoint = model.getFrameId(f"{arm}_gripper")
        parent = model.frames[endpoint]
        offset = pin.SE3(np.eye(3), np.array([0.0, 0.0, -GRASP_POINT_BEHIND_ENDPOINT]))
        model.addFrame(
            pin.Frame(
                grasp_frame_name(arm),
                parent.parentJoint,
                endpoint,
                parent.placement * offset,
                pin.FrameType.OP_FRAME,
            )
        )


def default_full_configuration(model: pin.Model, moving_arm: str | None) -> np.ndarray:
    """Head straight, grippers open; the moving arm (or both) ready, any other arm parked."""
    q = pin.neutral(model)
    for arm in ARMS:
        pose = READY_POSE[arm] if moving_arm in (None, arm) else PARKED_POSE[arm]
        for name, value in zip(arm_joint_names(arm), pose, strict=True):
            q[model.joints[model.getJointId(name)].idx_q] = value
        for name, value in zip(finger_joint_names(arm), finger_positions(1.0), strict=True):
            q[model.joints[model.getJointId(name)].idx_q] = value
    return q


def full_configuration(
    model: pin.Model,
    moving_arm: str | None,
    locked_q: Mapping[str, float] | np.ndarray | Sequence[float] | None,
) -> np.ndarray:
    """The whole robot's configuration (``model.nq``,) that :func:`robots.baxter.load_baxter`
    locks joints at: the defaults, overridden by ``locked_q`` (checked: names, shape, limits)."""
    q = default_full_configuration(model, moving_arm)
    if locked_q is None:
        pass
    elif isinstance(locked_q, Mapping):
        for name, value in locked_q.items():
            if not model.existJointName(name) or model.getJointId(name) == 0:
                raise ArgumentValueError(f"locked_q names unknown joint {name!r}")
            q[model.joints[model.getJointId(name)].idx_q] = float(value)
    else:
        given = np.asarray(locked_q, dtype=float)
        if given.shape != (model.nq,):
            raise ArgumentValueError(
                f"locked_q must be a joint vector of shape ({model.nq},) for the whole robot, "
                f"got shape {given.shape}"
            )
        q = given.copy()
    if not np.all(np.isfinite(q)):
        raise ArgumentValueError("locked_q contains non-finite values")
    outside = (q < model.lowerPositionLimit - 1e-9) | (q > model.upperPositionLimit + 1e-9)
    if np.any(outside):
        names = [model.names[int(i) + 1] for i in np.flatnonzero(outside)]
        raise ArgumentValueError(f"locked_q is outside the joint limits for {names}")
    return q


def moving_geometries(geometry_model: pin.GeometryModel) -> set[int]:
    """Indices of geometries attached to a joint (not to the fixed world)."""
    return {i for i, g in enumerate(geometry_model.geometryObjects) if g.parentJoint != 0}


def keep_pairs_with_moving(geometry_model: pin.GeometryModel, pairs: set[tuple[str, str]]):
    """Set the collision pairs to those of ``pairs`` with at least one moving geometry."""
    geometry_model.removeAllCollisionPairs()
    moving = moving_geometries(geometry_model)
    for first, second in sorted(pairs):
        i = geometry_model.getGeometryId(first)
        j = geometry_model.getGeometryId(second)
        if i in moving or j in moving:
            geometry_model.addCollisionPair(pin.CollisionPair(min(i, j), max(i, j)))


def pair_names(geometry_model: pin.GeometryModel) -> set[tuple[str, str]]:
    """The geometry names of each collision pair of ``geometry_model``."""
    objects = geometry_model.geometryObjects
    return {(objects[p.first].name, objects[p.second].name) for p in geometry_model.collisionPairs}


def trim_finger_boxes(collision: pin.GeometryModel) -> None:
    """Shorten each finger body's collision box (``?_gripper_?_finger_0``) to end where the
    finger's mesh ends (:data:`FINGER_MESH_END`), the near end kept.

    The URDF's box reaches 1.65 mm below the fingertip pads, so top-down the box, not the pads,
    meets a surface first; trimmed, the pads (their cylinders) are the lowest geometry, as on
    the real gripper. ``collision`` is the whole robot's, before joints are locked (the boxes'
    placements relative to their finger joints).
    """
    import coal

    names = [f"{side}_gripper_{finger}_finger_0" for side in "lr" for finger in "lr"]
    for name in names:
        if not collision.existGeometryName(name):
            raise ArgumentValueError(f"the collision model has no finger box {name!r}")
        geometry = collision.geometryObjects[collision.getGeometryId(name)]
        half = np.asarray(geometry.geometry.halfSide, dtype=np.float64)
        if not np.allclose(half, URDF_FINGER_BOX, atol=1e-6):
            raise ArgumentValueError(f"{name} is not the URDF's finger box: half sides {half}")
        axis = geometry.placement.rotation[:, 2]  # the box's z: along the finger, to its tip
        far_end = float(geometry.placement.translation @ axis) + half[2]
        excess = far_end - FINGER_MESH_END
        if not 0.0 < excess < half[2]:
            raise ArgumentValueError(f"{name} ends at {far_end} m, not past the finger's mesh")
        placement = pin.SE3(geometry.placement)
        placement.translation = placement.translation - axis * excess / 2.0
        geometry.placement = placement
        geometry.geometry = coal.Box(*(2.0 * half[:2]), 2.0 * half[2] - excess)


def build_full_models(
    with_visuals: bool, finger_boxes: str = "mesh"
) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel | None]:
    """The whole robot from the URDF: the model with grasp frames, the collision model with
    every pair but the SRDF's disabled ones (its finger boxes as ``finger_boxes`` says,
    :data:`FINGER_BOXES`), and the visual model (None unless asked)."""
    check_choice(finger_boxes, "finger_boxes", FINGER_BOXES)
    assets = baxter_assets()
    urdf = str(assets.urdf)
    package_dirs = [str(assets.package_dir)]
    model = pin.buildModelFromUrdf(urdf)
    add_grasp_frames(model)
    collision = pin.buildGeomFromUrdf(model, urdf, pin.COLLISION, package_dirs=package_dirs)
    collision.addAllCollisionPairs()
    pin.removeCollisionPairs(model, collision, str(assets.srdf))
    if finger_boxes == "mesh":
        trim_finger_boxes(collision)
    visual = (
        pin.buildGeomFromUrdf(model, urdf, pin.VISUAL, package_dirs=package_dirs)
        if with_visuals
        else None
    )
    return model, collision, visual
