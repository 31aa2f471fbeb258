"""The workcell: Baxter, a table in reach, a storage basket, a cart, obstacles, an overhead camera.

One description (:class:`Workcell`) is the scene for both planning and simulation: its objects
are one list of :class:`robots.obstacles.Obstacle` (:func:`workcell_obstacles`), which becomes
the Pinocchio/coal collision world (``BaxterModel.add_obstacles``) and the MuJoCo geoms of
:func:`workcell_spec` (an ``MjSpec`` that other code may extend, e.g. with cloth, before
compiling), so that planners check exactly the geometry MuJoCo simulates. World frame =
Baxter's base frame (torso origin), metres; the pedestal stands on the floor at z = -0.924.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import mujoco
import numpy as np

from robots.camera import (
    KINECT_V2_FOVY_DEG,
    KINECT_V2_HEIGHT,
    KINECT_V2_RANGE,
    KINECT_V2_WIDTH,
    PinholeCamera,
    overhead_camera,
)
from robots.checks import ArgumentValueError
from robots.geometry import quaternion_from_rotation
from robots.mujoco_baxter import ActuatorGains, baxter_spec
from robots.obstacles import WORLD_BODY, Obstacle, add_obstacles_to_spec

FLOOR_Z = -0.924
OVERHEAD_CAMERA = "overhead"
TABLE_RGBA = (0.6, 0.45, 0.3, 1.0)
BASKET_RGBA = (0.2, 0.35, 0.8, 1.0)
CART_RGBA = (0.3, 0.6, 0.35, 1.0)
FLOOR_RGBA = (0.8, 0.8, 0.8, 1.0)
#: Half extents of the floor plane MuJoCo draws, metres (for collisions it is unbounded).
FLOOR_HALF_EXTENT = 3.0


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

    def top(self, *, name: str = "table_top", body: str | None = "table") -> Obstacle:
        """The top slab as an obstacle (``body`` as in :attr:`robots.obstacles.Obstacle.body`)."""
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        return Obstacle(
            name,
            "box",
            (x1 - x0, y1 - y0, self.thickness),
            (np.mean(self.x_range), np.mean(self.y_range), self.top_z - self.thickness / 2),
            body=body,
            rgba=TABLE_RGBA,
        )

    def legs(self, *, body: str | None = "table") -> list[Obstacle]:
        """The four legs, from the floor up to the top slab, named ``table_leg_0..3``."""
        cx, cy = np.mean(self.x_range), np.mean(self.y_range)
        hx, hy = np.diff(self.x_range)[0] / 2, np.diff(self.y_range)[0] / 2
        leg_height = self.top_z - self.thickness - FLOOR_Z
        half_leg = self.leg_width / 2
        return [
            Obstacle(
                f"table_leg_{i}",
                "box",
                (self.leg_width, self.leg_width, leg_height),
                (cx + sx * (hx - half_leg), cy + sy * (hy - half_leg), FLOOR_Z + leg_height / 2),
                body=body,
                rgba=TABLE_RGBA,
            )
            for i, (sx, sy) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1)))
        ]


#: How far below the surface a basket stands on cloth inside its walls still counts as in it, m.
SUNK_CLOTH = 0.03


@dataclass(frozen=True)
class Basket:
    """An open box (floor and four walls) standing on the table top.

    Attributes
    ----------
    center_xy : tuple of float
        Centre of its floor, metres (default: the table's front right corner, right arm).
    size : tuple of float
        Outer length (x), width (y) and height (z), metres.
    wall : float
        Wall and floor thickness, metres.
    hard_contact : bool
        Floor and walls meet cloth with hard contacts (:attr:`Obstacle.hard_contact`): cloth
        laid down under the gripper stays on the floor, not through it.
    """

    center_xy: tuple[float, float] = (0.7, -0.6)
    size: tuple[float, float, float] = (0.3, 0.3, 0.12)
    wall: float = 0.01
    hard_contact: bool = False

    def interior(self, base_z: float) -> tuple[np.ndarray, np.ndarray]:
        """The box that counts as inside the basket standing on a surface at ``base_z``:
        world ``(low, high)`` corners, metres, each (3,).

        Within its outer walls, from :data:`SUNK_CLOTH` below the surface (coarse cloth
        pressed onto the floor by items dropped on it sinks a few millimetres through floor and
        table; 6 mm was seen) to 5 cm above its rim (an item hanging over the rim is still in).
        """
        half = np.array(self.size[:2]) / 2.0
        center = np.asarray(self.center_xy, dtype=float)
        low = np.array([*(center - half), base_z - SUNK_CLOTH])
        high = np.array([*(center + half), base_z + self.size[2] + 0.05])
        return low, high

    def parts(self, base_z: float, *, one_body: bool = True) -> list[Obstacle]:
        """Floor and walls as obstacles, on a surface at height ``base_z`` (metres).

        Parts are named ``{kind}_floor``, ``{kind}_wall_front`` (+x), ``_back``, ``_left`` (+y)
        and ``_right`` (``kind``: ``basket`` or ``cart``); ``one_body`` groups them in one
        MuJoCo body of that name, else each part is a body of its own name.
        """
        name = type(self).__name__.lower()
        body = name if one_body else None
        bx, by = self.center_xy
        sx, sy, sz = self.size
        lx, ly, lz = sx / 2, sy / 2, sz / 2
        w = self.wall / 2
        parts = {
            "floor": ((sx, sy, self.wall), (bx, by, base_z + w)),
            "wall_front": ((self.wall, sy, sz), (bx + lx - w, by, base_z + lz)),
            "wall_back": ((self.wall, sy, sz), (bx - lx + w, by, base_z + lz)),
            "wall_left": ((sx, self.wall, sz), (bx, by + ly - w, base_z + lz)),
            "wall_right": ((sx, self.wall, sz), (bx, by - ly + w, base_z + lz)),
        }
        return [
            Obstacle(
                f"{name}_{part}",
                "box",
                size,
                position,
                body=body,
                rgba=self.rgba,
                hard_contact=self.hard_contact,
            )  # fmt: skip
            for part, (size, position) in parts.items()
        ]

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        """Colour in MuJoCo."""
        return BASKET_RGBA


@dataclass(frozen=True)
class Cart(Basket):
    """A laundry cart (bin): a deeper open box standing on the floor, beside the table.

    Same fields as :class:`Basket`; its parts are named ``cart_*`` in a body ``cart``.
    """

    center_xy: tuple[float, float] = (0.4, -1.05)
    size: tuple[float, float, float] = (0.5, 0.4, 0.6)
    wall: float = 0.015

    @property
    def rgba(self) -> tuple[float, float, float, float]:
        """Colour in MuJoCo."""
        return CART_RGBA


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
    """Sizes and poses of everything around Baxter (all configurable).

    Attributes
    ----------
    table : Table
    basket : Basket or None
        On the table top; None for none.
    cart : Cart or None
        On the floor; none by default.
    obstacles : tuple of Obstacle
        Any further fixed objects (names unique in the scene).
    camera : OverheadCamera
    """

    table: Table = field(default_factory=Table)
    basket: Basket | None = field(default_factory=Basket)
    camera: OverheadCamera = field(default_factory=OverheadCamera)
    cart: Cart | None = None
    obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        table = self.table
        if table.x_range[0] >= table.x_range[1] or table.y_range[0] >= table.y_range[1]:
            raise ArgumentValueError(f"table ranges must be increasing, got {table}")
        if not FLOOR_Z + table.thickness < table.top_z:
            raise ArgumentValueError(
                f"table top z={table.top_z} must be above the floor ({FLOOR_Z})"
            )
        for box in (self.basket, self.cart):
            if box is not None and min(box.size) <= 2 * box.wall:
                raise ArgumentValueError(
                    f"{type(box).__name__.lower()} walls are thicker than it is"
                )
        if self.basket is not None:
            low, high = _footprint(self.basket)
            if (
                low[0] < table.x_range[0]
                or high[0] > table.x_range[1]
                or low[1] < table.y_range[0]
                or high[1] > table.y_range[1]
            ):
                raise ArgumentValueError("the basket must stand entirely on the table top")
        if self.cart is not None:
            low, high = _footprint(self.cart)
            if (
                low[0] < table.x_range[1]
                and high[0] > table.x_range[0]
                and low[1] < table.y_range[1]
                and high[1] > table.y_range[0]
            ):
                raise ArgumentValueError(
                    "the cart stands on the floor: it must not overlap the table"
                )
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        names = [o.name for o in workcell_obstacles(self)]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ArgumentValueError(f"workcell object names repeat: {repeated}")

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

    def footprints_on_table(self, margin: float = 0.0) -> list[tuple[np.ndarray, np.ndarray]]:
        """World (x, y) boxes of what stands on the table top: the basket and every box
        obstacle whose bottom lies on the top (e.g. a second basket's floor and walls).

        Parameters
        ----------
        margin : float
            Grown by this much on every side, m (>= 0).

        Returns
        -------
        list of (ndarray, ndarray)
            ``(low, high)`` corners, each (2,), m.
        """
        if not margin >= 0.0:
            raise ArgumentValueError(f"margin must be >= 0, got {margin}")
        top = self.table.top_z
        boxes = []
        if self.basket is not None:
            boxes.append(_footprint(self.basket))
        for part in self.obstacles:
            if part.shape == "box" and abs(part.position[2] - part.size[2] / 2.0 - top) < 1e-3:
                # upright parts (no roll or pitch): yaw alone turns the footprint
                c, s = abs(np.cos(part.rpy[2])), abs(np.sin(part.rpy[2]))
                hx, hy = part.size[0] / 2.0, part.size[1] / 2.0
                half = np.array([c * hx + s * hy, s * hx + c * hy])
                center = np.asarray(part.position[:2], dtype=float)
                boxes.append((center - half, center + half))
        return [(low - margin, high + margin) for low, high in boxes]


def _footprint(box: Basket) -> tuple[np.ndarray, np.ndarray]:
    half = np.array(box.size[:2]) / 2
    center = np.array(box.center_xy)
    return center - half, center + half


def floor_obstacle() -> Obstacle:
    """The floor: a plane at :data:`FLOOR_Z` fixed to the world body, solid below."""
    return Obstacle(
        "floor",
        "plane",
        (FLOOR_HALF_EXTENT, FLOOR_HALF_EXTENT),
        (0.0, 0.0, FLOOR_Z),
        body=WORLD_BODY,
        rgba=FLOOR_RGBA,
    )


def workcell_obstacles(workcell: Workcell) -> list[Obstacle]:
    """Every object of the workcell: floor, table (top, legs), basket, cart, other obstacles.

    The one list that both ``BaxterModel.add_obstacles`` (planning) and :func:`workcell_spec`
    (simulation) are built from. The table's parts form MuJoCo body ``table``, the basket's
    ``basket`` and the cart's ``cart``.
    """
    table = workcell.table
    objects = [floor_obstacle(), table.top(), *table.legs()]
    if workcell.basket is not None:
        objects += workcell.basket.parts(table.top_z)
    if workcell.cart is not None:
        objects += workcell.cart.parts(FLOOR_Z)
    return objects + list(workcell.obstacles)


def workcell_spec(
    workcell: Workcell | None = None,
    *,
    cache: os.PathLike | str | None = None,
    gains: ActuatorGains | None = None,
) -> mujoco.MjSpec:
    """The workcell as an editable MuJoCo spec: Baxter, its objects, camera, lights.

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
        Geoms of :func:`workcell_obstacles` (static bodies ``table``, ``basket``, ...),
        camera :data:`OVERHEAD_CAMERA`; extend it before ``compile()``.
    """
    workcell = Workcell() if workcell is None else workcell
    spec = baxter_spec(cache=cache, gains=gains)
    add_obstacles_to_spec(spec, workcell_obstacles(workcell))
    world = spec.worldbody
    camera = workcell.overhead()
    mj_camera = world.add_camera()
    mj_camera.name = OVERHEAD_CAMERA
    mj_camera.pos = camera.pose[:3, 3].tolist()
    mj_camera.quat = quaternion_from_rotation(camera.pose[:3, :3])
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
