"""Random placement of a garment in an image: rotation, scale and translation."""

import numpy as np


def image_margin(image_size: tuple[int, int]) -> float:
    """Free border kept around a posed garment, pixels: 3 % of the shorter side, at least 2."""
    return max(2.0, 0.03 * min(image_size))


def sample_pose(
    outline: np.ndarray,
    image_size: tuple[int, int],
    *,
    rng: np.random.Generator,
    fill: float,
    max_rotation_deg: float,
) -> np.ndarray:
    """Sample a metre -> pixel similarity transform that places `outline` inside the image.

    The rotation is uniform in [-max_rotation_deg, max_rotation_deg]; the scale makes the
    rotated outline's bounding box span `fill` of the image inside the margin along its
    tighter axis; the translation is uniform among those keeping the garment inside the margin.

    Parameters
    ----------
    outline : (N, 2) float64, metres
    image_size : (width, height), pixels
    rng : numpy.random.Generator
    fill : float in (0, 1]
    max_rotation_deg : float, degrees

    Returns
    -------
    (3, 3) float64 affine matrix mapping homogeneous (x, y, 1) metres to pixels.
    """
    width, height = image_size
    margin = image_margin(image_size)
    theta = np.deg2rad(rng.uniform(-max_rotation_deg, max_rotation_deg))
    c, s = np.cos(theta), np.sin(theta)
    rotation = np.array([[c, -s], [s, c]])
    rotated = outline @ rotation.T
    low, high = rotated.min(axis=0), rotated.max(axis=0)
    span = high - low
    room = np.array([width - 1 - 2 * margin, height - 1 - 2 * margin])
    scale = fill * float(np.min(room / span))
    slack = room - scale * span
    offset = margin + rng.uniform(0.0, 1.0, 2) * slack - scale * low
    pose = np.eye(3)
    pose[:2, :2] = scale * rotation
    pose[:2, 2] = offset
    return pose


def apply_pose(points: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Map (M, 2) points through the (3, 3) affine `pose`; returns (M, 2) float64."""
    p = np.asarray(points, dtype=np.float64)
    return p @ pose[:2, :2].T + pose[:2, 2]
