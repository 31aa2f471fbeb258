"""Seeing the garment: overhead RGB-D image -> garment mask -> pixels + depth -> world points.

The garment mask is segmented inside the table region of the image only (the table top seen
from above, shrunk by a margin), so that the floor and the robot around the table are never
taken for the garment; the mask is then placed back in the full image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graphcloth.masks import MaskError, garment_mask
from robots.camera import PinholeCamera
from robots.checks import ArgumentValueError
from robots.scene import Table

__all__ = [
    "Observation",
    "PerceptionError",
    "segment_garment",
    "surface_point",
    "table_region",
]


class PerceptionError(ValueError):
    """The image does not show what a pipeline step needs (no garment, no depth under a node)."""


@dataclass(frozen=True, eq=False)
class Observation:
    """One overhead RGB-D view and the garment mask found in it.

    Attributes
    ----------
    rgb : np.ndarray, shape (H, W, 3), uint8
    depth : np.ndarray, shape (H, W), float32
        Metres along the optical axis.
    mask : np.ndarray, shape (H, W), bool
        Garment pixels.
    camera : PinholeCamera
        The camera that took the view (pose in the world frame).
    """

    rgb: np.ndarray
    depth: np.ndarray
    mask: np.ndarray
    camera: PinholeCamera


def table_region(
    camera: PinholeCamera, table: Table, *, margin: float = 0.03
) -> tuple[slice, slice]:
    """Rows and columns of the image that see the table top, ``margin`` metres inside its edges.

    Parameters
    ----------
    camera : PinholeCamera
        A camera looking down at the table.
    table : Table
    margin : float
        Metres cut from every edge of the table top (>= 0).

    Returns
    -------
    (slice, slice)
        Row and column ranges, clipped to the image.
    """
    if margin < 0:
        raise ArgumentValueError(f"margin must be >= 0, got {margin}")
    (x0, x1), (y0, y1) = table.x_range, table.y_range
    if x1 - x0 <= 2 * margin or y1 - y0 <= 2 * margin:
        raise ArgumentValueError(f"margin {margin} m leaves nothing of the table top")
    corners = np.array(
        [
            [x, y, table.top_z]
            for x in (x0 + margin, x1 - margin)
            for y in (y0 + margin, y1 - margin)
        ]
    )
    uv = camera.world_to_pixel(corners)[:, :2]
    low = np.clip(np.ceil(uv.min(axis=0)).astype(int), 0, [camera.width, camera.height])
    high = np.clip(np.floor(uv.max(axis=0)).astype(int) + 1, 0, [camera.width, camera.height])
    if np.any(high - low < 16):
        raise PerceptionError("the camera sees less than 16 pixels of the table top across")
    return slice(low[1], high[1]), slice(low[0], high[0])


#: Smallest garment, as a share of the table region: a folded half-size short sleeve top
#: covers 0.69 % of it, below :func:`graphcloth.masks.garment_mask`'s default of 1 %; 0.2 %
#: is still about 40 x 40 pixels, far larger than any speck of the plain table.
MIN_GARMENT_FRACTION = 0.002


def segment_garment(
    rgb: np.ndarray,
    region: tuple[slice, slice],
    *,
    threshold: float = 4.0,
    min_area_fraction: float = MIN_GARMENT_FRACTION,
) -> np.ndarray:
    """The garment mask of an overhead image, segmented inside ``region``.

    Parameters
    ----------
    rgb : np.ndarray, shape (H, W, 3), uint8
    region : (slice, slice)
        Rows and columns to segment (see :func:`table_region`); the rest is background.
    threshold, min_area_fraction : float
        Passed to :func:`graphcloth.masks.garment_mask` (the fraction is of the region).

    Returns
    -------
    np.ndarray, shape (H, W), bool

    Raises
    ------
    PerceptionError
        No single garment in the region.
    """
    try:
        inside = garment_mask(rgb[region], threshold=threshold, min_area_fraction=min_area_fraction)
    except MaskError as error:
        raise PerceptionError(f"no garment found on the table: {error}") from error
    mask = np.zeros(rgb.shape[:2], bool)
    mask[region] = inside
    return mask


def surface_point(
    observation: Observation, xy: tuple[float, float], *, window: int = 5
) -> np.ndarray:
    """World point of the garment surface seen at pixel ``xy``.

    The depth is the median over the garment pixels of a ``window`` x ``window`` patch around
    the pixel, so that one noisy or edge pixel does not move the point; where the patch holds
    no garment pixel, the median depth of the whole patch (the table, for a place target off
    the garment).

    Parameters
    ----------
    observation : Observation
    xy : (float, float)
        Pixel (column, row).
    window : int
        Odd patch size, pixels.

    Returns
    -------
    np.ndarray, shape (3,)
        World point, metres.
    """
    if window < 1 or window % 2 == 0:
        raise ArgumentValueError(f"window must be a positive odd number, got {window}")
    height, width = observation.mask.shape
    x, y = float(xy[0]), float(xy[1])
    if not (-0.5 < x < width - 0.5 and -0.5 < y < height - 0.5):
        raise PerceptionError(f"pixel {(x, y)} lies outside the {width}x{height} image")
    col, row = int(round(x)), int(round(y))
    half = window // 2
    rows = slice(max(row - half, 0), row + half + 1)
    cols = slice(max(col - half, 0), col + half + 1)
    patch = observation.mask[rows, cols]
    depths = observation.depth[rows, cols]
    depth = float(np.median(depths[patch] if patch.any() else depths))
    if not np.isfinite(depth) or depth >= 0.999 * observation.camera.far:
        raise PerceptionError(f"no depth at pixel {(x, y)}: nothing in view there")
    return observation.camera.pixel_to_world(x, y, depth)
