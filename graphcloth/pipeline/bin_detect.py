"""Detection boxes of the items in the cart: one box per segmented item, and their picture.

A segmentation (Felzenszwalb's, annotation-free, or the renderer's labels as an upper bound)
labels the overhead image; only pixels whose 3-D point lies inside the cart's walls above its
floor are kept (:meth:`~graphcloth.pipeline.bin_scene.BinScene.cart_contents`), so that the
walls, the floor and the table beside the cart are no item. Each label's largest connected
part (an item partly covered shows in pieces; the largest is the one to grasp) of at least
``min_pixels`` becomes a :class:`~graphcloth.grasp.filter_chain.Box` holding that part.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
from scipy import ndimage

from graphcloth.grasp.filter_chain import Box
from robots.checks import ArgumentValueError, check_integer

__all__ = ["detect_boxes", "draw_boxes"]

_EIGHT = np.ones((3, 3), dtype=bool)


def detect_boxes(labels: np.ndarray, keep: np.ndarray, *, min_pixels: int = 60) -> list[Box]:
    """One box per item of a label image, within the pixels ``keep``.

    Parameters
    ----------
    labels : np.ndarray of int, shape (H, W)
        0 = nothing, k > 0 = item (area) k.
    keep : np.ndarray of bool, shape (H, W)
        Pixels that may be an item (inside the cart).
    min_pixels : int
        Smallest part boxed, pixels (>= 1).

    Returns
    -------
    list of Box
        In increasing label order; each box's ``mask`` is the part it was drawn around.
    """
    labels = np.asarray(labels)
    keep = np.asarray(keep)
    if labels.ndim != 2 or labels.shape != keep.shape or keep.dtype != bool:
        raise ArgumentValueError(
            f"labels (H, W) and a bool keep mask of the same shape are needed, got "
            f"{labels.shape} and {keep.dtype} {keep.shape}"
        )
    min_pixels = check_integer(min_pixels, "min_pixels", minimum=1)
    inside = np.where(keep, labels, 0)
    boxes = []
    for label in np.unique(inside):
        if label <= 0:
            continue
        parts, count = ndimage.label(inside == label, structure=_EIGHT)
        sizes = np.bincount(parts.ravel(), minlength=count + 1)
        sizes[0] = 0
        largest = int(np.argmax(sizes))
        if sizes[largest] >= min_pixels:
            boxes.append(Box.around(parts == largest, label=int(label)))
    return boxes


def draw_boxes(
    rgb: np.ndarray,
    boxes: Sequence[Box],
    *,
    order: Sequence[int] = (),
    chosen: int | None = None,
    skipped: Sequence[int] = (),
    grasp_xy: tuple[float, float] | None = None,
    failed_xy: tuple[float, float] | None = None,
) -> np.ndarray:
    """The boxes over the image: the chosen one green, those skipped red, the others yellow,
    each numbered by its rank in ``order``; the grasp point a white disc, the last failed
    grasp a red cross. Returns a new (H, W, 3) uint8 image."""
    image = np.ascontiguousarray(np.asarray(rgb, dtype=np.uint8).copy())
    rank = {index: position + 1 for position, index in enumerate(order)}
    for index, box in enumerate(boxes):
        if index == chosen:
            colour = (40, 220, 40)
        elif index in skipped:
            colour = (230, 40, 40)
        else:
            colour = (240, 220, 40)
        cv2.rectangle(image, (box.x0, box.y0), (box.x1, box.y1), colour, 1)
        if index in rank:
            cv2.putText(
                image, str(rank[index]), (box.x0 + 2, box.y0 + 10),
                cv2.FONT_HERSHEY_SIMPLEX, 0.35, colour, 1, cv2.LINE_AA,
            )  # fmt: skip
    if failed_xy is not None:
        x, y = (int(round(c)) for c in failed_xy)
        cv2.drawMarker(image, (x, y), (230, 40, 40), cv2.MARKER_TILTED_CROSS, 8, 1)
    if grasp_xy is not None:
        x, y = (int(round(c)) for c in grasp_xy)
        cv2.circle(image, (x, y), 3, (255, 255, 255), -1)
        cv2.circle(image, (x, y), 3, (0, 0, 0), 1)
    return image
