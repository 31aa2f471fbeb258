"""Scene obstacles as plain data (JSON-ready) and their coal collision geometry."""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

SHAPES = ("box", "sphere", "cylinder")


@dataclass(frozen=True)
class Obstacle:
    """A fixed obstacle in the world (= Baxter base) frame.

    Attributes
    ----------
    name : str
        Unique within a scene.
    shape : str
        ``"box"`` (size = full extents x, y, z), ``"sphere"`` (size = (radius,)) or
        ``"cylinder"`` (size = (radius, length), axis along the local z).
    size : tuple of float
        Metres, as described for ``shape``.
    position : tuple of float
        Centre, metres.
    rpy : tuple of float
        Roll, pitch, yaw of the obstacle frame, radians.
    """

    name: str
    shape: str
    size: tuple[float, ...]
    position: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        expected = {"box": 3, "sphere": 1, "cylinder": 2}
        if self.shape not in expected:
            raise ValueError(f"obstacle {self.name!r}: shape must be one of {SHAPES}")
        size = tuple(float(v) for v in self.size)
        if len(size) != expected[self.shape] or not all(v > 0.0 for v in size):
            raise ValueError(
                f"obstacle {self.name!r}: a {self.shape} needs {expected[self.shape]} positive "
                f"sizes, got {self.size}"
            )
        position = tuple(float(v) for v in self.position)
        rpy = tuple(float(v) for v in self.rpy)
        if len(position) != 3 or len(rpy) != 3:
            raise ValueError(f"obstacle {self.name!r}: position and rpy need 3 values each")
        if not np.all(np.isfinite(position + rpy)):
            raise ValueError(f"obstacle {self.name!r}: position and rpy must be finite")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "rpy", rpy)

    def placement(self) -> pin.SE3:
        """Pose of the obstacle frame in the world."""
        return pin.SE3(pin.rpy.rpyToMatrix(*self.rpy), np.array(self.position))

    def geometry(self) -> coal.CollisionGeometry:
        """The coal primitive of this obstacle."""
        if self.shape == "box":
            return coal.Box(*self.size)
        if self.shape == "sphere":
            return coal.Sphere(self.size[0])
        return coal.Cylinder(self.size[0], self.size[1])

    def to_collision_object(self) -> tuple[str, coal.CollisionGeometry, pin.SE3]:
        """``(name, geometry, placement)``, as ``BaxterModel.add_obstacles`` takes them."""
        return self.name, self.geometry(), self.placement()

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {
            "name": self.name,
            "shape": self.shape,
            "size": list(self.size),
            "position": list(self.position),
            "rpy": list(self.rpy),
        }

    @classmethod
    def from_dict(cls, data: dict) -> Obstacle:
        """Inverse of :meth:`to_dict`."""
        missing = [k for k in ("name", "shape", "size", "position") if k not in data]
        if missing:
            raise ValueError(f"obstacle JSON lacks the fields {missing}")
        return cls(
            str(data["name"]),
            str(data["shape"]),
            tuple(data["size"]),
            tuple(data["position"]),
            tuple(data.get("rpy", (0.0, 0.0, 0.0))),
        )


#: Top of the work table, metres (world z); the table spans x 0.45-1.45 m.
TABLE_TOP_Z = -0.15


def table() -> Obstacle:
    """The work table in front of Baxter: x 0.45-1.45 m, y -0.8-0.8 m, top at z = -0.15 m."""
    return Obstacle("table", "box", (1.0, 1.6, 0.05), (0.95, 0.0, TABLE_TOP_Z - 0.025))


def basket(
    centre_xy: tuple[float, float], *, inner: float = 0.3, height: float = 0.15
) -> list[Obstacle]:
    """An open basket standing on the table: a floor and four walls (1 cm thick).

    Parameters
    ----------
    centre_xy : tuple of float
        Centre of the basket on the table, metres.
    inner : float
        Inner side length, metres.
    height : float
        Wall height above the table, metres.
    """
    x, y = centre_xy
    wall = 0.01
    floor_z = TABLE_TOP_Z + wall / 2
    mid_z = TABLE_TOP_Z + height / 2
    outer = inner + 2 * wall
    offset = inner / 2 + wall / 2
    return [
        Obstacle("basket_floor", "box", (outer, outer, wall), (x, y, floor_z)),
        Obstacle("basket_wall_front", "box", (wall, outer, height), (x + offset, y, mid_z)),
        Obstacle("basket_wall_back", "box", (wall, outer, height), (x - offset, y, mid_z)),
        Obstacle("basket_wall_left", "box", (outer, wall, height), (x, y + offset, mid_z)),
        Obstacle("basket_wall_right", "box", (outer, wall, height), (x, y - offset, mid_z)),
    ]
