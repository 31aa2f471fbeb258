"""Each pixel's distance to the table's colour model, for :mod:`graphcloth.photo_mask`.

The table (background) is modelled from a frame of pixels around the image: the median and
robust spread of its chromaticity (colour with brightness divided out) and of its log
brightness. A pixel's distance is measured in those spreads, twice: *shadowless*, where
darker table of the table's chromaticity (a cast shadow, down to ``SHADOW_DARKEST`` of its
brightness) is near, and *plain*, chromaticity and brightness alike.

The per-pixel arithmetic runs in numba kernels, each a single pass over the image; the
logarithm, the exponential and the magnitudes stay OpenCV's and numpy's, so that every value
is the one the plain numpy expressions give, bit for bit.
"""

from __future__ import annotations

import cv2
import numpy as np
from numba import njit

__all__ = ["SHADOW_DARKEST", "TONE_FAR", "median", "table_distances"]

#: A cast shadow keeps at least this share of the table's brightness (a lamp, not a wall).
SHADOW_DARKEST = 0.35
_LOG_BRIGHTNESS_FLOOR = 0.02
#: A part of the frame whose median colour lies at least this many spreads (the plain
#: distance) from the whole frame's is a further table tone (see :func:`table_distances`).
TONE_FAR = 3.0


def median(values: np.ndarray) -> np.floating:
    """``np.median`` of a finite 1-D array, the same value (for float32, the mean of the two
    middle values in float32), without its general-case overhead: one partition."""
    n = len(values)
    half = n // 2
    if n % 2:
        return np.partition(values, half)[half]
    part = np.partition(values, (half - 1, half))
    return (part[half - 1] + part[half]) / 2


def _frame(values: np.ndarray, border: int) -> np.ndarray:
    """The pixels of the ``border``-wide frame around a (H, W) image, 1-D (corners twice)."""
    parts = [values[:border], values[-border:], values[:, :border], values[:, -border:]]
    return np.concatenate([p.reshape(-1) for p in parts])


