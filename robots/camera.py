"""Pinhole cameras: intrinsics and pose, pixel + depth <-> world points.

Conventions: the camera frame is MuJoCo's (and OpenGL's): x right, y up, the camera looks along
its -z axis. Pixel coordinates are (u, v) = (column, row) with the centre of the top-left pixel
at (0, 0). Depth is the distance along the optical axis (metres), as in a depth image.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robots.checks import (
    ArgumentTypeError,
    ArgumentValueError,
    check_integer,
    check_number,
    check_vector,
)

#: Default image size (rows, columns) and vertical field of view. Shaped after the Kinect v2
#: depth sensor of the reference experiments (60 deg vertical field of view, 0.5-4.5 m range).
KINECT_V2_HEIGHT = 480
KINECT_V2_WIDTH = 640
KINECT_V2_FOVY_DEG = 60.0
KINECT_V2_RANGE = (0.5, 4.5)
#: Largest image side, pixels, that a camera may have.
MAX_IMAGE_SIDE = 65536


def _numbers(value, name: str) -> np.ndarray:
    """``value`` as a float array; ``TypeError`` naming ``name`` for strings and non-numbers."""
    if isinstance(value, str | bytes | dict):
        raise ArgumentTypeError(f"{name} must be numbers, got {type(value).__name__}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ArgumentTypeError(f"{name} must be numbers, got {value!r}") from error


def look_at(
    eye: Sequence[float], target: Sequence[float], up: Sequence[float] = (1.0, 0.0, 0.0)
) -> np.ndarray:
    """Camera-to-world pose of a camera at ``eye`` looking at ``target``.

    Parameters
    ----------
    eye, target : array_like, shape (3,)
        World points, metres.
    up : array_like, shape (3,)
        World direction that appears upwards in the image (must not be parallel to the view).

    Returns
    -------
    np.ndarray, shape (4, 4)
    """
    eye = check_vector(eye, "eye", length=3)
    forward = check_vector(target, "target", length=3) - eye
    if np.linalg.norm(forward) < 1e-9:
        raise ArgumentValueError("camera eye and target coincide")
    forward /= np.linalg.norm(forward)
    up_vector = check_vector(up, "up", length=3, nonzero=True)
    right = np.cross(forward, up_vector)
    if np.linalg.norm(right) < 1e-9:
        raise ArgumentValueError("camera up direction is parallel to the viewing direction")
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    pose = np.eye(4)
    pose[:3, 0] = right
    pose[:3, 1] = true_up
    pose[:3, 2] = -forward
    pose[:3, 3] = eye
    return pose


@dataclass(frozen=True)
class PinholeCamera:
    """An ideal pinhole camera with square pixels.

    Attributes
    ----------
    width, height : int
        Image size in pixels.
    fovy_deg : float
        Vertical field of view, degrees.
    pose : np.ndarray, shape (4, 4)
        Camera-to-world transform (camera frame: x right, y up, looking along -z).
    near, far : float
        Clipping distances of the rendered depth, metres.
    """

    width: int
    height: int
    fovy_deg: float
    pose: np.ndarray
    near: float = KINECT_V2_RANGE[0]
    far: float = KINECT_V2_RANGE[1]

    def __post_init__(self) -> None:
        check_integer(self.width, "width", minimum=1, maximum=MAX_IMAGE_SIDE)
        check_integer(self.height, "height", minimum=1, maximum=MAX_IMAGE_SIDE)
        check_number(
            self.fovy_deg,
            "fovy_deg (vertical field of view, degrees)",
            minimum=0.0,
            maximum=180.0,
            low_open=True,
            high_open=True,
        )
        check_number(self.near, "near", minimum=0.0, low_open=True)
        check_number(self.far, "far", minimum=0.0, low_open=True)
        if not self.near < self.far:
            raise ArgumentValueError(f"need 0 < near < far, got near={self.near}, far={self.far}")
        if isinstance(self.pose, str | bytes | dict):
            raise ArgumentTypeError(
                f"camera pose must be a (4, 4) array, got {type(self.pose).__name__}"
            )
        try:
            pose = np.asarray(self.pose, dtype=float)
        except (TypeError, ValueError) as error:
            raise ArgumentTypeError(
                f"camera pose must be a (4, 4) array, got {self.pose!r}"
            ) from error
        if (
            pose.shape != (4, 4)
            or not np.isfinite(pose).all()
            or not np.allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3))
            or not np.allclose(pose[3], [0.0, 0.0, 0.0, 1.0])
        ):
            raise ArgumentValueError("camera pose must be a finite (4, 4) rigid transform")
        object.__setattr__(self, "pose", pose)

    @property
    def focal(self) -> float:
        """Focal length in pixels (same for both axes)."""
        return 0.5 * self.height / np.tan(np.radians(self.fovy_deg) / 2.0)

    @property
    def intrinsics(self) -> np.ndarray:
        """Matrix K, shape (3, 3), for an image whose rows grow downwards."""
        return np.array(
            [
                [self.focal, 0.0, (self.width - 1) / 2.0],
                [0.0, self.focal, (self.height - 1) / 2.0],
                [0.0, 0.0, 1.0],
            ]
        )

    def pixel_to_world(
        self, u: np.ndarray | float, v: np.ndarray | float, depth: np.ndarray | float
    ) -> np.ndarray:
        """Back-project pixels with their depth to world points.

        Parameters
        ----------
        u, v : float or array_like, shape (N,)
            Column and row, pixels.
        depth : float or array_like, shape (N,)
            Distance along the optical axis, metres (> 0).

        Returns
        -------
        np.ndarray, shape (3,) or (N, 3)
            World points, metres.
        """
        u_arr, v_arr, depth_arr = np.broadcast_arrays(
            _numbers(u, "u"), _numbers(v, "v"), _numbers(depth, "depth")
        )
        if not (np.isfinite(u_arr).all() and np.isfinite(v_arr).all()):
            raise ArgumentValueError("pixel coordinates u, v must be finite")
        if not np.all(np.isfinite(depth_arr)) or np.any(depth_arr <= 0.0):
            raise ArgumentValueError("depth must be finite and positive")
        k = self.intrinsics
        x = (u_arr - k[0, 2]) / self.focal * depth_arr
        y = -(v_arr - k[1, 2]) / self.focal * depth_arr
        camera_points = np.stack([x, y, -depth_arr], axis=-1)
        return camera_points @ self.pose[:3, :3].T + self.pose[:3, 3]

    def depth_to_points(self, depth: np.ndarray) -> np.ndarray:
        """Every pixel of a depth image back-projected to its world point.

        Parameters
        ----------
        depth : array_like, shape (H, W)
            Distance along the optical axis, metres; a pixel with no valid depth (NaN, inf,
            <= 0: nothing seen) has no point.

        Returns
        -------
        np.ndarray, shape (H, W, 3)
            World points, metres; NaN where the depth is invalid.
        """
        depth = np.asarray(depth, dtype=float)
        if depth.ndim != 2:
            raise ArgumentValueError(f"depth must be an (H, W) image, got shape {depth.shape}")
        with np.errstate(invalid="ignore"):
            valid = np.isfinite(depth) & (depth > 0.0)
        rows, cols = np.nonzero(valid)
        points = np.full((*depth.shape, 3), np.nan)
        points[rows, cols] = self.pixel_to_world(cols, rows, depth[rows, cols])
        return points

    def world_to_pixel(self, points: np.ndarray | Sequence[float]) -> np.ndarray:
        """Project world points into the image.

        Parameters
        ----------
        points : array_like, shape (3,) or (N, 3)
            World points, metres.

        Returns
        -------
        np.ndarray, shape (3,) or (N, 3)
            (u, v, depth): column, row (pixels, may fall outside the image) and depth (metres).

        Raises
        ------
        ValueError
            If a point lies behind the camera.
        """
        array = _numbers(points, "points")
        if array.ndim not in (1, 2) or array.shape[-1] != 3:
            raise ArgumentValueError(f"points must have shape (3,) or (N, 3), got {array.shape}")
        if not np.isfinite(array).all():
            raise ArgumentValueError("points must be finite")
        camera_points = (array - self.pose[:3, 3]) @ self.pose[:3, :3]
        depth = -camera_points[..., 2]
        if np.any(depth <= 0.0):
            raise ArgumentValueError("a point lies behind the camera")
        k = self.intrinsics
        u = k[0, 2] + self.focal * camera_points[..., 0] / depth
        v = k[1, 2] - self.focal * camera_points[..., 1] / depth
        return np.stack([u, v, depth], axis=-1)

    def in_image(self, uv: np.ndarray) -> np.ndarray:
        """Whether pixel coordinates (..., 2+) fall inside the image."""
        array = np.asarray(uv, dtype=float)
        return (
            (array[..., 0] > -0.5)
            & (array[..., 0] < self.width - 0.5)
            & (array[..., 1] > -0.5)
            & (array[..., 1] < self.height - 0.5)
        )


def overhead_camera(
    center: Sequence[float],
    height_above: float,
    *,
    width: int = KINECT_V2_WIDTH,
    height: int = KINECT_V2_HEIGHT,
    fovy_deg: float = KINECT_V2_FOVY_DEG,
) -> PinholeCamera:
    """A camera straight above ``center`` looking down, image up = world +x (away from Baxter).

    Parameters
    ----------
    center : array_like, shape (3,)
        World point at the image centre, metres.
    height_above : float
        Camera height above ``center``, metres (> 0).
    width, height : int
        Image size, pixels.
    fovy_deg : float
        Vertical field of view, degrees.
    """
    check_number(height_above, "height_above", minimum=0.0, low_open=True)
    target = check_vector(center, "center", length=3)
    eye = target + np.array([0.0, 0.0, height_above])
    return PinholeCamera(width, height, fovy_deg, look_at(eye, target, up=(1.0, 0.0, 0.0)))
