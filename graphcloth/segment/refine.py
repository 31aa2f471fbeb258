"""From class maps to cloth areas: depth-step splitting, edge margins, confidence filtering.

A pseudo-label class is a *look* (colour and texture) shared across the training images, so
two touching items of the same look fall into one class. In a pile, touching items lie on
top of each other, and the rendered (or sensed) depth jumps by the cloth's layering where one
item ends on another: :func:`depth_steps` finds those jumps, and :func:`split_areas` cuts the
class map along them (with a margin that leaves the uncertain band at 0), so that items of one
look at different heights become separate areas. Items of one look that touch at the same
height are not told apart. :func:`drop_unsure_areas` then keeps only the areas whose mean
certainty reaches a threshold.
"""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np

from robots.checks import ArgumentValueError

from .interface import Segmentation


def depth_steps(depth: np.ndarray, *, step_m: float) -> np.ndarray:
    """Pixels whose depth differs from a 4-neighbour's by more than ``step_m``.

    Parameters
    ----------
    depth : (H, W) float, metres
    step_m : float > 0, metres

    Returns
    -------
    (H, W) bool, True on both sides of every step
    """
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2:
        raise ArgumentValueError(f"depth must be an (H, W) image, got shape {depth.shape}")
    if not np.all(np.isfinite(depth)):
        raise ArgumentValueError("depth has non-finite values")
    if step_m <= 0:
        raise ArgumentValueError(f"step_m must be > 0, got {step_m}")
    across = np.abs(np.diff(depth, axis=1)) > step_m
    down = np.abs(np.diff(depth, axis=0)) > step_m
    steps = np.zeros(depth.shape, dtype=bool)
    steps[:, 1:] |= across
    steps[:, :-1] |= across
    steps[1:] |= down
    steps[:-1] |= down
    return steps


def above_table(depth: np.ndarray, *, tolerance_m: float) -> np.ndarray:
    """Pixels nearer the camera than the table by more than ``tolerance_m``.

    The table is the image's most common depth (1 mm bins): a fixed camera over a table
    sees more table than any one item.

    Parameters
    ----------
    depth : (H, W) float, metres
    tolerance_m : float >= 0, metres

    Returns
    -------
    (H, W) bool
    """
    depth = np.asarray(depth, dtype=np.float64)
    if depth.ndim != 2 or not np.all(np.isfinite(depth)):
        raise ArgumentValueError(f"depth must be a finite (H, W) image, got shape {depth.shape}")
    if tolerance_m < 0:
        raise ArgumentValueError(f"tolerance_m must be >= 0, got {tolerance_m}")
    values, counts = np.unique(np.round(depth * 1000.0).astype(np.int64), return_counts=True)
    return depth < values[np.argmax(counts)] / 1000.0 - tolerance_m


def split_areas(
    classes: np.ndarray,
    depth: np.ndarray | None = None,
    *,
    step_m: float = 0.004,
    margin_px: int = 1,
) -> np.ndarray:
    """Set to 0 the pixels within ``margin_px`` of a class change or of a depth step.

    The parts left are then separated wherever the class or the depth changes, so that
    their connected components (see :func:`~graphcloth.segment.interface.relabel_areas`)
    are areas that do not straddle a step.

    Parameters
    ----------
    classes : (H, W) int >= 0, 0 = background, other values = candidate classes
    depth : (H, W) float metres, or None (no depth splitting)
    step_m : float > 0, least depth jump between neighbouring pixels that splits, metres
    margin_px : int >= 0, half-width of the band left at 0 along class changes and steps,
        pixels (0: only the step pixels themselves go)

    Returns
    -------
    (H, W) int, ``classes`` with the bands at 0
    """
    classes = np.asarray(classes)
    if classes.ndim != 2 or not np.issubdtype(classes.dtype, np.integer):
        raise ArgumentValueError(f"classes must be an (H, W) integer image, got {classes.dtype}")
    if classes.min(initial=0) < 0:
        raise ArgumentValueError("classes must be >= 0")
    if margin_px < 0:
        raise ArgumentValueError(f"margin_px must be >= 0, got {margin_px}")
    band = np.zeros(classes.shape, dtype=bool)
    if depth is not None:
        if np.shape(depth) != classes.shape:
            raise ArgumentValueError(f"depth {np.shape(depth)} must match classes {classes.shape}")
        band |= depth_steps(depth, step_m=step_m)
    if margin_px > 0:
        kernel = np.ones((2 * margin_px + 1,) * 2, np.uint8)
        as_float = classes.astype(np.float32)
        band = cv2.dilate(band.astype(np.uint8), kernel) > 0
        band |= cv2.dilate(as_float, kernel) != cv2.erode(as_float, kernel)
    return np.where(band, 0, classes)


def drop_unsure_areas(found: Segmentation, *, min_confidence: float) -> Segmentation:
    """Keep the areas of confidence >= ``min_confidence``, renumbered 1..K in their order.

    Parameters
    ----------
    found : Segmentation
    min_confidence : float in [0, 1]
    """
    if not 0.0 <= min_confidence <= 1.0:
        raise ArgumentValueError(f"min_confidence must be in [0, 1], got {min_confidence}")
    keep = found.confidence >= min_confidence
    lookup = np.zeros(found.n_areas + 1, dtype=np.int32)
    lookup[1:][keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    return replace(found, labels=lookup[found.labels], confidence=found.confidence[keep])


def fill_depth_regions(
    classes: np.ndarray,
    regions: np.ndarray,
    *,
    purity: float,
    support: float,
) -> np.ndarray:
    """Give a whole region the class that claims it clearly; leave the others as they are.

    A region (a part of the cloth without depth steps inside, e.g. the connected parts of
    :func:`above_table` minus the bands of :func:`split_areas`) takes class ``c`` at all of
    its pixels when at least ``support`` of its pixels are claimed and at least ``purity`` of
    the claimed ones are ``c``. Where two looks share a region, nothing is filled.

    Parameters
    ----------
    classes : (H, W) int >= 0, 0 = unclaimed
    regions : (H, W) int >= 0, 0 = no region (never filled)
    purity : float in (0, 1]
    support : float in [0, 1]

    Returns
    -------
    (H, W) int
    """
    classes, regions = np.asarray(classes), np.asarray(regions)
    if classes.shape != regions.shape or classes.ndim != 2:
        raise ArgumentValueError(f"classes {classes.shape} and regions {regions.shape} must match")
    if not 0.0 < purity <= 1.0 or not 0.0 <= support <= 1.0:
        raise ArgumentValueError(
            f"purity must be in (0, 1] and support in [0, 1], got {purity}, {support}"
        )
    n_classes, n_regions = int(classes.max(initial=0)) + 1, int(regions.max(initial=0)) + 1
    counts = np.bincount(
        (regions * n_classes + classes).ravel(), minlength=n_regions * n_classes
    ).reshape(n_regions, n_classes)
    size = counts.sum(axis=1)
    claimed = counts[:, 1:].sum(axis=1)
    best = counts[:, 1:].argmax(axis=1) + 1 if n_classes > 1 else np.zeros(n_regions, int)
    top = counts[np.arange(n_regions), best] if n_classes > 1 else np.zeros(n_regions)
    fill = (claimed > 0) & (claimed >= support * size) & (top >= purity * np.maximum(claimed, 1))
    fill[0] = False
    return np.where(fill[regions], best[regions], classes)
