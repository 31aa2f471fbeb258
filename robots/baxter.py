"""Baxter as a Pinocchio model: kinematics, joint limits, collision geometry, one arm at a time.

The model is built from example-robot-data's ``baxter.urdf``; the collision model keeps the
URDF's collision geometry (primitives for the arms, meshes for torso and pedestal) with the
SRDF's disabled pairs removed. Following Pinocchio's model/data split, a :class:`BaxterModel`
is a frozen description; mutable work buffers come from :meth:`BaxterModel.create_data`.

World frame = the URDF's base frame (torso origin), metres. Joint names and poses live in
:mod:`robots.baxter_joints` and are importable from here as well.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.baxter_build import (
    build_full_models,
    full_configuration,
    keep_pairs_with_moving,
    moving_geometries,
    pair_names,
)
from robots.baxter_joints import (
    ARMS,
    FINGER_OPEN,
    GRASP_POINT_BEHIND_ENDPOINT,
    PARKED_POSE,
    READY_POSE,
    arm_joint_names,
    check_arm,
    finger_joint_names,
    finger_positions,
    grasp_frame_name,
)
from robots.checks import ArgumentTypeError, ArgumentValueError, as_generator, check_number
from robots.obstacles import Obstacle

__all__ = [
    "ARMS",
    "FINGER_OPEN",
    "GRASP_POINT_BEHIND_ENDPOINT",
    "PARKED_POSE",
    "READY_POSE",
    "BaxterModel",
    "arm_joint_names",
    "finger_joint_names",
    "finger_positions",
    "grasp_frame_name",
    "load_baxter",
]


@dataclass(frozen=True)
class BaxterModel:
    """A frozen description of Baxter (whole robot or one arm) for kinematics and collisions.

    Attributes
    ----------
    model : pin.Model
        Kinematic model; for an arm model, only that arm's 7 joints are free.
    collision_model : pin.GeometryModel
        Collision geometry and the pairs to check: SRDF-disabled pairs removed, pairs between two
        fixed (or locked) bodies removed, scene obstacles paired with every moving body.
    visual_model : pin.GeometryModel or None
        Visual meshes, when loaded (``load_baxter(..., with_visuals=True)``).
    arm : str or None
        ``"left"`` / ``"right"`` for an arm model, None for the whole robot.
    reference_q : np.ndarray, shape (19,)
        Whole-robot configuration that locked joints are held at (radians / metres).
    full_joint_names : tuple of str
        The whole robot's 19 joints, in the order of ``reference_q`` (URDF order).
    joint_names : list of str
        Free joints in configuration-vector order.
    lower, upper : np.ndarray, shape (nq,)
        Position limits (radians, metres for fingers).
    velocity_limit : np.ndarray, shape (nq,)
        Rad/s (m/s for fingers).
    effort_limit : np.ndarray, shape (nq,)
        N m (N for fingers).
    obstacles : tuple of robots.obstacles.Obstacle
        The scene obstacles added with :meth:`add_obstacles`, in order (the description the
        MuJoCo scene is built from as well).
    """

    model: pin.Model
    collision_model: pin.GeometryModel
    visual_model: pin.GeometryModel | None
    arm: str | None
    reference_q: np.ndarray
    full_joint_names: tuple[str, ...]
    joint_names: list[str]
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    effort_limit: np.ndarray
    obstacles: tuple[Obstacle, ...] = ()

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """Names of :attr:`obstacles`, in order."""
        return tuple(obstacle.name for obstacle in self.obstacles)

    @property
    def nq(self) -> int:
        """Length of a configuration vector."""
        return self.model.nq

    def grasp_frame(self, arm: str) -> int:
        """Frame id of one gripper's grasp point, between the fingertip pads.

        The frame's z axis is the approach direction (out of the gripper), its y axis points
        from the right finger to the left finger (the closing direction).
        """
        return self.model.getFrameId(grasp_frame_name(arm))

    def neutral(self) -> np.ndarray:
        """The reference configuration restricted to the free joints (collision-free).

        Whole robot: both arms in :data:`READY_POSE`, head straight, grippers open. Arm model:
        that arm in its ready pose (the other arm stays where ``locked_q`` put it).
        """
        return self.to_model_q(self.reference_q)

    def create_data(self) -> tuple[pin.Data, pin.GeometryData]:
        """Fresh work buffers for this model: kinematics data and collision data."""
        return self.model.createData(), pin.GeometryData(self.collision_model)

    def check_q(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Return ``q`` as a float64 vector after checking its length and finiteness.

        Raises
        ------
        TypeError
            If ``q`` is not numbers (a string, a mapping, ...).
        ValueError
            If ``q`` has the wrong shape or holds NaN / inf.
        """
        if isinstance(q, str | bytes | dict):
            raise ArgumentTypeError(
                f"configuration must be {self.nq} numbers, got {type(q).__name__}"
            )
        try:
            vector = np.asarray(q, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ArgumentTypeError(
                f"configuration must be {self.nq} numbers, got {q!r}"
            ) from error
        if vector.shape != (self.nq,):
            raise ArgumentValueError(
                f"configuration must have shape ({self.nq},) for joints {self.joint_names}, "
                f"got shape {vector.shape}"
            )
        if not np.all(np.isfinite(vector)):
            raise ArgumentValueError("configuration contains non-finite values")
        return vector

    def within_limits(self, q: np.ndarray | Sequence[float], tol: float = 1e-9) -> bool:
        """Whether ``q`` respects the position limits (within ``tol``)."""
        vector = self.check_q(q)
        return bool(np.all(vector >= self.lower - tol) and np.all(vector <= self.upper + tol))

    def random_configuration(self, rng: np.random.Generator | int) -> np.ndarray:
        """A configuration drawn uniformly within the position limits.

        Parameters
        ----------
        rng : numpy.random.Generator or int
            Generator, or a non-negative seed for a new one (see
            :func:`robots.checks.as_generator`).
        """
        generator = as_generator(rng, name="random_configuration")
        return generator.uniform(self.lower, self.upper)

    def to_full_q(self, q: np.ndarray | Sequence[float]) -> np.ndarray:
        """Whole-robot configuration (19 joints) with the free joints set from ``q``."""
        vector = self.check_q(q)
        if self.arm is None:
            return vector.copy()
        full = self.reference_q.copy()
        full[self._full_indices()] = vector
        return full

    def to_model_q(self, full_q: np.ndarray | Sequence[float]) -> np.ndarray:
        """The free joints' values taken from a whole-robot configuration (19 joints)."""
        full = np.asarray(full_q, dtype=np.float64)
        if full.shape != self.reference_q.shape:
            raise ArgumentValueError(
                f"whole-robot configuration must have shape {self.reference_q.shape}, "
                f"got shape {full.shape}"
            )
        if self.arm is None:
            return full.copy()
        return full[self._full_indices()]

    def to_dict(self, q: np.ndarray | Sequence[float]) -> dict[str, float]:
        """Joint name -> value for a configuration of this model."""
        vector = self.check_q(q)
        return {name: float(value) for name, value in zip(self.joint_names, vector, strict=True)}

    def from_dict(self, values: Mapping[str, float]) -> np.ndarray:
        """Configuration vector from joint name -> value; every free joint must be given."""
        missing = [name for name in self.joint_names if name not in values]
        unknown = [name for name in values if name not in self.joint_names]
        if missing or unknown:
            raise ArgumentValueError(f"joint values: missing {missing}, unknown {unknown}")
        return np.array([check_number(values[name], name) for name in self.joint_names])

    def _full_indices(self) -> np.ndarray:
        return np.array([self.full_joint_names.index(name) for name in self.joint_names])

    def resolve_arm(self, arm: str | None) -> str:
        """The arm a call refers to: ``arm`` if given, else this model's arm."""
        if arm is None:
            if self.arm is None:
                raise ArgumentValueError("the whole-robot model needs arm='left' or arm='right'")
            return self.arm
        return check_arm(arm)

    def forward_kinematics(
        self,
        q: np.ndarray | Sequence[float],
        arm: str | None = None,
        data: pin.Data | None = None,
    ) -> np.ndarray:
        """Pose of a gripper's grasp frame in the world (= base) frame.

        Parameters
        ----------
        q : array_like, shape (nq,)
            Configuration of this model (radians / metres).
        arm : {"left", "right"}, optional
            Which gripper; defaults to this model's arm (required for the whole robot).
        data : pin.Data, optional
            Work buffer from :meth:`create_data` (avoids an allocation per call).

        Returns
        -------
        np.ndarray, shape (4, 4)
            Homogeneous transform, float64, metres.
        """
        frame = self.grasp_frame(self.resolve_arm(arm))
        vector = self.check_q(q)
        work = self.model.createData() if data is None else data
        pin.forwardKinematics(self.model, work, vector)
        return pin.updateFramePlacement(self.model, work, frame).homogeneous.copy()

    def in_collision(
        self,
        q: np.ndarray | Sequence[float],
        data: tuple[pin.Data, pin.GeometryData] | None = None,
    ) -> bool:
        """Whether any checked pair (self-collision or robot vs. obstacle) is in contact at ``q``.

        Parameters
        ----------
        q : array_like, shape (nq,)
        data : tuple of (pin.Data, pin.GeometryData), optional
            Work buffers from :meth:`create_data`.
        """
        vector = self.check_q(q)
        model_data, geometry_data = self.create_data() if data is None else data
        return bool(
            pin.computeCollisions(
                self.model, model_data, self.collision_model, geometry_data, vector, True
            )
        )

    def colliding_pairs(self, q: np.ndarray | Sequence[float]) -> list[tuple[str, str]]:
        """Names of the geometry pairs in contact at ``q`` (for diagnosis)."""
        vector = self.check_q(q)
        model_data, geometry_data = self.create_data()
        pin.computeCollisions(
            self.model, model_data, self.collision_model, geometry_data, vector, False
        )
        objects = self.collision_model.geometryObjects
        return [
            (objects[pair.first].name, objects[pair.second].name)
            for k, pair in enumerate(self.collision_model.collisionPairs)
            if geometry_data.collisionResults[k].isCollision()
        ]

    def add_obstacles(self, obstacles: Sequence[Obstacle]) -> BaxterModel:
        """A new model with fixed scene obstacles paired with every moving body.

        Parameters
        ----------
        obstacles : sequence of robots.obstacles.Obstacle
            Objects fixed in the world frame (e.g. ``robots.scene.workcell_obstacles``).
            Obstacles are not checked against each other nor against the robot's fixed bodies
            (torso, pedestal, locked arm).

        Returns
        -------
        BaxterModel
            This model is left unchanged.

        Raises
        ------
        ValueError
            An obstacle is not an :class:`~robots.obstacles.Obstacle`, or its name is taken.
        """
        geometry_model = self.collision_model.copy()
        moving = sorted(moving_geometries(geometry_model))
        added = list(self.obstacles)
        for obstacle in obstacles:
            if not isinstance(obstacle, Obstacle):
                raise ArgumentValueError(
                    f"obstacles must be robots.obstacles.Obstacle, got {type(obstacle).__name__}"
                )
            if geometry_model.existGeometryName(obstacle.name):
                raise ArgumentValueError(
                    f"an obstacle or robot body named {obstacle.name!r} already exists"
                )
            index = geometry_model.addGeometryObject(
                pin.GeometryObject(obstacle.name, 0, 0, obstacle.placement(), obstacle.geometry())
            )
            for body in moving:
                geometry_model.addCollisionPair(pin.CollisionPair(body, index))
            added.append(obstacle)
        return BaxterModel(
            model=self.model,
            collision_model=geometry_model,
            visual_model=self.visual_model,
            arm=self.arm,
            reference_q=self.reference_q,
            full_joint_names=self.full_joint_names,
            joint_names=self.joint_names,
            lower=self.lower,
            upper=self.upper,
            velocity_limit=self.velocity_limit,
            effort_limit=self.effort_limit,
            obstacles=tuple(added),
        )


def load_baxter(
    arm: str | None = None,
    *,
    locked_q: Mapping[str, float] | np.ndarray | Sequence[float] | None = None,
    with_visuals: bool = False,
    finger_boxes: str = "mesh",
) -> BaxterModel:
    """Build Baxter's Pinocchio model, for the whole robot or one arm.

    Parameters
    ----------
    arm : {"left", "right"}, optional
        None: the whole robot, all 19 actuated joints free (head pan, 7 + 2 finger joints per
        arm). ``"left"`` / ``"right"``: only that arm's 7 joints free; every other joint,
        the arm's own fingers included, is locked at ``locked_q``.
    locked_q : mapping of joint name -> value, or array of shape (19,), optional
        Where locked joints are held. Defaults: head straight, both grippers open, the moving
        arm(s) in :data:`READY_POSE` and the other arm in :data:`PARKED_POSE` (hanging at the
        robot's side, away from the table). A mapping overrides these defaults joint by joint;
        an array gives the whole-robot configuration in URDF joint order.
    with_visuals : bool
        Also load the visual meshes (about 1.5 s); not needed for kinematics or collisions.
    finger_boxes : {"mesh", "urdf"}
        The finger bodies' collision boxes trimmed to the fingers' meshes so that the pads are
        the lowest geometry (:func:`robots.baxter_build.trim_finger_boxes`; the default: the
        URDF's boxes reach 1.65 mm below the fingertip pads, so a descent onto a table or a
        cart floor stops short of where the real fingers could go), or as the URDF writes them.

    Returns
    -------
    BaxterModel

    Raises
    ------
    ValueError
        Unknown arm, unknown joint names in ``locked_q``, wrong length, or values outside the
        joint limits.
    """
    if arm is not None:
        check_arm(arm)
    model, collision, visual = build_full_models(with_visuals, finger_boxes)
    reference_q = full_configuration(model, arm, locked_q)
    full_joint_names = tuple(model.names[i] for i in range(1, model.njoints))
    if arm is not None:
        pairs = pair_names(collision)
        free = set(arm_joint_names(arm))
        locked = [model.getJointId(n) for n in model.names[1:] if n not in free]
        geometry_models = [collision] if visual is None else [collision, visual]
        model, reduced = pin.buildReducedModel(model, geometry_models, locked, reference_q)
        collision = reduced[0]
        visual = reduced[1] if visual is not None else None
        keep_pairs_with_moving(collision, pairs)
    names = [model.names[i] for i in range(1, model.njoints)]
    return BaxterModel(
        model=model,
        collision_model=collision,
        visual_model=visual,
        arm=arm,
        reference_q=reference_q,
        full_joint_names=full_joint_names,
        joint_names=names,
        lower=model.lowerPositionLimit.copy(),
        upper=model.upperPositionLimit.copy(),
        velocity_limit=model.velocityLimit.copy(),
        effort_limit=model.effortLimit.copy(),
    )
