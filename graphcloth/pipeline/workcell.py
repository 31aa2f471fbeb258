"""The workcells the pipelines use: for garments no basket, the overhead camera low over the
garment; for storage a basket per arm beside a pile that both arms reach; and a second camera
across the table for videos."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from robots.camera import look_at
from robots.geometry import UP, quaternion_from_rotation
from robots.scene import Basket, OverheadCamera, Table, Workcell, workcell_spec

__all__ = [
    "OVERHEAD_HEIGHT",
    "STORAGE_BASKETS",
    "STORAGE_BASKET_SIZE",
    "STORAGE_PILE_CENTER",
    "STORAGE_TABLE_X",
    "VIDEO_CAMERA",
    "add_video_camera",
    "even_lighting",
    "pipeline_spec",
    "pipeline_workcell",
    "storage_workcell",
]

VIDEO_CAMERA = "video"
#: Height of the overhead camera above the table, metres: low enough that a half-size
#: garment spans about 200 pixels, high enough (> 0.5 m, the depth range's near end) to see it
#: whole.
OVERHEAD_HEIGHT = 0.9


def pipeline_workcell(
    garment_xy: tuple[float, float],
    image_size: tuple[int, int] = (640, 480),
    *,
    table_x_range: tuple[float, float] | None = None,
) -> Workcell:
    """The table without basket, the overhead camera centred 5 cm beyond the garment's centre.

    Parameters
    ----------
    garment_xy : (float, float)
        World position of the garment's centre, metres.
    image_size : (int, int)
        Overhead image (width, height), pixels.
    table_x_range : (float, float), optional
        The table top's extent along x, metres (default :class:`robots.scene.Table`'s).
    """
    width, height = image_size
    camera = OverheadCamera(
        center_xy=(garment_xy[0] + 0.05, garment_xy[1]),
        height_above_table=OVERHEAD_HEIGHT,
        width=width,
        height=height,
    )
    table = Table() if table_x_range is None else Table(x_range=tuple(table_x_range))
    return Workcell(table=table, basket=None, camera=camera)


#: Where the storage pile is dropped, world (x, y), m: centred between Baxter's arms and as near
#: as the default table's front edge (x = 0.45) let a hand-towel-sized item lie flat. Top-down
#: grasps at the table (Pinocchio IK, then a 10 cm straight descent, collision-free) reach x
#: 0.45-0.80 m with the arm on the item's side for |y| <= 0.4 m; beyond x 0.85 neither arm
#: reaches (a 5 cm grid of IK solves with the storage planners; tests/test_pipeline_store.py
#: checks the pile centre and the baskets).
STORAGE_PILE_CENTER = (0.65, 0.0)
#: Centre (x, y) of each arm's basket on the table, m: beside the pile on the arm's side, its
#: inner wall 0.42 m from the middle (clear of the pile's items), and within that arm's reach
#: for the release above its rim.
STORAGE_BASKETS = {"right": (0.63, -0.57), "left": (0.63, 0.57)}
#: Outer size of each storage basket (x, y, z), m: the workcell's default basket.
STORAGE_BASKET_SIZE = (0.3, 0.3, 0.12)
#: The storage table's extent along x, m: the default table's (from x = 0.45) reaches 0.15 m
#: further towards Baxter. A settled 7-item pile keeps spreading as it creeps (an item's
#: nearest vertex moved from x 0.489 to 0.456 m in 11 simulated seconds on tuning pile 402),
#: and items let go of over the default table's front edge fell to the floor (held-out pile
#: 521); the arms' parked poses stay clear of the longer top.
STORAGE_TABLE_X = (0.30, 1.45)


def storage_workcell(
    image_size: tuple[int, int] = (320, 240), *, camera_height: float = 0.95
) -> Workcell:
    """The storage workcell: the table (:data:`STORAGE_TABLE_X`), a basket per arm
    (:data:`STORAGE_BASKETS`) and the overhead camera above the pile's centre
    (:data:`STORAGE_PILE_CENTER`).

    The right arm's basket is the workcell's ``basket``; the left arm's is the same box among
    its ``obstacles``, its parts named ``basket_left_*`` in a body ``basket_left`` (planners
    and MuJoCo see both).

    Parameters
    ----------
    image_size : (int, int)
        Overhead image (width, height), pixels.
    camera_height : float
        Overhead camera height above the table top, m (0.95 as in the pile dataset, so that
        segmenters trained there see items at the same scale).
    """
    width, height = image_size
    camera = OverheadCamera(
        center_xy=STORAGE_PILE_CENTER,
        height_above_table=camera_height,
        width=width,
        height=height,
    )
    # hard contacts: a held item laid down onto the soft 1 cm floor went through it and the
    # table top (README "Storing a pile", fourteenth pass)
    right, left_basket = (
        Basket(center_xy=STORAGE_BASKETS[arm], size=STORAGE_BASKET_SIZE, hard_contact=True)
        for arm in ("right", "left")
    )
    table = Table(x_range=STORAGE_TABLE_X)
    top = table.top_z
    left = tuple(
        replace(part, name=part.name.replace("basket", "basket_left", 1), body="basket_left")
        for part in left_basket.parts(top)
    )
    return Workcell(table=table, basket=right, obstacles=left, camera=camera)


def add_video_camera(spec: mujoco.MjSpec, workcell: Workcell) -> None:
    """Add :data:`VIDEO_CAMERA`: across the table from Baxter, looking at the garment and arms."""
    target = np.array([*workcell.camera.center_xy, workcell.table.top_z])
    eye = target + np.array([0.95, 0.0, 0.75])
    pose = look_at(eye, target, up=UP)
    camera = spec.worldbody.add_camera()
    camera.name = VIDEO_CAMERA
    camera.pos = eye.tolist()
    camera.quat = quaternion_from_rotation(pose[:3, :3])
    camera.fovy = 55.0


def even_lighting(spec: mujoco.MjSpec) -> None:
    """Make the scene's lights directional and without highlights, in place.

    The workcell's spot lights leave a bright pool in the middle of the table, which a
    segmentation that models the background by its border colour takes for a garment;
    directional light without highlights shades the table evenly.
    """
    for light in spec.lights:
        light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
        light.dir = [0.2, 0.0, -1.0]
        light.specular = [0.0, 0.0, 0.0]
        light.diffuse = [0.45, 0.45, 0.45]
    # the headlight sits at the camera: its highlight would follow the camera's view centre
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]


def pipeline_spec(workcell: Workcell, *, cache: str | None = None) -> mujoco.MjSpec:
    """:func:`robots.scene.workcell_spec` with even lighting and :data:`VIDEO_CAMERA` added."""
    spec = workcell_spec(workcell, cache=cache)
    even_lighting(spec)
    add_video_camera(spec, workcell)
    return spec
