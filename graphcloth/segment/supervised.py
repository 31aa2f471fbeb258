"""The annotated upper bound: the same encoder and decoder trained on ground-truth masks.

Classes are table / item interior / item boundary; the loss is class-balanced, so that the rare
boundary class is learnt and touching items do not merge.
"""

from __future__ import annotations

import copy

import cv2
import numpy as np
import torch

from robots.checks import ArgumentValueError, as_generator

from .decoder import Decoder
from .encoder import PatchEncoder
from .methods import NetworkSegmenter, crop_roi
from .settings import DEFAULT_CONFIG, SegmenterConfig
from .training import _fit, _resize_all


def supervised_targets(instances: np.ndarray, boundary_px: int) -> np.ndarray:
    """Classes 0 = no item, 1 = item interior, 2 = within ``boundary_px`` of another item.

    Parameters
    ----------
    instances : (H, W) int, 0 = no item, 1..N = items
    boundary_px : int >= 1, pixels
    """
    if boundary_px < 1:
        raise ArgumentValueError(f"boundary_px must be >= 1, got {boundary_px}")
    instances = np.asarray(instances).astype(np.uint16)
    cloth = instances > 0
    kernel = np.ones((2 * boundary_px + 1,) * 2, np.uint8)
    # A larger item label nearby shows in the dilation; a smaller one in the erosion of the
    # image where the table counts as the largest label (so the table's edge is no boundary).
    larger = cv2.dilate(instances, kernel) != instances
    smaller = cv2.erode(np.where(cloth, instances, np.uint16(65535)), kernel) != instances
    target = cloth.astype(np.int64)
    target[cloth & (larger | smaller)] = 2
    return target


def train_supervised_segmenter(
    images: list[np.ndarray],
    instances: list[np.ndarray],
    *,
    encoder: PatchEncoder,
    config: SegmenterConfig = DEFAULT_CONFIG,
    rng: int | np.random.Generator = 0,
    progress: bool = False,
) -> tuple[NetworkSegmenter, list[float]]:
    """Train the same encoder + decoder on ground-truth masks (the annotated upper bound)."""
    if len(images) != len(instances) or not images:
        raise ArgumentValueError(f"{len(images)} images and {len(instances)} instance images")
    rng = as_generator(rng, name="train_supervised_segmenter")
    torch.manual_seed(int(rng.integers(2**31)))
    small = _resize_all(images, config.working_size, config.roi)
    targets = np.stack(
        [
            supervised_targets(
                cv2.resize(
                    crop_roi(np.asarray(m, np.uint16), config.roi),
                    config.working_size,
                    interpolation=cv2.INTER_NEAREST,
                ),
                config.boundary_px,
            )
            for m in instances
        ]
    )
    encoder = copy.deepcopy(encoder)
    segmenter = NetworkSegmenter(
        "supervised",
        encoder,
        Decoder(encoder.config.embed_dim, 3),
        np.array([False, True, False]),
        config,
        # the boundary class is cloth: an area's confidence is its pixels' P(not table)
        cloth_classes=np.array([False, True, True]),
    )
    losses = _fit(
        segmenter, small, targets, class_balance_weights(targets), rng=rng, progress=progress
    )
    return segmenter, losses


def class_balance_weights(targets: np.ndarray) -> np.ndarray:
    """Per-pixel weights ``N / (C * n_c)`` of each pixel's class ``c`` (mean weight 1).

    Without them the rare item-boundary class is never predicted: cross-entropy is won by
    calling every boundary pixel interior, and touching items merge into one area.

    Parameters
    ----------
    targets : (...) int classes in 0..C-1

    Returns
    -------
    float32 array of the shape of ``targets``
    """
    targets = np.asarray(targets)
    counts = np.bincount(targets.ravel())
    present = counts > 0
    per_class = np.zeros(len(counts))
    per_class[present] = targets.size / (present.sum() * counts[present])
    return per_class[targets].astype(np.float32)
