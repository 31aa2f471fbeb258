"""The decoder's pixel trim inside each area: the reference method's "not sure" pixels go to 0.

The areas come from the image (colour edges, depth steps, joined fragments:
:mod:`graphcloth.segment.regions`), so an area-level confidence alone never lets the
``M_W``-weighted decoder set a pixel to 0. In the reference study the weighting is what makes
a patch far from its cluster centre fall to background; :func:`trim_unsure_pixels` applies it
at the pixel: inside each area, a pixel goes to 0 where the decoder's most probable class is
not the area's majority class (the decoder sees another look there: a second item inside a
look-alike merge, or a patch it does not know) or where its probability of the area's majority
class is under ``min_probability``. Which ``min_probability`` (or none) is chosen on tuning
scenes with the joining (:mod:`graphcloth.segment.calibrate`), for every network method alike.
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.checks import ArgumentValueError, check_number


def trim_unsure_pixels(
    labels: np.ndarray, probabilities: np.ndarray, *, min_probability: float
) -> np.ndarray:
    """``labels`` with each area's pixels of another decoder class, or unsure of its own, at 0.

    Parameters
    ----------
    labels : (H, W) int >= 0, 0 = no area, 1..K = areas
    probabilities : (C, h, w) float in [0, 1], the decoder's class probabilities (softmax
        over its C classes) at its working size; brought to (H, W) bilinearly
    min_probability : float in [0, 1], least probability of the area's majority class a kept
        pixel has (0: only the pixels whose most probable class is another are trimmed)

    Returns
    -------
    (H, W) int, the same labels with the trimmed pixels 0 (an area may vanish: the caller
    renumbers, :func:`drop_empty_areas`)
    """
    labels = np.asarray(labels)
    probabilities = np.asarray(probabilities, dtype=np.float32)
    if labels.ndim != 2 or probabilities.ndim != 3:
        raise ArgumentValueError(
            f"labels must be (H, W) and probabilities (C, h, w), got {labels.shape}, "
            f"{probabilities.shape}"
        )
    if labels.min(initial=0) < 0:
        raise ArgumentValueError("labels must be >= 0")
    check_number(min_probability, "min_probability", minimum=0.0, maximum=1.0)
    height, width = labels.shape
    if probabilities.shape[1:] != (height, width):
        # channels last for OpenCV, which resizes up to 512 channels at once
        moved = cv2.resize(
            np.ascontiguousarray(probabilities.transpose(1, 2, 0)), (width, height),
            interpolation=cv2.INTER_LINEAR,
        )  # fmt: skip
        probabilities = moved.reshape(height, width, -1).transpose(2, 0, 1)
    n_classes = probabilities.shape[0]
    classes = probabilities.argmax(axis=0)
    areas = int(labels.max(initial=0)) + 1
    votes = np.bincount(
        (labels.astype(np.int64) * n_classes + classes).ravel(), minlength=areas * n_classes
    ).reshape(areas, n_classes)
    majority = votes.argmax(axis=1)[labels]
    own = np.take_along_axis(probabilities, majority[None], axis=0)[0]
    unsure = (labels > 0) & ((classes != majority) | (own < min_probability))
    return np.where(unsure, 0, labels)


def drop_empty_areas(labels: np.ndarray, confidence: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Areas left with no pixel removed, the others renumbered 1..K' in their order.

    Parameters
    ----------
    labels : (H, W) int >= 0, 1..K = areas
    confidence : (K,) float, area ``k``'s at ``k - 1``

    Returns
    -------
    (labels (H, W) int32, confidence (K',) float)
    """
    labels = np.asarray(labels)
    confidence = np.asarray(confidence)
    if labels.max(initial=0) > len(confidence):
        raise ArgumentValueError(f"labels up to {labels.max()} for {len(confidence)} areas")
    present = np.bincount(labels.ravel(), minlength=len(confidence) + 1)[1:] > 0
    lookup = np.zeros(len(confidence) + 1, dtype=np.int32)
    lookup[1:][present] = np.arange(1, int(present.sum()) + 1, dtype=np.int32)
    return lookup[labels], confidence[present]
