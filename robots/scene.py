"""The workcell: Baxter, a table in reach, a storage basket and an overhead RGB-D camera.

One description (:class:`Workcell`) gives both the MuJoCo scene (:func:`workcell_spec`, an
``MjSpec`` that other code may extend, e.g. with cloth, before compiling) and the same objects
as Pinocchio collision obstacles (:func:`workcell_obstacles`), so that planners check exactly
the geometry MuJoCo simulates. World frame = Baxter's base frame (torso origin), metres; the
pedestal stands on the floor at z = -0.924.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import coal
import mujoco
import numpy as np
import pinocchio as pin

from robots.camera import (
    KINECT_V2_FOVY_DEG,
    KINECT_V2_HEIGHT,
    KINECT_V2_RANGE,
    KINECT_V2_WIDTH,
    PinholeCamera,
    overhead_camera,
)
from robots.mujoco_baxter import ActuatorGains, baxter_spec

FLOOR_Z = -0.924
OVERHEAD_CAMERA = "overhead"


@dataclass(frozen=True)
class Table:
    """A table: a top slab on four legs standing on the floor.

    Attributes
    ----------
    x_range, y_range : tuple of float
        Extent of the top, metres (default: x 0.45-1.45 in front of Baxter, y -0.8-0.8).
    top_z : float
        Height of the top surface, metres.
    thickness : float
        Of the top slab, metres.
    leg_width : float
        Square legs, metres.
    """

    x_range: tuple[float, float] = (0.45, 1.45)
    y_range: tuple[float, float] = (-0.8, 0.8)
    top_z: float = -0.15
    thickness: float = 0.04
    leg_width: float = 0.05


@dataclass(frozen=True)
class Basket:
    """An open box standing on the table top.

    Attributes
    ----------
    center_xy : tuple of float
        Centre of its floor, metres (default: the table's front right corner, right arm).
    size : tuple of float
        Outer length (x), width (y) and height (z), metres.
    wall : float
        Wall and floor thickness, metres.
    """

    center_xy: tuple[float, float] = (0.7, -0.6)
    size: tuple[float, float, float] = (0.3, 0.3, 0.12)
    wall: float = 0.01


@dataclass(frozen=True)
class OverheadCamera:
    """The RGB-D camera above the table, looking straight down (image up = world +x).

    Attributes
    ----------
    center_xy : tuple of float
        Table point at the image centre, metres.
    height_above_table : float
        Metres above the table top.
    width, height : int
        Image size, pixels.
    fovy_deg : float
        Vertical field of view, degrees.
    near, far : float
        Depth clipping distances, metres.
    """

    center_xy: tuple[float, float] = (0.85, 0.0)
    height_above_table: float = 1.3
    width: int = KINECT_V2_WIDTH
    height: int = KINECT_V2_HEIGHT
    fovy_deg: float = KINECT_V2_FOVY_DEG
    near: float = KINECT_V2_RANGE[0]
    far: float = KINECT_V2_RANGE[1]


@dataclass(frozen=True)
class Workcell:
    """Sizes and poses of everything around Baxter (all configurable)."""

    table: Table = field(default_factory=Table)
    basket: Basket | None = field(default_factory=Basket)
    camera: OverheadCamera = field(default_factory=OverheadCamera)

    def __post_init__(self) -> None:
        table = self.table
        if table.x_range[0] >= table.x_range[1] or table.y_range[0] >= table.y_range[1]:
            raise ValueError(f"table ranges must be increasing, got {table}")
        if not FLOOR_Z + table.thickness < table.top_z:
            raise ValueError(f"table top z={table.top_z} must be above the floor ({FLOOR_Z})")
        if self.basket is not None:
            half = np.array(self.basket.size[:2]) / 2
            center = np.array(self.basket.center_xy)
            low, high = center - half, center + half
            if (
                low[0] < table.x_range[0]
                or high[0] > table.x_range[1]
                or low[1] < table.y_range[0]
                or high[1] > table.y_range[1]
            ):
                raise ValueError("the basket must stand entirely on the table top")
            if min(self.basket.size) <= 2 * self.basket.wall:
                raise ValueError("basket walls are thicker than the basket")

    def overhead(self) -> PinholeCamera:
        """The overhead camera as a :class:`PinholeCamera` (its pose in the world)."""
        camera = self.camera
        pinhole = overhead_camera(
            (camera.center_xy[0], camera.center_xy[1], self.table.top_z),
            camera.height_above_table,
            width=camera.width,
            height=camera.height,
            fovy_deg=camera.fovy_deg,
        )
        return PinholeCamera(
            pinhole.width, pinhole.height, pinhole.fovy_deg, pinhole.pose, camera.near, camera.far
        )


@dataclass(frozen=True)
class Block:
    """A box of the scene: which body it belongs to, half sizes and world pose."""

    body: str
    name: str
    half_size: np.ndarray
    position: np.ndarray
    rgba: tuple[float, float, float, float]


def workcell_blocks(workcell: Workcell) -> list[Block]:
    """Every box of the table and basket, in world coordinates (axis aligned)."""
    table = workcell.table
    wood = (0.6, 0.45, 0.3, 1.0)
    cx, cy = np.mean(table.x_range), np.mean(table.y_range)
    hx, hy = np.diff(table.x_range)[0] / 2, np.diff(table.y_range)[0] / 2
    blocks = [
        Block(
            "table",
            "table_top",
            np.array([hx, hy, table.thickness / 2]),
            np.array([cx, cy, table.top_z - table.thickness / 2]),
            wood,
        )
    ]
    leg_height = table.top_z - table.thickness - FLOOR_Z
    half_leg = table.leg_width / 2
    for i, (sx, sy) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
        blocks.append(
            Block(
                "table",
                f"table_leg_{i}",
                np.array([half_leg, half_leg, leg_height / 2]),
                np.array(
                    [cx + sx * (hx - half_leg), cy + sy * (hy - half_leg), FLOOR_Z + leg_height / 2]
                ),
                wood,
            )
        )
    if workcell.basket is not None:
        basket = workcell.basket
        blue = (0.2, 0.35, 0.8, 1.0)
        bx, by = basket.center_xy
        lx, ly, lz = (s / 2 for s in basket.size)
        w = basket.wall / 2
        floor = table.top_z
        parts = {
            "basket_floor": ([lx, ly, w], [bx, by, floor + w]),
            "basket_wall_front": ([w, ly, lz], [bx + lx - w, by, floor + lz]),
            "basket_wall_back": ([w, ly, lz], [bx - lx + w, by, floor + lz]),
            "basket_wall_left": ([lx, w, lz], [bx, by + ly - w, floor + lz]),
            "basket_wall_right": ([lx, w, lz], [bx, by - ly + w, floor + lz]),
        }
        for name, (half, position) in parts.items():
            blocks.append(Block("basket", name, np.array(half), np.array(position), blue))
    return blocks


def workcell_obstacles(workcell: Workcell) -> list[tuple[str, coal.CollisionGeometry, pin.SE3]]:
    """The workcell's boxes (and the floor) as obstacles for ``BaxterModel.add_obstacles``."""
    obstacles = [
        (block.name, coal.Box(*(2 * block.half_size)), pin.SE3(np.eye(3), block.position))
        for block in workcell_blocks(workcell)
    ]
    floor = coal.Halfspace(np.array([0.0, 0.0, 1.0]), FLOOR_Z)
    obstacles.append(("floor", floor, pin.SE3.Identity()))
    return obstacles


def workcell_spec(
    workcell: Workcell | None = None,
    *,
    cache: os.PathLike | str | None = None,
    gains: ActuatorGains | None = None,
) -> mujoco.MjSpec:
    """The workcell as an editable MuJoCo spec: Baxter, floor, table, basket, camera, lights.

    Parameters
    ----------
    workcell : Workcell, optional
        Defaults to ``Workcell()``.
    cache : path, optional
        Mesh cache folder (see :func:`robots.mesh_cache.cache_dir`).
    gains : ActuatorGains, optional

    Returns
    -------
    mujoco.MjSpec
        Bodies ``table`` and ``basket`` (static), camera :data:`OVERHEAD_CAMERA`; extend it
        before ``compile()``.
    """
    workcell = Workcell() if workcell is None else workcell
    spec = baxter_spec(cache=cache, gains=gains)
    world = spec.worldbody
    floor = world.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [3.0, 3.0, 0.05]
    floor.pos = [0.0, 0.0, FLOOR_Z]
    floor.rgba = [0.8, 0.8, 0.8, 1.0]
    bodies: dict[str, mujoco.MjsBody] = {}
    for block in workcell_blocks(workcell):
        if block.body not in bodies:
            bodies[block.body] = world.add_body(name=block.body)
        geom = bodies[block.body].add_geom()
        geom.name = block.name
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = block.half_size.tolist()
        geom.pos = block.position.tolist()
        geom.rgba = list(block.rgba)
    camera = workcell.overhead()
    mj_camera = world.add_camera()
    mj_camera.name = OVERHEAD_CAMERA
    mj_camera.pos = camera.pose[:3, 3].tolist()
    mj_camera.quat = _quaternion(camera.pose[:3, :3])
    mj_camera.fovy = camera.fovy_deg
    # MuJoCo's clipping distances are fractions of the model extent: fix the extent so that
    # they are the camera's near / far in metres
    spec.stat.extent = 1.0
    spec.visual.map.znear = camera.near
    spec.visual.map.zfar = camera.far
    spec.visual.global_.offwidth = max(camera.width, 640)
    spec.visual.global_.offheight = max(camera.height, 480)
    for position in ([0.9, 0.0, 1.8], [0.0, 1.5, 1.5]):
        light = world.add_light()
        light.pos = position
        light.dir = (np.array([0.9, 0.0, -0.15]) - np.array(position)).tolist()
        light.castshadow = False
    return spec


def _quaternion(rotation: np.ndarray) -> list[float]:
    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(rotation).ravel())
    return quaternion.tolist()