def table_distances(
    rgb: np.ndarray, border: int, chroma_floor: float, *, segments: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """The shadowless and plain distances (float32 (H, W) each, in robust spreads) of a
    float32 RGB image (H, W, 3), its table modelled from a frame ``border`` pixels wide;
    ``chroma_floor`` is the least chromaticity spread the table is given (a flat synthetic
    backdrop has none).

    ``segments`` (a multiple of 4; 0: none) splits each side of the frame into
    ``segments / 4`` parts: the median colour of a part at least ``TONE_FAR`` spreads (the
    plain distance) from the whole frame's is a further tone of the table, and each pixel's
    distances are the least over the tones, the frame's own included. Strong JPEG turns a
    table's gentle shading into flat terraces a quantisation step apart, and flattens the
    frame so that its spreads are the floors: a terrace other than the frame's commonest lies
    several spreads away, and was taken for garment (a band of table)."""
    total, red_share, green_share = _chromaticity(np.ascontiguousarray(rgb, np.float32))
    log_total = cv2.log(total)
    centres, spreads = [], []
    for plane in (red_share, green_share):
        plane_frame = _frame(plane, border)
        centre = median(plane_frame)
        centres.append(np.float32(centre))
        spreads.append(np.float32(max(median(np.abs(plane_frame - centre)) * 1.4826, chroma_floor)))
    log_frame = _frame(log_total, border)
    log_centre = float(median(log_frame))
    log_spread = max(float(median(np.abs(log_frame - log_centre))) * 1.4826, _LOG_BRIGHTNESS_FLOOR)
    tones = [(centres[0], centres[1], np.float32(log_centre))]
    if segments:
        planes = (red_share, green_share, log_total)
        for part in _segment_medians(planes, border, segments):
            offsets = (part[0] - tones[0][0], part[1] - tones[0][1])
            colour = np.hypot(offsets[0] / spreads[0], offsets[1] / spreads[1])
            if np.hypot(colour, (part[2] - tones[0][2]) / log_spread) >= TONE_FAR:
                tones.append(tuple(np.float32(value) for value in part))
    shadowless = plain = None
    for red_centre, green_centre, tone_log_centre in tones:
        tone_shadowless, tone_plain = _tone_distances(
            red_share,
            green_share,
            log_total,
            (red_centre, green_centre, tone_log_centre),
            (spreads[0], spreads[1], log_spread),
        )
        if shadowless is None:
            shadowless, plain = tone_shadowless, tone_plain
        else:
            shadowless = np.minimum(shadowless, tone_shadowless)
            plain = np.minimum(plain, tone_plain)
    return shadowless, plain


def _segment_medians(
    planes: tuple[np.ndarray, ...], border: int, segments: int
) -> list[tuple[float, ...]]:
    """Per part of the frame (each side cut into ``segments / 4`` equal parts along it), the
    median of each (H, W) plane over the part's pixels."""
    height, width = planes[0].shape
    per_side = max(segments // 4, 1)
    out = []
    for side in range(4):
        length = width if side < 2 else height
        for k in range(per_side):
            along = slice(k * length // per_side, (k + 1) * length // per_side)
            across = slice(None, border) if side % 2 == 0 else slice(-border, None)
            cut = (across, along) if side < 2 else (along, across)
            out.append(tuple(float(np.median(plane[cut])) for plane in planes))
    return out


def _tone_distances(
    red_share: np.ndarray,
    green_share: np.ndarray,
    log_total: np.ndarray,
    centre: tuple[np.float32, np.float32, np.float32],
    spread: tuple[np.float32, np.float32, float],
) -> tuple[np.ndarray, np.ndarray]:
    """The shadowless and plain distances (float32 (H, W) each) to one table tone: its red
    and green shares and log brightness ``centre``, in the ``spread`` of each."""
    darkest = np.float32(np.log(SHADOW_DARKEST))
    scaled_red, scaled_green, clipped, excess, brightness = _scaled(
        red_share,
        green_share,
        log_total,
        centre[0],
        spread[0],
        centre[1],
        spread[1],
        centre[2],
        darkest,
        np.float32(1.0 / spread[2]),
        np.float32(1.0 / (3.0 * spread[2])),
    )
    colour = cv2.magnitude(scaled_red, scaled_green)
    # Chromaticity is noisier where the light is low: the noise is divided by less light,
    # by exp(-relative), which is at least 1 below the table's brightness and at most
    # 1 / SHADOW_DARKEST.
    dimmed = colour * np.exp(clipped)
    # Brightness above the table's, or below its darkest shadow, in its spreads.
    shadowless = cv2.magnitude(dimmed, excess)
    # Without shadows allowed for, brightness counts a third: the table's grain and light.
    plain = cv2.magnitude(colour, brightness)
    return shadowless, plain


@njit(cache=True, error_model="numpy")
def _chromaticity(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per pixel of float32 RGB (H, W, 3), each channel plus 1: the total (red + green) +
    blue and the red and green shares of it, float32 (H, W) each."""
    height, width = rgb.shape[:2]
    # One loop over the flat pixels (channels three apart) vectorises; a row and column loop
    # over the 3-D array does not (the same values, about 5x faster).
    n = height * width
    flat = rgb.reshape(3 * n)
    total = np.empty(n, np.float32)
    red_share = np.empty(n, np.float32)
    green_share = np.empty(n, np.float32)
    one = np.float32(1.0)
    for k in range(n):
        red, green, blue = flat[3 * k] + one, flat[3 * k + 1] + one, flat[3 * k + 2] + one
        t = red + green + blue
        total[k] = t
        red_share[k] = red / t
        green_share[k] = green / t
    shape = (height, width)
    return total.reshape(shape), red_share.reshape(shape), green_share.reshape(shape)


@njit(cache=True, error_model="numpy")
def _scaled(
    red_share: np.ndarray,
    green_share: np.ndarray,
    log_total: np.ndarray,
    red_centre: np.float32,
    red_spread: np.float32,
    green_centre: np.float32,
    green_spread: np.float32,
    log_centre: np.float32,
    darkest: np.float32,
    inverse_spread: np.float32,
    inverse_plain_spread: np.float32,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per pixel, float32 (H, W) each: the red and green shares in their spreads from the
    table's; the log brightness relative to the table's clipped to [darkest, 0]; the part of
    it above 0 or below ``darkest`` times ``inverse_spread``; and all of it times
    ``inverse_plain_spread``."""
    height, width = red_share.shape
    shape = (height, width)
    scaled_red = np.empty(shape, np.float32)
    scaled_green = np.empty(shape, np.float32)
    clipped = np.empty(shape, np.float32)
    excess = np.empty(shape, np.float32)
    brightness = np.empty(shape, np.float32)
    zero = np.float32(0.0)
    for i in range(height):
        for j in range(width):
            scaled_red[i, j] = (red_share[i, j] - red_centre) / red_spread
            scaled_green[i, j] = (green_share[i, j] - green_centre) / green_spread
            r = log_total[i, j] - log_centre
            clipped[i, j] = min(max(r, darkest), zero)
            excess[i, j] = (max(r, zero) + min(r - darkest, zero)) * inverse_spread
            brightness[i, j] = r * inverse_plain_spread
    return scaled_red, scaled_green, clipped, excess, brightness
