"""Shape cues that a 32-pixel canonical view blurs away, read from the full mask.

The category classifier (:mod:`graphcloth.category`) sees a garment at 32 x 32 pixels: a
neckline a few pixels deep and a belt's free end a few pixels wide are lost there, and a
cap-sleeved top or a belted skirt can look like a towel.
:func:`graphcloth.orientation.estimate_frame` reads these cues to look at such a garment once
more:

- :func:`neck_depth`: how deep the top edge dips at the centre line (a neckline; a waist or a
  towel's side is straight);
- :func:`strap_share`: the largest strap sticking out of the garment (a belt's free end; a
  towel has none);
- :func:`hem_notch`: how far the hem rises into the garment at its middle (a jacket's front
  panels parting at the hem, a few centimetres; a top's hem is straight);
- :func:`top_band_width`: how wide the garment's highest band is (a shirt collar spreads
  past the neck, a jacket's standing collar stops short of it);
- :func:`shoulder_spread`: how wide the garment is just below its top against its chest
  (cap sleeves stick out at the shoulders, a vest-dress's straps scoop in).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from graphcloth.frame_geometry import pixel_moments
from graphcloth.masks import validate_mask

__all__ = [
    "hem_notch",
    "neck_depth",
    "outwear_cues",
    "shoulder_spread",
    "strap_share",
    "top_band_width",
]

# The neckline is looked for within this share of the garment's width about its centre.
_NECK_BAND = 0.12
# Points put on each step of the outline (steps up to sqrt(2) pixels long: at most 0.47 pixel
# apart, under the top profile's column width of a pixel in the garment's frame).
_SUBDIVISIONS = 3
# A strap is what an opening by a disk of this radius (share of the square root of the area)
# cuts off, reaching at least this far (same unit) beyond what the opening keeps: a belt's
# free end is 2.5-4 cm wide, 0.05-0.08 of a skirt's square root of area, and hangs out 10-25
# cm; what the opening cuts off a towel's corners and its jagged, slanted or draped edges are
# slivers along the outline, within about the radius of what it keeps (tuning seeds
# 200000-200199, every towel state, masks and rendered images).
_STRAP_RADIUS = 0.05
_STRAP_REACH = 0.1
# A hem's notch is looked for within this share of the square root of the area either side
# of the centre line, against the hem's level from there out to the second share: a jacket's
# front split is 4 cm wide at the hem, about 0.05 of it.
_NOTCH_BAND = (0.05, 0.2)
# The top band: the columns whose top lies within this share of the square root of the area
# below the garment's highest point (a collar stands 2-5 cm, 0.03-0.07 of it).
_TOP_BAND = 0.02
# The shoulders' width is read this share of the garment's height below its top, the chest's
# as the wider at these two (a dress's armpit lies 0.2-0.3 of its height down).
_SHOULDER_LEVEL = 0.06
_CHEST_LEVELS = (0.25, 0.3)


def neck_depth(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> float:
    """How deep the top edge dips at the garment's centre line, in the frame of ``up``.

    The outline's top profile (its highest point in each pixel-wide column across, in the
    garment's frame: the outline's steps are subdivided so that every column of a slanted
    frame holds points of the top edge) is read in the middle ``_NECK_BAND`` of the width
    either side of the centroid and beside it: the depth
    is the middle's median height below the lower of the two shoulders' highest points. A
    neckline makes it positive; a straight waist or towel side about 0, a collar or hood
    rising above the shoulders negative.

    Parameters
    ----------
    mask : (H, W) bool
    up : (float, float)
        Image coordinates, from the garment's bottom to its top.

    Returns
    -------
    float
        Depth as a share of the square root of the garment's area.
    """
    return _neck_depth(_profile(validate_mask(mask), up))


def _neck_depth(profile: _Profile) -> float:
    positions, top = profile.positions, profile.top
    band = _NECK_BAND * profile.width
    middle = top[np.abs(positions) < band]
    left, right = top[positions <= -band], top[positions >= band]
    if not len(middle) or not len(left) or not len(right):
        return 0.0
    shoulder = max(float(left.min()), float(right.min()))
    return (float(np.median(middle)) - shoulder) / profile.size


def hem_notch(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> float:
    """How far the hem rises into the garment at its centre line, in the frame of ``up``.

    The outline's bottom profile (as :func:`neck_depth` reads the top one) is read within
    ``_NOTCH_BAND[0] * sqrt(area)`` of the centroid's line: the notch is how far its highest
    point there lies above the median of the hem beside it, out to ``_NOTCH_BAND[1] *
    sqrt(area)``. A jacket's front panels parting at the hem make it positive; a straight
    hem gives about 0.

    Parameters
    ----------
    mask : (H, W) bool
    up : (float, float)
        Image coordinates, from the garment's bottom to its top.

    Returns
    -------
    float
        Height as a share of the square root of the garment's area (0 when the profile has
        no column in either band).
    """
    return _hem_notch(_profile(validate_mask(mask), up))


def _hem_notch(profile: _Profile) -> float:
    distance, size = np.abs(profile.positions), profile.size
    middle = profile.bottom[distance <= _NOTCH_BAND[0] * size]
    beside = profile.bottom[
        (distance > _NOTCH_BAND[0] * size) & (distance <= _NOTCH_BAND[1] * size)
    ]
    if not len(middle) or not len(beside):
        return 0.0
    # A notch rising into the garment lies higher (smaller y) than the hem beside it.
    return (float(np.median(beside)) - float(middle.min())) / size


def top_band_width(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> float:
    """How wide the garment's highest band is, in the frame of ``up``: the pixel-wide columns
    of the outline's top profile (as :func:`neck_depth` reads it) within ``_TOP_BAND *
    sqrt(area)`` of its highest point, as a share of the square root of the area. A shirt
    collar lying flat spreads a little past the neck; a jacket's standing collar is narrower
    than its neck, on a wider body.

    Parameters
    ----------
    mask : (H, W) bool
    up : (float, float)
        Image coordinates, from the garment's bottom to its top.

    Returns
    -------
    float
    """
    return _top_band_width(_profile(validate_mask(mask), up))


def _top_band_width(profile: _Profile) -> float:
    top = profile.top
    return float(np.count_nonzero(top <= top.min() + _TOP_BAND * profile.size)) / profile.size


def outwear_cues(
    mask: np.ndarray, up: np.ndarray | tuple[float, float]
) -> tuple[float, float, float]:
    """:func:`hem_notch`, :func:`neck_depth` and :func:`top_band_width` of ``mask`` in the
    frame of ``up``, from one reading of its outline (the same values, a third of the
    work)."""
    profile = _profile(validate_mask(mask), up)
    return _hem_notch(profile), _neck_depth(profile), _top_band_width(profile)


def shoulder_spread(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> float:
    """The garment's width across ``_SHOULDER_LEVEL`` of its height below its top over the
    wider of its widths at ``_CHEST_LEVELS``, in the frame of ``up`` (each the extent of the
    garment's pixels within a pixel of that height). Sleeves, however short, stick out past
    the chest at the shoulders; a sleeveless garment's straps scoop in.

    Parameters
    ----------
    mask : (H, W) bool
    up : (float, float)
        Image coordinates, from the garment's bottom to its top.

    Returns
    -------
    float
        0 when a level has no pixel.
    """
    mask = validate_mask(mask)
    (x0, y0), box = _in_box(mask)
    # The box's pixels in the whole image's (row-major) order, shifted.
    ys, xs = np.nonzero(box)
    ys += y0
    xs += x0
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    frame = np.column_stack([xs, ys]).astype(np.float64) @ np.array([[-uy, ux], [-ux, -uy]]).T
    top, height = float(frame[:, 1].min()), float(np.ptp(frame[:, 1]))

    def width(level: float) -> float:
        row = np.abs(frame[:, 1] - (top + level * height)) <= 1.0
        return float(np.ptp(frame[row, 0])) if row.any() else 0.0

    chest = max(width(level) for level in _CHEST_LEVELS)
    return width(_SHOULDER_LEVEL) / chest if chest > 0.0 else 0.0


@dataclass(frozen=True)
class _Profile:
    """The outline's top and bottom profiles in a garment's frame: pixel-wide columns across
    (``positions``, pixels from the centroid's line), the highest (``top``) and lowest
    (``bottom``) point's height in each (the frame's y, up to -y), the outline's ``width``
    across (pixels) and the square root of the mask's area (``size``)."""

    positions: np.ndarray
    top: np.ndarray
    bottom: np.ndarray
    width: float
    size: float


def _in_box(mask: np.ndarray) -> tuple[tuple[int, int], np.ndarray]:
    """The corner (x, y) of the mask's bounding box and the mask cropped to it (uint8 0/1,
    contiguous): every garment pixel lies in it, so its contours (OpenCV traces an image as
    if framed by zeros), moments and pixel list, shifted by the corner, are the whole
    image's, without reading the empty rest of a photograph."""
    x0, y0, width, height = cv2.boundingRect(mask.view(np.uint8))
    return (x0, y0), np.ascontiguousarray(mask[y0 : y0 + height, x0 : x0 + width]).view(np.uint8)


def _profile(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> _Profile:
    (x0, y0), box = _in_box(mask)
    contours, _ = cv2.findContours(
        box, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE, offset=(int(x0), int(y0))
    )
    points = np.concatenate([_subdivided(c[:, 0].astype(np.float64)) for c in contours])
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    # The fold planner's garment frame: up to -y.
    frame = points @ np.array([[-uy, ux], [-ux, -uy]]).T
    # The centroid from the mask's moments: integer sums, without listing its pixels (the
    # box's, shifted: the same integers).
    area, m10, m01 = pixel_moments(box.view(bool))
    m10, m01 = m10 + x0 * area, m01 + y0 * area
    across_centre = (-uy * m10 + ux * m01) / area
    across = frame[:, 0] - across_centre
    columns = np.rint(across).astype(np.int64)
    order = np.argsort(columns, kind="stable")
    positions, first = np.unique(columns[order], return_index=True)
    heights = frame[order, 1]
    return _Profile(
        positions,
        np.minimum.reduceat(heights, first),
        np.maximum.reduceat(heights, first),
        float(np.ptp(across)),
        float(np.sqrt(area)),
    )


def _subdivided(outline: np.ndarray) -> np.ndarray:
    """The closed pixel outline ``(N, 2)`` with ``_SUBDIVISIONS`` points on each of its
    steps, so that each unit column of a rotated frame gets a point of every edge crossing
    it: the outline's steps are up to sqrt(2) pixels long, and at 45 degrees a third of the
    columns would have none of the top edge's points (and take a lower edge's height)."""
    steps = np.roll(outline, -1, axis=0) - outline
    fractions = np.arange(_SUBDIVISIONS) / _SUBDIVISIONS
    return (outline[:, None] + steps[:, None] * fractions[None, :, None]).reshape(-1, 2)


def strap_share(mask: np.ndarray) -> float:
    """The share of the garment's area in its largest strap: a part too narrow for a disk of
    radius ``_STRAP_RADIUS * sqrt(area)`` (a morphological opening cuts it off) that reaches
    at least ``_STRAP_REACH * sqrt(area)`` beyond what the opening keeps.

    Parameters
    ----------
    mask : (H, W) bool

    Returns
    -------
    float in [0, 1)
        0 where nothing strap-like sticks out.
    """
    mask = validate_mask(mask)
    pixels = mask.view(np.uint8)
    area = int(np.count_nonzero(pixels))
    size = float(np.sqrt(area))
    radius = max(1, int(round(_STRAP_RADIUS * size)))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    # The garment's box and a margin wider than the disk: the opening of a pixel there sees
    # no farther, and the rest of the image holds no garment, so every value below (labels
    # in the same order, distances to the same kept pixels) is the whole image's.
    x0, y0, width, height = cv2.boundingRect(pixels)
    margin = radius + 1
    pixels = np.ascontiguousarray(
        pixels[
            max(y0 - margin, 0) : y0 + height + margin, max(x0 - margin, 0) : x0 + width + margin
        ]
    )
    kept = cv2.morphologyEx(pixels, cv2.MORPH_OPEN, disk)
    cut = pixels & (1 - kept)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(cut, connectivity=8)
    if n <= 1:
        return 0.0
    # How far each cut pixel lies from what the opening keeps.
    beyond = cv2.distanceTransform(1 - kept, cv2.DIST_L2, 3)
    reach = np.zeros(n, np.float32)
    np.maximum.at(reach, labels[cut > 0], beyond[cut > 0])
    straps = np.flatnonzero(reach[1:] >= _STRAP_REACH * size) + 1
    return float(stats[straps, cv2.CC_STAT_AREA].max()) / area if len(straps) else 0.0
