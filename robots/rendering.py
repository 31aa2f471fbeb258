"""Offscreen rendering of MuJoCo cameras: RGB, metric depth, per-object segmentation masks."""

from __future__ import annotations

import os
from collections.abc import Sequence

import mujoco
import numpy as np

from robots.camera import PinholeCamera


def camera_from_mujoco(model: mujoco.MjModel, data: mujoco.MjData, name: str, *, height: int,
                       width: int) -> PinholeCamera:  # fmt: skip
    """The :class:`PinholeCamera` that a named MuJoCo camera renders with, at its current pose.

    Parameters
    ----------
    model, data : MuJoCo model and data (after ``mj_forward`` / ``mj_kinematics``).
    name : str
        Camera name.
    height, width : int
        Rendered image size, pixels.
    """
    camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
    if camera_id < 0:
        raise ValueError(f"the MuJoCo model has no camera named {name!r}")
    pose = np.eye(4)
    pose[:3, :3] = data.cam_xmat[camera_id].reshape(3, 3)
    pose[:3, 3] = data.cam_xpos[camera_id]
    extent = model.stat.extent
    return PinholeCamera(
        width=width,
        height=height,
        fovy_deg=float(model.cam_fovy[camera_id]),
        pose=pose,
        near=float(model.vis.map.znear * extent),
        far=float(model.vis.map.zfar * extent),
    )


class CameraRenderer:
    """Renders one MuJoCo model's cameras offscreen (owns an OpenGL context; call ``close``).

    Parameters
    ----------
    model : mujoco.MjModel
    height, width : int
        Image size, pixels (must fit the model's offscreen buffer, ``visual.global.offheight``
        and ``offwidth``).
    """

    def __init__(self, model: mujoco.MjModel, height: int, width: int) -> None:
        backend = os.environ.get("MUJOCO_GL", "")
        if not backend and not os.environ.get("DISPLAY"):
            raise RuntimeError(
                "no OpenGL backend: MUJOCO_GL must be set (e.g. 'egl') before mujoco is first "
                "imported; importing robots first sets it"
            )
        self.model = model
        self.height = height
        self.width = width
        self._renderer = mujoco.Renderer(model, height=height, width=width)

    def close(self) -> None:
        """Release the OpenGL context."""
        self._renderer.close()

    def __enter__(self) -> CameraRenderer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Colour image, (height, width, 3) uint8 RGB."""
        self._renderer.disable_depth_rendering()
        self._renderer.disable_segmentation_rendering()
        self._renderer.update_scene(data, camera)
        return self._renderer.render().copy()

    def depth(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Depth image, (height, width) float32, metres along the optical axis.

        MuJoCo's renderer turns the non-linear depth buffer into metric depth with the model's
        near / far clipping distances; pixels with nothing in view read the far distance.
        """
        self._renderer.enable_depth_rendering()
        self._renderer.update_scene(data, camera)
        depth = self._renderer.render().astype(np.float32)
        self._renderer.disable_depth_rendering()
        return depth

    def segmentation(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Geom id per pixel, (height, width) int32; -1 where no geom is seen."""
        self._renderer.enable_segmentation_rendering()
        self._renderer.update_scene(data, camera)
        ids = self._renderer.render()
        self._renderer.disable_segmentation_rendering()
        geom_ids = np.where(ids[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), ids[..., 0], -1)
        return geom_ids.astype(np.int32)


def body_masks(
    model: mujoco.MjModel, geom_ids: np.ndarray, bodies: Sequence[str]
) -> dict[str, np.ndarray]:
    """Per-object masks from a geom-id image: a body's mask covers its geoms and descendants'.

    Parameters
    ----------
    model : mujoco.MjModel
    geom_ids : np.ndarray, shape (H, W)
        From :meth:`CameraRenderer.segmentation`.
    bodies : sequence of str
        Body names (e.g. ``"table"``, ``"basket"``, ``"base"`` for the whole robot).

    Returns
    -------
    dict of str -> np.ndarray of bool, shape (H, W)
    """
    masks = {}
    geom_body = model.geom_bodyid
    for name in bodies:
        body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body_id < 0:
            raise ValueError(f"the MuJoCo model has no body named {name!r}")
        in_subtree = np.zeros(model.nbody, dtype=bool)
        for candidate in range(model.nbody):
            ancestor = candidate
            while ancestor > 0 and ancestor != body_id:
                ancestor = model.body_parentid[ancestor]
            in_subtree[candidate] = ancestor == body_id
        geoms = np.flatnonzero(in_subtree[geom_body])
        masks[name] = np.isin(geom_ids, geoms)
    return masks
