"""The runtime handle of a garment in a compiled model: vertices, grasp, release, masks.

:class:`Cloth` reads and writes the ``model`` / ``data`` of a scene that
:func:`robots.cloth_model.add_garment` built. A grasp is a kinematic attachment: the vertices
within a radius of the gripper's grasp point are attached to the gripper body by retargeting
the ``connect`` equality constraints that ``add_garment`` pre-declared (inactive) for each arm
(``eq_obj2id`` / ``eq_data`` in the model, ``eq_active`` in the data); a release deactivates
them. The same mechanism, anchored to the world, pins a vertex for the disturbances of
:mod:`robots.cloth_disturbances`.
"""

from __future__ import annotations

import cv2
import mujoco
import numpy as np

from robots.camera import PinholeCamera
from robots.checks import ArgumentValueError, StateError
from robots.cloth_model import ClothGarment
from robots.simulation import SimulationError

__all__ = ["Cloth"]


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ArgumentValueError(f"the MuJoCo model has no {kind.name[6:].lower()} named {name!r}")
    return int(index)


class Cloth:
    """Runtime view of one garment in a compiled model (reads and writes ``model`` / ``data``).

    Parameters
    ----------
    model : mujoco.MjModel
        Compiled from the spec :func:`add_garment` extended.
    data : mujoco.MjData
        Its state; :meth:`grasp` and :meth:`release` change ``data.eq_active`` and the grasp
        equalities' ``model.eq_obj1id`` / ``eq_obj2id`` / ``eq_data``.
    garment : ClothGarment
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, garment: ClothGarment) -> None:
        self.model = model
        self.data = data
        self.garment = garment
        self.flex_id = _id(model, mujoco.mjtObj.mjOBJ_FLEX, garment.name)
        if model.flex_vertnum[self.flex_id] != garment.vertex_count:
            raise ArgumentValueError(
                f"flex {garment.name!r} has {model.flex_vertnum[self.flex_id]} vertices, "
                f"the garment {garment.vertex_count}: not the model this garment was built into"
            )
        self.body_ids = np.array(
            [_id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in garment.vertex_bodies]
        )
        # each vertex body has three world-aligned slides from its spawn position
        self._qpos = model.jnt_qposadr[model.body_jntadr[self.body_ids]][:, None] + np.arange(3)
        self._dof = model.body_dofadr[self.body_ids][:, None] + np.arange(3)
        self._origin = model.body_pos[self.body_ids].copy()
        self._grasp = {
            arm: np.array([_id(model, mujoco.mjtObj.mjOBJ_EQUALITY, e) for e in names])
            for arm, names in garment.grasp_equalities.items()
        }
        self._drag = _id(model, mujoco.mjtObj.mjOBJ_EQUALITY, garment.drag_equality)
        self._pinned = 0  # vertex of the drag constraint, set by pin_vertex

    @property
    def vertex_count(self) -> int:
        """Number of vertices V."""
        return len(self.body_ids)

    def vertices(self) -> np.ndarray:
        """Current vertex positions, world frame, m, shape (V, 3)."""
        return self._origin + self.data.qpos[self._qpos]

    def velocities(self) -> np.ndarray:
        """Current vertex velocities, m/s, shape (V, 3)."""
        return self.data.qvel[self._dof].copy()

    def keypoints(self) -> dict[str, np.ndarray]:
        """Current world position (3,) of each semantic keypoint, m."""
        positions = self.vertices()
        return {k: positions[v].copy() for k, v in self.garment.keypoint_vertices.items()}

    def check_finite(self) -> None:
        """Raise :class:`SimulationError` if a vertex position or velocity is not finite."""
        if not (np.all(np.isfinite(self.vertices())) and np.all(np.isfinite(self.velocities()))):
            raise SimulationError(
                f"garment {self.garment.name!r} has non-finite vertices at t={self.data.time:.4f} s"
            )

    def _arm_equalities(self, arm: str) -> np.ndarray:
        if arm not in self._grasp:
            raise ArgumentValueError(
                f"garment {self.garment.name!r} has no grasp constraints for arm {arm!r}; "
                f"it has {sorted(self._grasp)}"
            )
        return self._grasp[arm]

    def grasped(self, arm: str) -> list[int]:
        """Vertex ids the arm currently holds."""
        equalities = self._arm_equalities(arm)
        held = equalities[self.data.eq_active[equalities].astype(bool)]
        body_to_vertex = {int(b): i for i, b in enumerate(self.body_ids)}
        return [body_to_vertex[int(self.model.eq_obj2id[e])] for e in held]

    def grasp(
        self,
        arm: str,
        site_pose: np.ndarray,
        radius: float = 0.025,
        *,
        top_layer: float | None = None,
        most: int | None = None,
    ) -> list[int]:
        """Attach the vertices near a gripper's grasp point to the gripper, where they are.

        Parameters
        ----------
        arm : str
            ``"left"`` or ``"right"``.
        site_pose : np.ndarray, shape (4, 4)
            World pose of the grasp point (e.g. ``Simulation.site_pose(grasp_site_name(arm))``).
        radius : float
            Vertices within this distance of the grasp point are held, m (the nearest
            ``grasp_slots`` if more).
        top_layer : float, optional
            Hold only the vertices within this height (m, > 0) of the highest one in reach: a
            top-down pinch closes on the uppermost layer of folded or bunched cloth, not on
            the layers under it. Default: every layer in reach.
        most : int, optional
            Hold at most this many of them, nearest first (1 to ``grasp_slots``; default
            ``grasp_slots``). The held vertices keep their offsets in the gripper's frame, so
            several held vertices are a rigid patch that turns with the gripper; one is a
            pinch about which the cloth pivots freely.

        Returns
        -------
        list of int
            Held vertex ids, nearest first; empty if no vertex is within ``radius`` (a miss).

        Raises
        ------
        ValueError
            Unknown arm, bad pose or radius, or the arm already holds cloth.
        """
        equalities = self._arm_equalities(arm)
        pose = np.asarray(site_pose, dtype=float)
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            raise ArgumentValueError(
                f"site pose must be a finite (4, 4) matrix, got shape {pose.shape}"
            )
        if not np.isfinite(radius) or radius <= 0.0:
            raise ArgumentValueError(f"grasp radius must be positive, got {radius}")
        if top_layer is not None and not (np.isfinite(top_layer) and top_layer > 0.0):
            raise ArgumentValueError(f"top_layer must be positive, got {top_layer}")
        slots = len(equalities)
        most = slots if most is None else most
        if (
            isinstance(most, bool)
            or not isinstance(most, int | np.integer)
            or not 1 <= most <= slots
        ):
            raise ArgumentValueError(
                f"most must be an integer in [1, {slots}] (the arm's grasp slots), got {most!r}"
            )
        if self.grasped(arm):
            raise StateError(f"the {arm} arm already holds cloth; release it first")
        positions = self.vertices()
        distance = np.linalg.norm(positions - pose[:3, 3], axis=1)
        reach = np.flatnonzero(distance <= radius)
        if top_layer is not None and len(reach):
            reach = reach[positions[reach, 2] >= positions[reach, 2].max() - top_layer]
        reach = reach[np.argsort(distance[reach], kind="stable")]
        chosen = reach[:most]
        mujoco.mj_kinematics(self.model, self.data)
        for equality, vertex in zip(equalities, chosen, strict=False):
            gripper = int(self.model.eq_obj1id[equality])
            rotation = self.data.xmat[gripper].reshape(3, 3)
            anchor = rotation.T @ (positions[vertex] - self.data.xpos[gripper])
            self.model.eq_obj2id[equality] = self.body_ids[vertex]
            self.model.eq_data[equality, :6] = np.concatenate([anchor, np.zeros(3)])
            self.data.eq_active[equality] = 1
        return [int(v) for v in chosen]

    def hold_at(self, arm: str, points: np.ndarray) -> None:
        """Hold the arm's grasped vertices at world ``points`` relative to its gripper as it
        stands now (their anchors in the gripper's frame move; takes effect as it steps).

        Parameters
        ----------
        arm : str
        points : np.ndarray, shape (H, 3)
            One world point per held vertex, in :meth:`grasped`'s order, metres.

        Raises
        ------
        ValueError
            ``points`` not one finite 3-vector per held vertex.
        """
        equalities = self._arm_equalities(arm)
        held = equalities[self.data.eq_active[equalities].astype(bool)]
        points = np.asarray(points, dtype=float)
        if points.shape != (len(held), 3) or not np.all(np.isfinite(points)):
            raise ArgumentValueError(
                f"points must be finite, shape ({len(held)}, 3) for the {arm} arm's held "
                f"vertices, got shape {points.shape}"
            )
        for equality, point in zip(held, points, strict=True):
            gripper = int(self.model.eq_obj1id[equality])
            rotation = self.data.xmat[gripper].reshape(3, 3)
            self.model.eq_data[equality, :3] = rotation.T @ (point - self.data.xpos[gripper])

    def release(self, arm: str) -> list[int]:
        """Let go of everything the arm holds; returns the released vertex ids."""
        held = self.grasped(arm)
        self.data.eq_active[self._arm_equalities(arm)] = 0
        return held

    def mask_from_vertices(self, camera: PinholeCamera) -> np.ndarray:
        """The garment's silhouette in a camera: its triangles projected and filled.

        Parameters
        ----------
        camera : PinholeCamera
            E.g. ``Workcell().overhead()``.

        Returns
        -------
        np.ndarray of bool, shape (camera.height, camera.width)
        """
        uv = camera.world_to_pixel(self.vertices())[:, :2]
        mask = np.zeros((camera.height, camera.width), dtype=np.uint8)
        shift = 4  # sub-pixel vertex positions, 1/16 pixel
        corners = np.round(uv[self.garment.triangles] * (1 << shift)).astype(np.int32)
        cv2.fillPoly(mask, list(corners), 1, lineType=cv2.LINE_8, shift=shift)
        return mask.astype(bool)

    def mask_from_segmentation(self, objects: np.ndarray) -> np.ndarray:
        """The garment's pixels in an object render (:func:`robots.rendering.render_objects`).

        Parameters
        ----------
        objects : np.ndarray, shape (H, W, 2)
            Object id and object type per pixel, as rendered by MuJoCo.

        Returns
        -------
        np.ndarray of bool, shape (H, W)
        """
        if objects.ndim != 3 or objects.shape[2] != 2:
            raise ArgumentValueError(f"segmentation must have shape (H, W, 2), got {objects.shape}")
        return (objects[..., 1] == int(mujoco.mjtObj.mjOBJ_FLEX)) & (
            objects[..., 0] == self.flex_id
        )

    def pin_vertex(self, vertex: int, point: np.ndarray) -> None:
        """Pin one vertex to a world point (m) with the garment's drag constraint."""
        self.model.eq_obj2id[self._drag] = self.body_ids[vertex]
        self.model.eq_data[self._drag, :6] = np.concatenate([point, np.zeros(3)])
        self.data.eq_active[self._drag] = 1
        self._pinned = vertex
        self._wake(vertex)

    def move_pin(self, point: np.ndarray) -> None:
        """Move the pinned vertex's anchor to a world point, m (takes effect as it steps)."""
        self.model.eq_data[self._drag, :3] = point
        # the anchor moves while the pinned vertex may have fallen asleep holding still
        self._wake(self._pinned)

    def _wake(self, vertex: int) -> None:
        # a world-anchored equality does not wake a sleeping island (a grasp's equality to
        # the awake gripper does): writing -0.0 to a sleeping tree's (zero) velocity wakes
        # its island and changes nothing else (MuJoCo compares the bytes with 0)
        tree = self.model.body_treeid[self.body_ids[vertex]]
        if self.data.tree_asleep[tree] >= 0:
            self.data.qvel[self._dof[vertex]] = -0.0

    def unpin(self) -> None:
        """Free the vertex pinned by :meth:`pin_vertex`."""
        self.data.eq_active[self._drag] = 0
