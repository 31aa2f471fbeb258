"""Fixed scene objects as plain data, and the two worlds made from them.

An :class:`Obstacle` (a box, sphere, cylinder or plane at a pose in the world) is the one
description of a static object. The same list becomes the coal collision geometry that
Pinocchio plans against (:meth:`Obstacle.geometry`, ``BaxterModel.add_obstacles``) and the
MuJoCo geoms that are simulated (:func:`add_obstacles_to_spec`), so that planning and
simulation see the same scene. World frame = Baxter's base frame, metres.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import coal
import numpy as np
import pinocchio as pin

from robots.checks import ArgumentValueError, as_float_array
from robots.geometry import UP, quaternion_from_rotation

if TYPE_CHECKING:
    import mujoco

__all__ = [
    "DEFAULT_RGBA",
    "HARD_SOLIMP",
    "HARD_SOLREF",
    "SHAPES",
    "WORLD_BODY",
    "Obstacle",
    "add_obstacles_to_spec",
]

SHAPES = ("box", "sphere", "cylinder", "plane")
_SIZE_COUNT = {"box": 3, "sphere": 1, "cylinder": 2, "plane": 2}
#: Colour of an obstacle that names none.
DEFAULT_RGBA: tuple[float, float, float, float] = (0.55, 0.55, 0.6, 1.0)
#: Contact parameters of an ``Obstacle(hard_contact=True)``: MuJoCo ``solref`` (time
#: constant, s; damping ratio) and ``solimp``, those of the cloth grasp's connect equalities
#: at Baxter's 2 ms step (:mod:`robots.cloth_model`; MuJoCo keeps a time constant of at least
#: two steps).
HARD_SOLREF: tuple[float, float] = (0.004, 1.0)
HARD_SOLIMP: tuple[float, float, float, float, float] = (0.99, 0.999, 0.001, 0.5, 2.0)
#: ``Obstacle.body`` for a geom fixed to MuJoCo's world body itself (e.g. the floor).
WORLD_BODY = "world"
# Grid spacing MuJoCo draws on a plane, metres (rendering only).
_PLANE_GRID = 0.05


@dataclass(frozen=True)
class Obstacle:
    """A fixed object in the world (= Baxter base) frame.

    Attributes
    ----------
    name : str
        Unique within a scene; the name of its coal geometry and MuJoCo geom.
    shape : str
        ``"box"`` (size = full extents x, y, z), ``"sphere"`` (size = (radius,)),
        ``"cylinder"`` (size = (radius, length), axis along the local z) or ``"plane"``
        (size = half extents x, y drawn by MuJoCo; for collisions the solid half-space below
        the local x-y plane, unbounded).
    size : tuple of float
        Metres, as described for ``shape``.
    position : tuple of float
        Centre (a plane: a point on it), metres.
    rpy : tuple of float
        Roll, pitch, yaw of the obstacle frame, radians.
    body : str, optional
        MuJoCo body that holds the geom: obstacles naming the same body are one object (the
        table and its legs), :data:`WORLD_BODY` fixes the geom to the world body; default: a
        body of the obstacle's own name.
    rgba : tuple of float
        Colour in MuJoCo, each in [0, 1].
    hard_contact : bool
        MuJoCo contacts with this geom as stiff as the cloth grasp's equalities
        (:data:`HARD_SOLREF`, :data:`HARD_SOLIMP`; it takes priority over what it touches),
        instead of MuJoCo's default soft ones (time constant 20 ms, impedance 0.9-0.95). A
        soft contact yields to a cloth vertex in proportion to how hard the rest of the cloth
        pushes it: a held cloth lowered onto the soft 1 cm floor of a storage basket went
        6.5 cm through floor and table top (tuning pile 1006, README "Storing a pile").
    """

    name: str
    shape: str
    size: tuple[float, ...]
    position: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    body: str | None = None
    rgba: tuple[float, float, float, float] = DEFAULT_RGBA
    hard_contact: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.shape, str) or self.shape not in SHAPES:
            raise ArgumentValueError(f"obstacle {self.name!r}: shape must be one of {SHAPES}")
        count = _SIZE_COUNT[self.shape]
        size = tuple(map(float, as_float_array(self.size, f"obstacle {self.name!r} size").ravel()))
        if len(size) != count or not all(v > 0.0 and np.isfinite(v) for v in size):
            raise ArgumentValueError(
                f"obstacle {self.name!r}: a {self.shape} needs {count} positive finite sizes, "
                f"got {self.size}"
            )
        position = tuple(
            map(float, as_float_array(self.position, f"obstacle {self.name!r} position").ravel())
        )
        rpy = tuple(map(float, as_float_array(self.rpy, f"obstacle {self.name!r} rpy").ravel()))
        if len(position) != 3 or len(rpy) != 3:
            raise ArgumentValueError(f"obstacle {self.name!r}: position and rpy need 3 values each")
        if not np.all(np.isfinite(position + rpy)):
            raise ArgumentValueError(f"obstacle {self.name!r}: position and rpy must be finite")
        rgba = tuple(map(float, as_float_array(self.rgba, f"obstacle {self.name!r} rgba").ravel()))
        if len(rgba) != 4 or not all(0.0 <= v <= 1.0 for v in rgba):
            raise ArgumentValueError(f"obstacle {self.name!r}: rgba must be 4 values in [0, 1]")
        if not isinstance(self.hard_contact, bool):
            raise ArgumentValueError(f"obstacle {self.name!r}: hard_contact must be a bool")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "rpy", rpy)
        object.__setattr__(self, "rgba", rgba)

    def rotation(self) -> np.ndarray:
        """Orientation of the obstacle frame in the world, shape (3, 3)."""
        return pin.rpy.rpyToMatrix(*self.rpy)

    def placement(self) -> pin.SE3:
        """Pose of the obstacle frame in the world."""
        return pin.SE3(self.rotation(), np.array(self.position))

    def geometry(self) -> coal.CollisionGeometry:
        """The coal primitive of this obstacle, in its own frame."""
        if self.shape == "box":
            return coal.Box(*self.size)
        if self.shape == "sphere":
            return coal.Sphere(self.size[0])
        if self.shape == "cylinder":
            return coal.Cylinder(self.size[0], self.size[1])
        # the solid side {p : UP . p <= 0} of the local frame
        return coal.Halfspace(UP.copy(), 0.0)

    def to_dict(self) -> dict:
        """Plain-JSON form (``body``, ``rgba`` and ``hard_contact`` only where they are not
        the defaults)."""
        data = {
            "name": self.name,
            "shape": self.shape,
            "size": list(self.size),
            "position": list(self.position),
            "rpy": list(self.rpy),
        }
        if self.body is not None:
            data["body"] = self.body
        if self.rgba != DEFAULT_RGBA:
            data["rgba"] = list(self.rgba)
        if self.hard_contact:
            data["hard_contact"] = True
        return data

    @classmethod
    def from_dict(cls, data: dict) -> Obstacle:
        """Inverse of :meth:`to_dict`; raises ValueError naming a missing field."""
        missing = [k for k in ("name", "shape", "size", "position") if k not in data]
        if missing:
            raise ArgumentValueError(f"obstacle JSON lacks the fields {missing}")
        return cls(
            str(data["name"]),
            str(data["shape"]),
            tuple(data["size"]),
            tuple(data["position"]),
            tuple(data.get("rpy", (0.0, 0.0, 0.0))),
            body=None if data.get("body") is None else str(data["body"]),
            rgba=tuple(data.get("rgba", DEFAULT_RGBA)),
            hard_contact=data.get("hard_contact", False),
        )


def _mujoco_size(obstacle: Obstacle) -> list[float]:
    if obstacle.shape == "box":
        return [v / 2 for v in obstacle.size]
    if obstacle.shape == "sphere":
        return [obstacle.size[0], 0.0, 0.0]
    if obstacle.shape == "cylinder":
        return [obstacle.size[0], obstacle.size[1] / 2, 0.0]
    return [obstacle.size[0], obstacle.size[1], _PLANE_GRID]


def add_obstacles_to_spec(spec: mujoco.MjSpec, obstacles: Sequence[Obstacle]) -> mujoco.MjSpec:
    """Add obstacles to a MuJoCo spec as static geoms, in order, in place.

    Parameters
    ----------
    spec : mujoco.MjSpec
        E.g. :func:`robots.mujoco_baxter.baxter_spec`.
    obstacles : sequence of Obstacle
        Each becomes a geom of its name, in the body it names (created, at the world origin,
        when first named; see :attr:`Obstacle.body`).

    Returns
    -------
    mujoco.MjSpec
        ``spec`` itself.

    Raises
    ------
    ValueError
        A geom name is already taken in the spec, or a new body's name is.
    """
    import mujoco  # noqa: F811 (the planning side of this module needs no MuJoCo)

    types = {
        "box": mujoco.mjtGeom.mjGEOM_BOX,
        "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
        "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
        "plane": mujoco.mjtGeom.mjGEOM_PLANE,
    }
    bodies = {}
    for obstacle in obstacles:
        if spec.geom(obstacle.name) is not None:
            raise ArgumentValueError(f"the MuJoCo spec already has a geom named {obstacle.name!r}")
        body_name = obstacle.name if obstacle.body is None else obstacle.body
        if body_name == WORLD_BODY:
            body = spec.worldbody
        elif body_name in bodies:
            body = bodies[body_name]
        else:
            if spec.body(body_name) is not None:
                raise ArgumentValueError(f"the MuJoCo spec already has a body named {body_name!r}")
            body = bodies[body_name] = spec.worldbody.add_body(name=body_name)
        geom = body.add_geom()
        geom.name = obstacle.name
        geom.type = types[obstacle.shape]
        geom.size = _mujoco_size(obstacle)
        geom.pos = list(obstacle.position)
        if any(obstacle.rpy):
            geom.quat = quaternion_from_rotation(obstacle.rotation())
        geom.rgba = list(obstacle.rgba)
        if obstacle.hard_contact:
            geom.solref = list(HARD_SOLREF)
            geom.solimp = list(HARD_SOLIMP)
            geom.priority = 1  # its parameters, not a mix with the cloth's soft ones
    return spec
