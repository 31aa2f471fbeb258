"""Garments as MuJoCo cloth: a triangulated flex on the table, grasped by Baxter's grippers.

The cloth model
---------------
A garment outline (polygon, metres) is meshed by :func:`robots.cloth_mesh.triangulate_outline`
at :attr:`Fabric.edge_length` and added to an ``MjSpec`` as a 2-D MuJoCo *flex*: one point-mass
body per vertex (three world-aligned slide joints, mass = lumped area x mass per area) and one
triangle element per mesh triangle. Stretching and bending come from MuJoCo's flex elasticity
(Saint Venant-Kirchhoff membrane of the given Young's modulus, Poisson ratio and shell
thickness, plus discrete-hinge bending of rigidity ``E t^3 / (12 (1 - nu^2))``) with Rayleigh
damping. Flex elasticity is integrated implicitly only by MuJoCo's ``discrete`` integrator, so
:func:`add_garment` switches the whole model to it (Baxter's position actuators track as well
under it), to elliptic friction cones (fewer constraint rows for the many cloth contacts) and
to the CG solver (faster than Newton with hundreds of vertex dofs).
Contacts: the triangles, thickened by :attr:`Fabric.radius`, collide with the table,
the basket and the robot, with Coulomb friction; self-collision of the cloth is optional.

Grasping is a kinematic attachment, not a friction grasp: :meth:`Cloth.grasp` attaches the
vertices within a radius of the gripper's grasp point to the gripper body by retargeting
``connect`` equality constraints that :func:`add_garment` pre-declared (inactive) for each arm
(``eq_obj2id`` / ``eq_data`` in the model, ``eq_active`` in the data); :meth:`Cloth.release`
deactivates them. The same mechanism, anchored to the world, drags garments around in
:func:`drag` and :func:`crumple`.

Limits (known and accepted)
---------------------------
- The mesh is coarse (default 5 cm edges, ~200 vertices for a T-shirt) to run at a few hundred
  steps per second on two CPU cores: a fold cannot be tighter than about one edge (a folded
  edge stands ~5 cm high), crumples stand taller than real cotton would, and thin features (a
  narrow cuff) have few vertices.
- Mass is lumped at vertices; bending uses the flat rest state (a garment has no sewn 3-D
  shape: front and back are one layer).
- A grasp holds whatever vertices are near the grasp point, whether or not the fingers close on
  them, and never slips; at most ``grasp_slots`` vertices per arm are held.
- Self-collision stops layers from passing through each other at the speeds of folding, but a
  thin cloth moving faster than its thickness per step can still tunnel. MuJoCo lets a flex
  collide with itself only if its own ``contype & conaffinity`` is non-zero: to keep cloth off
  the robot use ``add_garment(..., robot_contact=False)`` rather than editing
  ``model.flex_contype`` (which silently turns self-collision off).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import cv2
import mujoco
import numpy as np

from robots.camera import PinholeCamera
from robots.cloth_mesh import triangulate_outline
from robots.simulation import Simulation, SimulationError

#: Gripper bodies that grasp cloth, per arm (from :func:`robots.mujoco_baxter.baxter_spec`).
GRASP_BODIES: dict[str, str] = {"left": "left_gripper", "right": "right_gripper"}
TABLE_TOP_GEOM = "table_top"
#: Collision bits of cloth that ignores the robot: a type bit no robot or scene geom accepts
#: (robot conaffinity 1), an affinity that accepts itself (self-collision) and scene geoms
#: (contype 1) but not the robot (contype 2).
ROBOTLESS_CONTYPE = 4
ROBOTLESS_CONAFFINITY = 4 | 1
_SPAWN_GAP = 0.005
_DIVERGENCE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)


@dataclass(frozen=True)
class Fabric:
    """Material and mesh of a simulated garment.

    Attributes
    ----------
    mass_per_area : float
        kg/m^2 (cotton jersey: 0.15-0.2).
    young : float
        Young's modulus of the elastic shell, Pa.
    poisson : float
        Poisson's ratio, in [0, 0.5).
    thickness : float
        Elastic shell thickness, m (stretch stiffness ~ ``young * thickness``, bending
        ~ ``young * thickness**3``).
    damping : float
        Rayleigh damping of the elasticity, s.
    friction : float
        Sliding friction coefficient against everything the cloth touches.
    edge_length : float
        Target triangle side of the mesh, m.
    radius : float
        Collision half-thickness of the cloth, m.
    self_collision : bool
        Whether the cloth collides with itself.
    rgba : tuple of float
        Colour.
    """

    mass_per_area: float = 0.2
    young: float = 3.0e6
    poisson: float = 0.3
    thickness: float = 0.2e-3
    damping: float = 0.002
    friction: float = 0.8
    edge_length: float = 0.05
    radius: float = 0.003
    self_collision: bool = True
    rgba: tuple[float, float, float, float] = (0.85, 0.25, 0.2, 1.0)

    def __post_init__(self) -> None:
        positive = {
            "mass_per_area": self.mass_per_area,
            "young": self.young,
            "thickness": self.thickness,
            "edge_length": self.edge_length,
            "radius": self.radius,
        }
        for name, value in positive.items():
            if not np.isfinite(value) or value <= 0.0:
                raise ValueError(f"fabric {name} must be positive, got {value}")
        if not 0.0 <= self.poisson < 0.5:
            raise ValueError(f"fabric poisson must be in [0, 0.5), got {self.poisson}")
        if not np.isfinite(self.damping) or self.damping < 0.0:
            raise ValueError(f"fabric damping must be >= 0, got {self.damping}")
        if not np.isfinite(self.friction) or self.friction < 0.0:
            raise ValueError(f"fabric friction must be >= 0, got {self.friction}")
        if len(self.rgba) != 4 or not all(0.0 <= c <= 1.0 for c in self.rgba):
            raise ValueError(f"fabric rgba must be 4 values in [0, 1], got {self.rgba}")


@dataclass(frozen=True)
class ClothGarment:
    """What :func:`add_garment` put into the spec (names resolve in the compiled model).

    Attributes
    ----------
    name : str
        Flex name, also the prefix of its bodies and equalities.
    rest_vertices : np.ndarray, shape (V, 3)
        Spawn positions of the vertices, world frame, m.
    triangles : np.ndarray, shape (T, 3)
        Vertex indices, counter-clockwise seen from above.
    boundary : np.ndarray, shape (B,)
        Vertex indices of the outline, in order.
    keypoint_vertices : dict of str -> int
        Mesh vertex of each semantic keypoint.
    vertex_bodies : tuple of str
        Body of each vertex.
    grasp_equalities : dict of str -> tuple of str
        Per arm, the pre-declared ``connect`` equalities a grasp retargets.
    drag_equality : str
        The world-anchored ``connect`` equality used by :func:`drag` and :func:`crumple`.
    table_x, table_y : tuple of float
        Extent of the table top the garment lies on, m.
    table_z : float
        Height of the table top, m.
    fabric : Fabric
    """

    name: str
    rest_vertices: np.ndarray
    triangles: np.ndarray
    boundary: np.ndarray
    keypoint_vertices: dict[str, int]
    vertex_bodies: tuple[str, ...]
    grasp_equalities: dict[str, tuple[str, ...]]
    drag_equality: str
    table_x: tuple[float, float]
    table_y: tuple[float, float]
    table_z: float
    fabric: Fabric = field(default_factory=Fabric)

    @property
    def vertex_count(self) -> int:
        """Number of mesh vertices V."""
        return len(self.rest_vertices)


def _table_top(spec: mujoco.MjSpec, geom_name: str) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half sizes of the table-top box geom, world frame."""
    geom = spec.geom(geom_name)
    if geom is None or geom.type != mujoco.mjtGeom.mjGEOM_BOX:
        raise ValueError(
            f"the spec has no box geom named {geom_name!r} to lay the garment on "
            "(build it with robots.scene.workcell_spec)"
        )
    body = geom.parent
    if body.name != "world" and body.parent.name != "world":
        raise ValueError(f"table geom {geom_name!r} must belong to a body of the world")
    offset = np.zeros(3) if body.name == "world" else np.asarray(body.pos, dtype=float)
    return np.asarray(geom.pos, dtype=float) + offset, np.asarray(geom.size, dtype=float)


