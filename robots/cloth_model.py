"""Garments as MuJoCo cloth, built into a scene spec: a triangulated flex on the table.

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
to the constraint solver of :attr:`ClothSolver.method` (CG unless told).
Contacts: the triangles, thickened by :attr:`Fabric.radius`, collide with the table,
the basket and the robot, with Coulomb friction; self-collision of the cloth is optional.

Grasping is a kinematic attachment, not a friction grasp: :func:`add_garment` pre-declares
inactive ``connect`` equality constraints for each arm, which the runtime handle
(:class:`robots.cloth_runtime.Cloth`) retargets to the vertices near the grasp point and
activates; one more, anchored to the world, pins a vertex for the disturbances of
:mod:`robots.cloth_disturbances`.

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

import mujoco
import numpy as np

from robots.checks import (
    ArgumentValueError,
)
from robots.cloth_materials import ClothSolver, Fabric
from robots.cloth_mesh import FineBand, triangulate_outline

__all__ = [
    "GRASP_BODIES",
    "ROBOTLESS_CONAFFINITY",
    "ROBOTLESS_CONTYPE",
    "TABLE_PLANE_CONTYPE",
    "TABLE_TOP_GEOM",
    "ClothGarment",
    "ClothSolver",
    "Fabric",
    "add_garment",
]

#: Gripper bodies that grasp cloth, per arm (from :func:`robots.mujoco_baxter.baxter_spec`).
GRASP_BODIES: dict[str, str] = {"left": "left_gripper", "right": "right_gripper"}
TABLE_TOP_GEOM = "table_top"
#: Collision bits of cloth that ignores the robot: a type bit no robot or scene geom accepts
#: (robot conaffinity 1), an affinity that accepts itself (self-collision) and scene geoms
#: (contype 1) but not the robot (contype 2).
ROBOTLESS_CONTYPE = 4
ROBOTLESS_CONAFFINITY = 4 | 1
#: Collision type bit of the table plane of ``add_garment(..., table_plane=True)``: only cloth
#: accepts it.
TABLE_PLANE_CONTYPE = 8
_SPAWN_GAP = 0.005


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
        The world-anchored ``connect`` equality that pins a vertex for the disturbances of
        :mod:`robots.cloth_disturbances`.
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
        raise ArgumentValueError(
            f"the spec has no box geom named {geom_name!r} to lay the garment on "
            "(build it with robots.scene.workcell_spec)"
        )
    body = geom.parent
    if body.name != "world" and body.parent.name != "world":
        raise ArgumentValueError(f"table geom {geom_name!r} must belong to a body of the world")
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
    table_plane: bool = False,
    solver: ClothSolver | None = None,
    fine_bands: Sequence[FineBand] = (),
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
        :meth:`robots.cloth_runtime.Cloth.keypoints`.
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
    table_plane : bool
        Let the cloth meet the table top as a plane through it (a geom of the world, with the
        table top's friction and contact parameters) instead of the top's box: MuJoCo then
        collides each vertex with it, one contact per resting vertex, where the box meets each
        triangle at its corners (about five contacts per vertex, 4-5x the constraint rows;
        most of a resting cloth's step). The plane has no edges (cloth pushed beyond the top
        stays at its height) and the cloth then touches only the plane, itself and, with
        ``robot_contact``, the robot: no other scene geom (the basket). The fewer, softer
        contacts let the cloth slide differently: a resting step is ~2.5x faster, a fold
        episode ~10% (the carries dominate), and the placements of later fold steps change
        (``benchmarks/bench_sim.py``, README), hence not the pipeline's default.
    solver : ClothSolver, optional
        Solver settings for the whole scene (default: :class:`ClothSolver`'s defaults).
    fine_bands : sequence of robots.cloth_mesh.FineBand
        Strips of the outline (its own frame, m) meshed finer than ``fabric.edge_length``
        (:func:`robots.cloth_mesh.triangulate_outline`), e.g. along the creases of planned
        folds.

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
        raise ArgumentValueError(f"grasp_slots must be at least 1, got {grasp_slots}")
    if spec.body(f"{name}_v0") is not None or spec.flex(name) is not None:
        raise ArgumentValueError(f"the spec already has a garment named {name!r}")
    for arm, body in grasp_bodies.items():
        if spec.body(body) is None:
            raise ArgumentValueError(f"grasp body {body!r} of the {arm} arm is not in the spec")
    keypoint_names = list(keypoints)
    keypoint_points = np.array([keypoints[k] for k in keypoint_names], dtype=float).reshape(-1, 2)
    mesh, keypoint_ids = triangulate_outline(
        outline_m, fabric.edge_length, keep_points=keypoint_points, fine_bands=fine_bands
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
        raise ArgumentValueError(
            f"garment {name!r} is not on the table: point ({worst[0]:.3f}, {worst[1]:.3f}) m "
            f"lies outside the top x {table_x}, y {table_y}"
        )
    for low, high in _footprints(spec, "basket"):
        if np.any(np.all((xy >= low) & (xy <= high), axis=1)):
            raise ArgumentValueError(f"garment {name!r} overlaps the basket")
    z = table_z + fabric.radius + _SPAWN_GAP if height is None else float(height)
    if z < table_z + fabric.radius:
        raise ArgumentValueError(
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
    if table_plane:
        _add_table_plane(spec, name, table_geom, center, half)
        # the robot's geoms have contype 2, scene geoms 1: accept the plane, itself and,
        # where wanted, the robot
        flex.contype = ROBOTLESS_CONTYPE
        flex.conaffinity = ROBOTLESS_CONTYPE | TABLE_PLANE_CONTYPE | (2 if robot_contact else 0)
    # before the grasp equalities: their time constant follows the time step
    (ClothSolver() if solver is None else solver).apply(spec)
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


def _add_table_plane(
    spec: mujoco.MjSpec, name: str, table_geom: str, center: np.ndarray, half: np.ndarray
) -> None:
    top = spec.geom(table_geom)
    plane = spec.worldbody.add_geom()
    plane.name = f"{name}_table_plane"
    plane.type = mujoco.mjtGeom.mjGEOM_PLANE
    plane.pos = [float(center[0]), float(center[1]), float(center[2] + half[2])]
    plane.size = [float(half[0]), float(half[1]), 0.01]
    plane.contype = TABLE_PLANE_CONTYPE
    plane.conaffinity = 0
    # the cloth meets it as it met the top
    for attribute in ("friction", "solref", "solimp", "solmix", "priority", "condim", "margin"):
        setattr(plane, attribute, getattr(top, attribute))
    plane.gap = top.gap
    plane.group = 5  # not drawn: the table top is
    plane.rgba = [0.0, 0.0, 0.0, 0.0]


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
