"""The pile's top item from two overhead cameras: block-matching disparity, then height.

The study's isolation step: 11x11 SAD block matching (OpenCV's ``StereoBM``) between a
rectified left / right pair, a left-right consistency check that drops pixels whose match
does not come back (occlusions, untextured patches), depth ``Z = f B / d``, and the top item
as the segmentation region (Felzenszwalb, k = 500) with the highest mean height above the
table, i.e. the smallest mean depth seen from above.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentValueError, check_integer, check_number


@dataclass(frozen=True)
class DisparityMap:
    """Disparity of the left image of a rectified pair.

    Attributes
    ----------
    disparity : np.ndarray of float32, shape (H, W)
        Left x minus right x of each pixel's match, pixels; NaN where not valid.
    valid : np.ndarray of bool, shape (H, W)
        Matched, and the right image's match agrees (left-right check).
    """

    disparity: np.ndarray
    valid: np.ndarray


def _grey(image: np.ndarray, name: str) -> np.ndarray:
    import cv2

    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim not in (2, 3):
        raise ArgumentValueError(f"{name} must be a uint8 grey (H, W) or RGB (H, W, 3) image")
    if image.ndim == 3:
        if image.shape[2] != 3:
            raise ArgumentValueError(f"{name} must have 3 channels, got {image.shape}")
        image = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    return np.ascontiguousarray(image)


def block_matching_disparity(
    left: np.ndarray,
    right: np.ndarray,
    *,
    max_disparity: int = 64,
    block: int = 11,
    lr_tolerance: float = 1.0,
) -> DisparityMap:
    """SAD block matching with a left-right consistency check.

    Parameters
    ----------
    left, right : np.ndarray of uint8, shape (H, W) or (H, W, 3)
        A rectified pair (epipolar lines are rows; the right camera is to the left camera's
        +x, so disparities are positive).
    max_disparity : int
        Largest disparity searched, pixels; a positive multiple of 16 (OpenCV's constraint).
    block : int
        Odd block side, pixels (the study: 11).
    lr_tolerance : float
        Most a left pixel's disparity may differ from that of its match in the right image,
        pixels.

    Returns
    -------
    DisparityMap

    Raises
    ------
    ValueError
        If the images differ in shape or are not uint8, `max_disparity` is not a positive
        multiple of 16, or `block` is not odd in 5..255.
    """
    import cv2

    left, right = _grey(left, "left"), _grey(right, "right")
    if left.shape != right.shape:
        raise ArgumentValueError(f"left {left.shape} and right {right.shape} must have one shape")
    max_disparity = check_integer(max_disparity, "max_disparity")
    if not 16 <= max_disparity <= 1024 or max_disparity % 16:
        raise ArgumentValueError(
            f"max_disparity must be a positive multiple of 16 (at most 1024), got {max_disparity}"
        )
    block = check_integer(block, "block")
    if block % 2 == 0 or not 5 <= block <= 255:
        raise ArgumentValueError(f"block must be odd in 5..255, got {block}")
    lr_tolerance = check_number(lr_tolerance, "lr_tolerance", minimum=0.0)
    matcher = cv2.StereoBM_create(numDisparities=max_disparity, blockSize=block)
    # OpenCV returns fixed point with 4 fractional bits; unmatched pixels are negative.
    d_left = matcher.compute(left, right).astype(np.float32) / 16.0
    # The right image's disparities: match the mirrored pair, right as the reference.
    d_right = matcher.compute(right[:, ::-1].copy(), left[:, ::-1].copy())[:, ::-1]
    d_right = d_right.astype(np.float32) / 16.0
    h, w = left.shape
    matched = d_left > 0
    cols = np.arange(w)[None, :] - np.round(np.where(matched, d_left, 0)).astype(np.int64)
    inside = matched & (cols >= 0)
    back = d_right[np.arange(h)[:, None], np.clip(cols, 0, w - 1)]
    valid = inside & (back > 0) & (np.abs(back - d_left) <= lr_tolerance)
    return DisparityMap(disparity=np.where(valid, d_left, np.nan).astype(np.float32), valid=valid)


def depth_from_disparity(
    disparity: np.ndarray, *, focal_px: float, baseline_m: float
) -> np.ndarray:
    """Depth ``Z = f B / d`` along the optical axis, m (NaN where the disparity is NaN).

    Raises
    ------
    ValueError
        If the focal length or the baseline is not positive.
    """
    focal_px = check_number(focal_px, "focal_px", minimum=0.0, low_open=True)
    baseline_m = check_number(baseline_m, "baseline_m", minimum=0.0, low_open=True)
    d = np.asarray(disparity, dtype=np.float32)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(d > 0, focal_px * baseline_m / d, np.nan).astype(np.float32)


@dataclass(frozen=True)
class TopItem:
    """The highest region of a segmented pile.

    Attributes
    ----------
    area : int
        Label (1..K) of the region.
    mask : np.ndarray of bool, shape (H, W)
    mean_depth : float
        Mean valid depth over the region, m (smallest of all regions).
    mean_depths : np.ndarray of float64, shape (K,)
        Every region's mean valid depth, m (NaN for a region with no valid depth).
    """

    area: int
    mask: np.ndarray
    mean_depth: float
    mean_depths: np.ndarray


def top_item(labels: np.ndarray, depth: np.ndarray, *, min_valid: int = 20) -> TopItem:
    """The region with the highest mean height, i.e. the smallest mean depth from above.

    Parameters
    ----------
    labels : np.ndarray of int, shape (H, W)
        0 = background, 1..K = regions (e.g. ``FelzenszwalbSegmenter(k=500).segment(rgb)``).
    depth : np.ndarray of float, shape (H, W)
        Overhead depth, m, NaN where unknown (e.g. :func:`depth_from_disparity`).
    min_valid : int
        Least valid depth pixels for a region to count.

    Returns
    -------
    TopItem

    Raises
    ------
    ValueError
        If the shapes differ, or no region has `min_valid` valid depth pixels.
    """
    labels, depth = np.asarray(labels), np.asarray(depth, dtype=np.float64)
    if labels.shape != depth.shape or labels.ndim != 2:
        raise ArgumentValueError(
            f"labels {labels.shape} and depth {depth.shape} must be one 2-D shape"
        )
    min_valid = check_integer(min_valid, "min_valid", minimum=1)
    k = int(labels.max())
    ok = np.isfinite(depth) & (labels > 0)
    count = np.bincount(labels[ok], minlength=k + 1)[1:]
    total = np.bincount(labels[ok], weights=depth[ok], minlength=k + 1)[1:]
    means = np.where(count >= min_valid, total / np.maximum(count, 1), np.nan)
    if k == 0 or np.all(np.isnan(means)):
        raise ArgumentValueError(f"no region has {min_valid} pixels of valid depth")
    best = int(np.nanargmin(means)) + 1
    return TopItem(
        area=best, mask=labels == best, mean_depth=float(means[best - 1]), mean_depths=means
    )