def _footprints(spec: mujoco.MjSpec, body_name: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """(low, high) xy boxes of a static body's box geoms (the basket), world frame."""
    body = spec.body(body_name)
    if body is None:
        return []
    boxes = []
    for geom in body.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_BOX:
            center = np.asarray(geom.pos, dtype=float)[:2] + np.asarray(body.pos)[:2]
            half = np.asarray(geom.size, dtype=float)[:2]
            boxes.append((center - half, center + half))
    return boxes


def add_garment(
    spec: mujoco.MjSpec,
    outline_m: np.ndarray | Sequence[Sequence[float]],
    *,
    keypoints_m: Mapping[str, Sequence[float]] | None = None,
    position: Sequence[float] = (0.95, 0.0),
    yaw: float = 0.0,
    height: float | None = None,
    fabric: Fabric | None = None,
    name: str = "garment",
    grasp_bodies: Mapping[str, str] | None = None,
    grasp_slots: int = 6,
    table_geom: str = TABLE_TOP_GEOM,
    robot_contact: bool = True,
) -> ClothGarment:
    """Add a garment, flat, as a cloth flex to a scene spec (before ``compile``).

    Parameters
    ----------
    spec : mujoco.MjSpec
        A scene with a table, e.g. :func:`robots.scene.workcell_spec`; its integrator is set to
        ``discrete`` (needed by flex elasticity).
    outline_m : array_like, shape (N, 2)
        Garment outline in its own frame, m (simple polygon, N >= 3, either orientation).
    keypoints_m : mapping of str -> array_like (2,), optional
        Semantic points in the outline's frame (e.g. sleeve ends), m; each becomes a mesh vertex
        on the outline (snapped to its nearest outline point) and is tracked by
        :meth:`Cloth.keypoints`.
    position : array_like, shape (2,)
        World (x, y) of the outline frame's origin, m.
    yaw : float
        Rotation of the outline frame about world z, rad: a point ``p`` of the outline lands at
        ``position + R(yaw) p``.
    height : float, optional
        World z of the cloth's mid-plane, m; default: just above the table top.
    fabric : Fabric, optional
    name : str
        Unique prefix of everything added.
    grasp_bodies : mapping of str -> str, optional
        Arm -> gripper body that grasps cloth (default :data:`GRASP_BODIES`; ``{}`` for a
        scene without a robot).
    grasp_slots : int
        Most vertices one gripper holds at a time.
    table_geom : str
        Name of the table-top box geom.
    robot_contact : bool
        Whether the cloth collides with the robot. Grasps are kinematic attachments, so
        finger contacts add nothing to holding; without them the closed fingers cannot snag
        the coarse mesh. Self-collision and table contacts are kept either way.

    Returns
    -------
    ClothGarment

    Raises
    ------
    robots.cloth_mesh.OutlineError
        If the outline is not a simple polygon with at least 3 points or cannot be meshed.
    ValueError
        If the garment does not lie entirely on the table top, overlaps the basket, starts
        below the table surface, or a name is already taken.
    """
    fabric = Fabric() if fabric is None else fabric
    grasp_bodies = dict(GRASP_BODIES if grasp_bodies is None else grasp_bodies)
    keypoints = {} if keypoints_m is None else dict(keypoints_m)
    if grasp_slots < 1:
        raise ValueError(f"grasp_slots must be at least 1, got {grasp_slots}")
    if spec.body(f"{name}_v0") is not None or spec.flex(name) is not None:
        raise ValueError(f"the spec already has a garment named {name!r}")
    for arm, body in grasp_bodies.items():
        if spec.body(body) is None:
            raise ValueError(f"grasp body {body!r} of the {arm} arm is not in the spec")
    keypoint_names = list(keypoints)
    keypoint_points = np.array([keypoints[k] for k in keypoint_names], dtype=float).reshape(-1, 2)
    mesh, keypoint_ids = triangulate_outline(
        outline_m, fabric.edge_length, keep_points=keypoint_points
    )
    rotation = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    xy = mesh.vertices @ rotation.T + np.asarray(position, dtype=float)
    center, half = _table_top(spec, table_geom)
    table_x = (float(center[0] - half[0]), float(center[0] + half[0]))
    table_y = (float(center[1] - half[1]), float(center[1] + half[1]))
    table_z = float(center[2] + half[2])
    outside = (
        (xy[:, 0] < table_x[0])
        | (xy[:, 0] > table_x[1])
        | (xy[:, 1] < table_y[0])
        | (xy[:, 1] > table_y[1])
    )
    if np.any(outside):
        worst = xy[np.flatnonzero(outside)[0]]
        raise ValueError(
            f"garment {name!r} is not on the table: point ({worst[0]:.3f}, {worst[1]:.3f}) m "
            f"lies outside the top x {table_x}, y {table_y}"
        )
    for low, high in _footprints(spec, "basket"):
        if np.any(np.all((xy >= low) & (xy <= high), axis=1)):
            raise ValueError(f"garment {name!r} overlaps the basket")
    z = table_z + fabric.radius + _SPAWN_GAP if height is None else float(height)
    if z < table_z + fabric.radius:
        raise ValueError(
            f"garment height {z:.4f} m is inside the table (top at {table_z:.4f} m, cloth "
            f"radius {fabric.radius} m)"
        )
    vertices = np.column_stack([xy, np.full(len(xy), z)])
    masses = mesh.vertex_areas() * fabric.mass_per_area
    bodies = _add_vertex_bodies(spec, name, vertices, masses, fabric.radius)
    flex = _add_flex(spec, name, bodies, mesh.triangles, fabric)
    if not robot_contact:
        flex.contype = ROBOTLESS_CONTYPE
        flex.conaffinity = ROBOTLESS_CONAFFINITY
    grasp_equalities = {
        arm: tuple(
            _add_connect(spec, f"{name}_{arm}_grasp_{k}", body, bodies[0])
            for k in range(grasp_slots)
        )
        for arm, body in grasp_bodies.items()
    }
    drag_equality = _add_connect(spec, f"{name}_drag", "world", bodies[0])
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_DISCRETE
    # cloth lies on the table with several contacts per triangle: elliptic friction cones
    # need a quarter fewer constraint rows than pyramidal ones at condim 3
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    # with hundreds of slide dofs, CG steps ~1.3x faster than Newton (bench_sim.py)
    spec.option.solver = mujoco.mjtSolver.mjSOL_CG
    return ClothGarment(
        name=name,
        rest_vertices=vertices,
        triangles=mesh.triangles,
        boundary=mesh.boundary,
        keypoint_vertices={k: int(v) for k, v in zip(keypoint_names, keypoint_ids, strict=True)},
        vertex_bodies=tuple(bodies),
        grasp_equalities=grasp_equalities,
        drag_equality=drag_equality,
        table_x=table_x,
        table_y=table_y,
        table_z=table_z,
        fabric=fabric,
    )


def _add_vertex_bodies(
    spec: mujoco.MjSpec, name: str, vertices: np.ndarray, masses: np.ndarray, radius: float
) -> list[str]:
    names = []
    for i, (point, mass) in enumerate(zip(vertices, masses, strict=True)):
        body = spec.worldbody.add_body(name=f"{name}_v{i}", pos=point.tolist())
        body.mass = float(mass)
        # point masses: any small positive rotational inertia (the slides never rotate them)
        body.inertia = [float(mass) * radius**2] * 3
        body.explicitinertial = True
        for axis, label in zip(np.eye(3), "xyz", strict=True):
            joint = body.add_joint()
            joint.name = f"{name}_v{i}_{label}"
            joint.type = mujoco.mjtJoint.mjJNT_SLIDE
            joint.axis = axis.tolist()
        names.append(body.name)
    return names


def _add_flex(
    spec: mujoco.MjSpec, name: str, bodies: list[str], triangles: np.ndarray, fabric: Fabric
) -> mujoco.MjsFlex:
    flex = spec.add_flex()
    flex.name = name
    flex.dim = 2
    flex.vertbody = bodies
    flex.vert = [0.0] * (3 * len(bodies))
    flex.elem = triangles.ravel().tolist()
    flex.radius = fabric.radius
    flex.young = fabric.young
    flex.poisson = fabric.poisson
    flex.thickness = fabric.thickness
    flex.damping = fabric.damping
    flex.elastic2d = 3  # bending and stretching
    flex.friction = [fabric.friction, 0.005, 0.0001]
    flex.condim = 3
    flex.selfcollide = (
        mujoco.mjtFlexSelf.mjFLEXSELF_AUTO
        if fabric.self_collision
        else mujoco.mjtFlexSelf.mjFLEXSELF_NONE
    )
    flex.rgba = list(fabric.rgba)
    return flex


def _add_connect(spec: mujoco.MjSpec, name: str, body1: str, body2: str) -> str:
    equality = spec.add_equality()
    equality.name = name
    equality.type = mujoco.mjtEq.mjEQ_CONNECT
    equality.objtype = mujoco.mjtObj.mjOBJ_BODY
    equality.name1 = body1
    equality.name2 = body2
    equality.active = False
    # stiff and hard: a held vertex should sag millimetres, not centimetres, under the
    # garment's weight (MuJoCo's default time constant of 20 ms lets it hang ~1.5 cm low)
    equality.solref = [2.0 * spec.option.timestep, 1.0]
    equality.solimp = [0.99, 0.999, 0.001, 0.5, 2.0]
    return name


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        raise ValueError(f"the MuJoCo model has no {kind.name[6:].lower()} named {name!r}")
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
            raise ValueError(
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
            raise ValueError(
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
            raise ValueError(f"site pose must be a finite (4, 4) matrix, got shape {pose.shape}")
        if not np.isfinite(radius) or radius <= 0.0:
            raise ValueError(f"grasp radius must be positive, got {radius}")
        if top_layer is not None and not (np.isfinite(top_layer) and top_layer > 0.0):
            raise ValueError(f"top_layer must be positive, got {top_layer}")
        if self.grasped(arm):
            raise ValueError(f"the {arm} arm already holds cloth; release it first")
        positions = self.vertices()
        distance = np.linalg.norm(positions - pose[:3, 3], axis=1)
        reach = np.flatnonzero(distance <= radius)
        if top_layer is not None and len(reach):
            reach = reach[positions[reach, 2] >= positions[reach, 2].max() - top_layer]
        chosen = reach[np.argsort(distance[reach], kind="stable")][: len(equalities)]
        mujoco.mj_kinematics(self.model, self.data)
        for equality, vertex in zip(equalities, chosen, strict=False):
            gripper = int(self.model.eq_obj1id[equality])
            rotation = self.data.xmat[gripper].reshape(3, 3)
            anchor = rotation.T @ (positions[vertex] - self.data.xpos[gripper])
            self.model.eq_obj2id[equality] = self.body_ids[vertex]
            self.model.eq_data[equality, :6] = np.concatenate([anchor, np.zeros(3)])
            self.data.eq_active[equality] = 1
        return [int(v) for v in chosen]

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
        """The garment's pixels in a segmentation render (see :func:`render_objects`).

        Parameters
        ----------
        objects : np.ndarray, shape (H, W, 2)
            Object id and object type per pixel, as rendered by MuJoCo.

        Returns
        -------
        np.ndarray of bool, shape (H, W)
        """
        if objects.ndim != 3 or objects.shape[2] != 2:
            raise ValueError(f"segmentation must have shape (H, W, 2), got {objects.shape}")
        return (objects[..., 1] == int(mujoco.mjtObj.mjOBJ_FLEX)) & (
            objects[..., 0] == self.flex_id
        )

    def _set_drag(self, vertex: int, anchor: np.ndarray) -> None:
        self.model.eq_obj2id[self._drag] = self.body_ids[vertex]
        self.model.eq_data[self._drag, :6] = np.concatenate([anchor, np.zeros(3)])
        self.data.eq_active[self._drag] = 1

    def _stop_drag(self) -> None:
        self.data.eq_active[self._drag] = 0


def render_objects(renderer: mujoco.Renderer, data: mujoco.MjData, camera: str) -> np.ndarray:
    """Segmentation render: object id and type (geom, flex, ...) per pixel, (H, W, 2) int32.

    :class:`robots.rendering.CameraRenderer` keeps geoms only; cloth is a flex, so its masks
    come from this render (see :meth:`Cloth.mask_from_segmentation`).
    """
    renderer.enable_segmentation_rendering()
    renderer.update_scene(data, camera)
    objects = renderer.render().astype(np.int32)
    renderer.disable_segmentation_rendering()
    return objects


Target = Simulation | tuple[mujoco.MjModel, mujoco.MjData]


def _model_data(target: Target) -> tuple[mujoco.MjModel, mujoco.MjData]:
    if isinstance(target, Simulation):
        return target.model, target.data
    model, data = target
    return model, data


def _step(target: Target, n: int) -> None:
    """Advance ``n`` steps; raise :class:`SimulationError` on divergence."""
    if isinstance(target, Simulation):
        target.step(n)
        return
    model, data = target
    for _ in range(n):
        before = [data.warning[w].number for w in _DIVERGENCE_WARNINGS]
        mujoco.mj_step(model, data)
        after = [data.warning[w].number for w in _DIVERGENCE_WARNINGS]
        if after != before or not np.all(np.isfinite(data.qpos)):
            raise SimulationError(f"simulation state became non-finite at t={data.time:.4f} s")


def settle(
    target: Target,
    seconds: float,
    *,
    cloth: Cloth | None = None,
    rest_speed: float = 0.01,
) -> float:
    """Let the scene evolve with the current controls until the cloth rests.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
    seconds : float
        Longest simulated time, s (> 0).
    cloth : Cloth, optional
        If given, stop early once all its vertices move slower than ``rest_speed``.
    rest_speed : float
        m/s.

    Returns
    -------
    float
        Simulated seconds.

    Raises
    ------
    robots.simulation.SimulationError
        If the simulation diverges.
    """
    if not np.isfinite(seconds) or seconds <= 0.0:
        raise ValueError(f"settle time must be positive, got {seconds}")
    model, data = _model_data(target)
    chunk = max(1, int(round(0.05 / model.opt.timestep)))
    total = int(round(seconds / model.opt.timestep))
    done = 0
    while done < total:
        n = min(chunk, total - done)
        _step(target, n)
        done += n
        if cloth is not None:
            cloth.check_finite()
            if np.max(np.linalg.norm(cloth.velocities(), axis=1)) < rest_speed:
                break
    return done * model.opt.timestep


@dataclass(frozen=True)
class Disturbance:
    """One random drag or drop: which vertex moved, from where to where (world, m)."""

    vertex: int
    start: np.ndarray
    end: np.ndarray


def _move_anchor(target: Target, cloth: Cloth, vertex: int, waypoints: np.ndarray,
                 speed: float) -> None:  # fmt: skip
    """Pull one vertex through waypoints (world, m) at ``speed`` (m/s) by the drag constraint."""
    model, _ = _model_data(target)
    dt = model.opt.timestep
    cloth._set_drag(vertex, waypoints[0])
    try:
        for start, end in zip(waypoints[:-1], waypoints[1:], strict=True):
            steps = max(1, int(np.ceil(np.linalg.norm(end - start) / (speed * dt))))
            for k in range(1, steps + 1):
                cloth.model.eq_data[cloth._drag, :3] = start + (end - start) * k / steps
                _step(target, 1)
    finally:
        cloth._stop_drag()
    cloth.check_finite()


def _sample_end(rng: np.random.Generator, start: np.ndarray, distance: tuple[float, float],
                bounds: tuple[np.ndarray, np.ndarray]) -> np.ndarray:  # fmt: skip
    for _ in range(100):
        angle = rng.uniform(0.0, 2.0 * np.pi)
        length = rng.uniform(*distance)
        end = start[:2] + length * np.array([np.cos(angle), np.sin(angle)])
        if np.all(end >= bounds[0]) and np.all(end <= bounds[1]):
            return end
    raise ValueError("no displacement of the requested distance keeps the vertex on the table")


def _check_range(name: str, values: tuple[float, float]) -> tuple[float, float]:
    low, high = (float(v) for v in values)
    if not (np.isfinite(low) and np.isfinite(high)) or low < 0.0 or high < low:
        raise ValueError(f"{name} must be a range 0 <= low <= high, got {values}")
    return low, high


def drag(
    target: Target,
    cloth: Cloth,
    seed: int | np.random.Generator,
    *,
    distance: tuple[float, float] = (0.05, 0.2),
    lift: float = 0.05,
    speed: float = 0.3,
    margin: float = 0.05,
    settle_s: float = 1.0,
) -> Disturbance:
    """Pick a random vertex, lift it a little, drag it a random distance, let go and settle.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
    cloth : Cloth
    seed : int or numpy.random.Generator
    distance : (float, float)
        Range of the horizontal displacement, m.
    lift : float
        Height the vertex is raised while dragged, m.
    speed : float
        Speed of the pulling point, m/s.
    margin : float
        The vertex ends at least this far inside the table edges, m.
    settle_s : float
        Longest settling time after the drag, s.

    Returns
    -------
    Disturbance
    """
    distance = _check_range("drag distance", distance)
    if lift < 0.0 or speed <= 0.0 or margin < 0.0:
        raise ValueError(f"need lift >= 0, speed > 0, margin >= 0; got {lift}, {speed}, {margin}")
    rng = np.random.default_rng(seed)
    garment = cloth.garment
    bounds = _table_bounds(garment, margin)
    vertex = int(rng.integers(cloth.vertex_count))
    start = cloth.vertices()[vertex]
    end_xy = _sample_end(rng, start, distance, bounds)
    rest_z = garment.table_z + garment.fabric.radius
    waypoints = np.array(
        [
            start,
            [start[0], start[1], rest_z + lift],
            [end_xy[0], end_xy[1], rest_z + lift],
            [end_xy[0], end_xy[1], rest_z],
        ]
    )
    _move_anchor(target, cloth, vertex, waypoints, speed)
    settle(target, settle_s, cloth=cloth)
    return Disturbance(vertex, start, cloth.vertices()[vertex])


def _table_bounds(garment: ClothGarment, margin: float) -> tuple[np.ndarray, np.ndarray]:
    low = np.array([garment.table_x[0], garment.table_y[0]]) + margin
    high = np.array([garment.table_x[1], garment.table_y[1]]) - margin
    if np.any(low >= high):
        raise ValueError(f"a margin of {margin} m leaves no room on the table")
    return low, high


def crumple(
    target: Target,
    cloth: Cloth,
    seed: int | np.random.Generator,
    *,
    drops: int = 1,
    height: tuple[float, float] = (0.15, 0.3),
    distance: tuple[float, float] = (0.0, 0.15),
    speed: float = 0.5,
    margin: float = 0.3,
    settle_s: float = 1.5,
) -> list[Disturbance]:
    """Crumple a garment by random drops: lift a random vertex, move it, let the cloth fall.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
    cloth : Cloth
    seed : int or numpy.random.Generator
    drops : int
        Number of lift-and-drop repetitions (>= 1).
    height : (float, float)
        Range of the lift above the table top, m.
    distance : (float, float)
        Range of the horizontal move while lifted, m.
    speed : float
        Speed of the lifting point, m/s.
    margin : float
        The drop point stays this far inside the table edges, m (about half the garment's
        size keeps it on the table).
    settle_s : float
        Longest settling time after each drop, s.

    Returns
    -------
    list of Disturbance
    """
    if drops < 1:
        raise ValueError(f"drops must be at least 1, got {drops}")
    height = _check_range("drop height", height)
    distance = _check_range("drop distance", distance)
    if speed <= 0.0:
        raise ValueError(f"speed must be positive, got {speed}")
    rng = np.random.default_rng(seed)
    garment = cloth.garment
    bounds = _table_bounds(garment, margin)
    disturbances = []
    for _ in range(drops):
        vertex = int(rng.integers(cloth.vertex_count))
        start = cloth.vertices()[vertex]
        lift = garment.table_z + rng.uniform(*height)
        center = np.clip(start[:2], bounds[0], bounds[1])
        end_xy = _sample_end(rng, center, distance, bounds)
        waypoints = np.array([start, [center[0], center[1], lift], [end_xy[0], end_xy[1], lift]])
        _move_anchor(target, cloth, vertex, waypoints, speed)
        settle(target, settle_s, cloth=cloth)
        disturbances.append(Disturbance(vertex, start, cloth.vertices()[vertex]))
    return disturbances
