"""Mask robustness: IoU of :func:`graphcloth.photo_mask.estimate_garment_mask` with the rendered
ground truth under each photographic corruption of :mod:`graphcloth.garments.photo`; and how
often the plain mask of rendered views (:func:`graphcloth.masks.garment_mask`) is refused,
refused as doubtful, or wrong without a word (:func:`evaluate_plain_masks`).

The figures of the README's mask row come from :func:`evaluate_masks` on held-out seeds
5000-5099 (``python benchmarks/bench_masks.py``); the mask's constants were tuned on seeds
0-39 and 200-299 only (``--seeds 0 40``, ``--seeds 200 300``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.garments.photo import CORRUPTIONS, corrupt_photo
from graphcloth.masks import DoubtfulMaskError, MaskError, garment_mask
from graphcloth.photo_mask import estimate_garment_mask
from robots.checks import ArgumentValueError

__all__ = ["MaskScores", "PlainMaskScores", "evaluate_masks", "evaluate_plain_masks"]


@dataclass(frozen=True)
class MaskScores:
    """Per-image results of one corruption (or of all together).

    Attributes
    ----------
    kind : str
        A name of :data:`graphcloth.garments.photo.CORRUPTIONS`, or ``"all"``.
    seeds : (N,) int
        The garment seeds (the corruption is drawn from ``1000 + seed``).
    ious : (N,) float
        IoU of each estimated mask with the true mask; 0 where the mask was refused.
    doubtful : (N,) bool
        Whether each estimate listed a doubt (a refusal counts as doubtful).
    refused : (N,) bool
        Whether the mask was refused (a :class:`graphcloth.masks.MaskError`).
    cpu_seconds : (N,) float
        Thread CPU time of each image's :func:`estimate_garment_mask` call, seconds.
    """

    kind: str
    seeds: np.ndarray
    ious: np.ndarray
    doubtful: np.ndarray
    refused: np.ndarray
    cpu_seconds: np.ndarray

    def share_at_least(self, level: float) -> float:
        """Share of images whose IoU is at least ``level``."""
        return float(np.mean(self.ious >= level))


def evaluate_masks(
    seeds: range,
    *,
    kinds: tuple[str, ...] = (*CORRUPTIONS, "all"),
    image_size: int | tuple[int, int] = 160,
    learned: bool | None = None,
) -> list[MaskScores]:
    """IoU of the photograph mask on garments ``seeds`` (category ``seed % 11``) under each
    corruption in ``kinds`` (``"all"``: every corruption at once), rendered at ``image_size``
    (pixels: a square's side, or ``(width, height)``) and corrupted at that size, with
    ``learned`` as :func:`estimate_garment_mask`'s (``False``: the distance thresholds alone).

    Raises
    ------
    robots.checks.ArgumentValueError
        An unknown corruption name, an empty seed range, or an image size that is not one or
        two positive integers.
    """
    unknown = set(kinds) - {*CORRUPTIONS, "all"}
    if unknown:
        raise ArgumentValueError(f"unknown corruptions {sorted(unknown)}")
    if len(seeds) == 0:
        raise ArgumentValueError(f"seeds must not be empty, got {seeds!r}")
    size = (image_size, image_size) if isinstance(image_size, int) else tuple(image_size)
    if len(size) != 2 or not all(isinstance(side, int) and side > 0 for side in size):
        raise ArgumentValueError(
            f"image_size must be one or two positive integers, got {image_size!r}"
        )
    garments = [
        sample_garment(CATEGORIES[seed % len(CATEGORIES)], rng=seed, image_size=size)
        for seed in seeds
    ]
    results = []
    for kind in kinds:
        applied = CORRUPTIONS if kind == "all" else (kind,)
        ious, doubtful, refused, cpu = [], [], [], []
        for seed, garment in zip(seeds, garments, strict=True):
            image = corrupt_photo(garment.image, garment.mask, rng=1000 + seed, kinds=applied)
            start = time.thread_time()
            try:
                estimate = estimate_garment_mask(image, learned=learned)
            except MaskError:
                estimate = None
            cpu.append(time.thread_time() - start)
            refused.append(estimate is None)
            if estimate is None:
                ious.append(0.0)
                doubtful.append(True)
                continue
            union = (estimate.mask | garment.mask).sum()
            ious.append(float((estimate.mask & garment.mask).sum() / union))
            doubtful.append(estimate.doubtful)
        results.append(
            MaskScores(
                kind,
                np.array(list(seeds)),
                np.array(ious),
                np.array(doubtful, bool),
                np.array(refused, bool),
                np.array(cpu),
            )
        )
    return results


@dataclass(frozen=True)
class PlainMaskScores:
    """Per-image results of the plain mask on clean renderings.

    Attributes
    ----------
    seeds : (N,) int
        The garment seeds.
    categories : (N,) str
        Each image's category.
    ious : (N,) float
        IoU of each mask returned with the true mask; 0 where the mask was refused.
    outcomes : (N,) str
        ``"mask"`` (a mask returned), ``"refused"`` (no garment mask found) or
        ``"doubtful"`` (a mask found, refused as doubtful: :class:`DoubtfulMaskError`).
    cpu_seconds : (N,) float
        Thread CPU time of each image's :func:`garment_mask` call, seconds (the fastest of
        ``repeats``; the photograph-mask fallback included where it ran).
    """

    seeds: np.ndarray
    categories: np.ndarray
    ious: np.ndarray
    outcomes: np.ndarray
    cpu_seconds: np.ndarray

    def silently_wrong(self, level: float = 0.9) -> np.ndarray:
        """Which images got a mask returned whose IoU is below ``level``: (N,) bool."""
        return (self.outcomes == "mask") & (self.ious < level)


def evaluate_plain_masks(
    seeds: range, *, image_size: tuple[int, int] = (640, 480), repeats: int = 1
) -> PlainMaskScores:
    """The plain mask :func:`graphcloth.masks.garment_mask` of the clean rendering of every
    category's garment ``seeds`` at ``image_size`` (width, height; pixels): what was refused,
    refused as doubtful, each returned mask's IoU, and each call's thread CPU time (the
    fastest of ``repeats`` calls).

    Raises
    ------
    robots.checks.ArgumentValueError
        An empty seed range, or ``repeats`` below 1.
    """
    if len(seeds) == 0:
        raise ArgumentValueError(f"seeds must not be empty, got {seeds!r}")
    if repeats < 1:
        raise ArgumentValueError(f"repeats must be at least 1, got {repeats}")
    rows = []
    for seed in seeds:
        for category in CATEGORIES:
            garment = sample_garment(category, rng=seed, image_size=image_size)
            fastest = np.inf
            for _ in range(repeats):
                start = time.thread_time()
                try:
                    mask, outcome = garment_mask(garment.image), "mask"
                except DoubtfulMaskError:
                    mask, outcome = None, "doubtful"
                except MaskError:
                    mask, outcome = None, "refused"
                fastest = min(fastest, time.thread_time() - start)
            iou = 0.0
            if mask is not None:
                iou = float((mask & garment.mask).sum() / (mask | garment.mask).sum())
            rows.append((seed, category, iou, outcome, fastest))
    columns = [np.array(column) for column in zip(*rows, strict=True)]
    return PlainMaskScores(*columns)
