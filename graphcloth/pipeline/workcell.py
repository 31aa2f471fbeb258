"""The workcell the pipelines use: no basket, the overhead camera low over the garment, and a
second camera across the table for videos."""

from __future__ import annotations

import mujoco
import numpy as np

from robots.camera import look_at
from robots.geometry import UP, quaternion_from_rotation
from robots.scene import OverheadCamera, Workcell, workcell_spec

__all__ = [
    "OVERHEAD_HEIGHT",
    "VIDEO_CAMERA",
    "add_video_camera",
    "even_lighting",
    "pipeline_spec",
    "pipeline_workcell",
]

VIDEO_CAMERA = "video"
#: Height of the overhead camera above the table, metres: low enough that a half-size
#: garment spans about 200 pixels, high enough (> 0.5 m, the depth range's near end) to see it
#: whole.
OVERHEAD_HEIGHT = 0.9


def pipeline_workcell(
    garment_xy: tuple[float, float], image_size: tuple[int, int] = (640, 480)
) -> Workcell:
    """The table without basket, the overhead camera centred 5 cm beyond the garment's centre.

    Parameters
    ----------
    garment_xy : (float, float)
        World position of the garment's centre, metres.
    image_size : (int, int)
        Overhead image (width, height), pixels.
    """
    width, height = image_size
    camera = OverheadCamera(
        center_xy=(garment_xy[0] + 0.05, garment_xy[1]),
        height_above_table=OVERHEAD_HEIGHT,
        width=width,
        height=height,
    )
    return Workcell(basket=None, camera=camera)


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
