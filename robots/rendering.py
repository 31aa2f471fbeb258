"""Offscreen rendering of MuJoCo cameras: RGB, metric depth, per-object segmentation masks.

Every render in the code base goes through :class:`CameraRenderer`, which chooses its OpenGL
back end when it starts (:func:`gl_backend`) and creates that context itself, so that nothing
has to set ``MUJOCO_GL`` before ``mujoco`` is first imported: a user's ``MUJOCO_GL`` is
respected, and headless EGL is the Linux default. (``mujoco.Renderer`` picks its back end
once, from ``MUJOCO_GL`` as it was when ``mujoco`` was imported.)
"""

from __future__ import annotations

import os
import platform
from collections.abc import Sequence

import mujoco
import numpy as np

from robots.camera import PinholeCamera
from robots.checks import ArgumentValueError

__all__ = [
    "CameraRenderer",
    "body_masks",
    "camera_from_mujoco",
    "gl_backend",
    "render_objects",
]

_DISABLED = ("disable", "disabled", "off", "false", "0")


def gl_backend() -> str:
    """The OpenGL back end a :class:`CameraRenderer` starts now.

    ``MUJOCO_GL`` when the user set it (``egl``, ``osmesa``, ``glfw``, ``cgl``, ...), else
    ``egl`` on Linux (headless, no display needed), ``cgl`` on macOS and ``glfw`` elsewhere.

    Raises
    ------
    RuntimeError
        ``MUJOCO_GL`` turns rendering off, or names a back end this system lacks.
    """
    chosen = os.environ.get("MUJOCO_GL", "").lower().strip()
    system = platform.system()
    if chosen in _DISABLED:
        raise RuntimeError(f"rendering is turned off (MUJOCO_GL={chosen!r})")
    if chosen in ("", "enable", "enabled", "on", "true", "1"):
        return {"Linux": "egl", "Darwin": "cgl"}.get(system, "glfw")
    valid = {"Linux": ("egl", "osmesa", "glfw", "glx"), "Darwin": ("cgl", "glfw")}
    if chosen not in valid.get(system, ("glfw", "wgl")):
        raise RuntimeError(f"MUJOCO_GL={chosen!r} is not an OpenGL back end on {system}")
    return chosen


def _gl_context(backend: str, width: int, height: int):
    """A new OpenGL context of ``backend`` with a ``width`` x ``height`` framebuffer."""
    # each back end is imported only when chosen: importing one (e.g. mujoco.egl, which sets
    # PyOpenGL's platform) commits the process to it
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    elif backend == "cgl":
        from mujoco.cgl import GLContext
    else:  # glfw, and the window-system back ends MuJoCo reaches through it (glx, wgl)
        from mujoco.glfw import GLContext
    return GLContext(width, height)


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
        raise ArgumentValueError(f"the MuJoCo model has no camera named {name!r}")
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
    max_geom : int
        Most geoms drawn in one scene.
    samples : int, optional
        Multisamples (anti-aliasing) of the offscreen buffer, >= 0; default: the model's
        ``visual.quality.offsamples`` (4 unless set). 0 renders ~2x faster in software OpenGL
        (no GPU), with jagged edges: for video frames, not for images that are measured.

    Raises
    ------
    ValueError
        The image does not fit the model's offscreen buffer.
    RuntimeError
        No OpenGL back end (see :func:`gl_backend`).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        height: int,
        width: int,
        *,
        max_geom: int = 10000,
        samples: int | None = None,
    ) -> None:
        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > buffer[0] or height > buffer[1]:
            raise ArgumentValueError(
                f"a {width} x {height} image does not fit the model's {buffer[0]} x {buffer[1]} "
                "offscreen buffer (visual.global offwidth / offheight)"
            )
        if samples is not None and samples < 0:
            raise ArgumentValueError(f"samples must be >= 0, got {samples}")
        self.model = model
        self.height = height
        self.width = width
        self.backend = gl_backend()
        self._scene = mujoco.MjvScene(model, maxgeom=max_geom)
        self._option = mujoco.MjvOption()
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._gl = _gl_context(self.backend, width, height)
        self._gl.make_current()
        # the context takes its multisampling from the model: lend it the count asked for
        model_samples = model.vis.quality.offsamples
        if samples is not None:
            model.vis.quality.offsamples = samples
        try:
            self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        finally:
            model.vis.quality.offsamples = model_samples
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR

    def close(self) -> None:
        """Release the OpenGL context (again: nothing)."""
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
            self._gl.free()

    def __enter__(self) -> CameraRenderer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _draw(self, data: mujoco.MjData, camera: str, *, segmented: bool) -> None:
        if self._context is None:
            raise RuntimeError("the renderer is closed")
        camera_id = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if camera_id < 0:
            raise ArgumentValueError(f"the MuJoCo model has no camera named {camera!r}")
        view = mujoco.MjvCamera()
        view.type = mujoco.mjtCamera.mjCAMERA_FIXED
        view.fixedcamid = camera_id
        everything = mujoco.mjtCatBit.mjCAT_ALL.value
        mujoco.mjv_updateScene(self.model, data, self._option, None, view, everything, self._scene)
        flags = self._scene.flags.copy()
        try:
            # segment colours draw each object in one flat colour; depth is read from the same
            # render (more accurate far away than a shaded one)
            if segmented:
                self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
                self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
            self._gl.make_current()
            mujoco.mjr_render(self._rect, self._scene, self._context)
        finally:
            np.copyto(self._scene.flags, flags)

    def rgb(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Colour image, (height, width, 3) uint8 RGB."""
        self._draw(data, camera, segmented=False)
        image = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(image, None, self._rect, self._context)
        # OpenGL's rows run bottom-up
        return np.flipud(image).copy()

    def depth(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Depth image, (height, width) float32, metres along the optical axis.

        The reversed-Z depth buffer is turned into metric depth with the model's near / far
        clipping distances; pixels with nothing in view read the far distance.
        """
        self._draw(data, camera, segmented=True)
        buffer = np.empty((self.height, self.width), dtype=np.float32)
        mujoco.mjr_readPixels(None, buffer, self._rect, self._context)
        extent = self.model.stat.extent
        if self._scene.camera[0].orthographic:
            raise ArgumentValueError(
                f"camera {camera!r} is orthographic: only perspective depth is read"
            )
        # the projection's coefficients in float32, as OpenGL computes them (glFrustum)
        far = np.float32(self.model.vis.map.zfar * extent)
        near = np.float32(self.model.vis.map.znear * extent)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        # reversed Z maps window depth to c' = -c / 2 - 1 / 2, d' = -d / 2; inverting it needs
        # float64 not to lose precision far away
        c = np.float32(-0.5) * c - np.float32(0.5)
        d = np.float32(-0.5) * d
        metric = (d / (buffer.astype(np.float64) + c)).astype(np.float32)
        return np.flipud(metric).copy()

    def objects(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Object id and object type (geom, flex, ...) per pixel, (height, width, 2) int32;
        ``(-1, -1)`` where nothing is seen."""
        self._draw(data, camera, segmented=True)
        colours = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(colours, None, self._rect, self._context)
        wide = colours.astype(np.uint32)
        segment = wide[..., 0] + wide[..., 1] * (1 << 8) + wide[..., 2] * (1 << 16)
        # segment colour 0 is the background; object k of the scene is drawn as k + 1
        lookup = np.full((self._scene.ngeom + 1, 2), -1, dtype=np.int32)
        drawn = [g for g in self._scene.geoms[: self._scene.ngeom] if g.segid != -1]
        segments = np.array([g.segid + 1 for g in drawn], dtype=np.int32)
        lookup[segments, 0] = np.array([g.objid for g in drawn], dtype=np.int32)
        lookup[segments, 1] = np.array([g.objtype for g in drawn], dtype=np.int32)
        return np.flipud(lookup[segment]).copy()

    def segmentation(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Geom id per pixel, (height, width) int32; -1 where no geom is seen."""
        ids = self.objects(data, camera)
        geom_ids = np.where(ids[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), ids[..., 0], -1)
        return geom_ids.astype(np.int32)


def render_objects(renderer: CameraRenderer, data: mujoco.MjData, camera: str) -> np.ndarray:
    """Segmentation render: object id and type (geom, flex, ...) per pixel, (H, W, 2) int32.

    :meth:`CameraRenderer.segmentation` keeps geoms only; cloth is a flex, so its masks come
    from this render (see :meth:`robots.cloth_runtime.Cloth.mask_from_segmentation`).
    """
    return renderer.objects(data, camera)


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
            raise ArgumentValueError(f"the MuJoCo model has no body named {name!r}")
        in_subtree = np.zeros(model.nbody, dtype=bool)
        for candidate in range(model.nbody):
            ancestor = candidate
            while ancestor > 0 and ancestor != body_id:
                ancestor = model.body_parentid[ancestor]
            in_subtree[candidate] = ancestor == body_id
        geoms = np.flatnonzero(in_subtree[geom_body])
        masks[name] = np.isin(geom_ids, geoms)
    return masks
