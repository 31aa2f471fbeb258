"""Per-area confidence thresholds chosen on a tuning split, for a target false discovery rate.

A trained network segmenter gives each area a confidence (its mean class certainty). Which
confidence is enough is a property of the trained model, not of the method: it is chosen on
*tuning* scenes carved from the training scenes (never on the validation scenes), as the least
threshold that claims the most while the tuning scenes' mFDR stays within ``target_fdr``.
An empty prediction has FDR 0, so a threshold that meets the target always exists; what the
target costs is the coverage, which is reported beside it.

The tuning mFDR is itself an estimate: with ``margin_se`` the rule holds the mFDR *plus that
many standard errors* within the target (:func:`mfdr_standard_error`, clustered by scene:
the items of one pile share its errors). The previous pass chose at 0.49 % on 10 tuning
scenes and met 0.83 % on the validation scenes; on 50 tuning scenes the standard error is
still about 0.15 points at 0.3-0.5 % (scenes 26-35 of ``piles60`` and 0-39 of the seed-1000
set), so the choice at the edge of the target is a coin toss.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from robots.checks import ArgumentValueError, check_number

from .data import PileScene
from .interface import Segmentation
from .metrics import joint_counts, keep_areas, score_counts, summarise

#: fragment-joining similarities :func:`calibrate` tries (cosine of mean patch embeddings)
JOIN_GRID = (0.9, 0.93, 0.95, 0.97, 0.99)
#: similarities for joins across a depth step (folds) :func:`calibrate` tries with each joining
#: (None: never across a step)
FOLD_GRID = (None, 0.995)


@dataclass(frozen=True)
class Calibration:
    """The threshold chosen and what it gave on the tuning scenes.

    Attributes
    ----------
    min_confidence : float in [0, 1], the least kept area confidence
    mfdr, coverage : float, on the tuning scenes at that threshold
    uncalibrated_mfdr, uncalibrated_coverage : float, on the tuning scenes with every area kept
    scenes : int, tuning scenes
    mfdr_se : float, the standard error of ``mfdr`` (:func:`mfdr_standard_error`)
    fragment_join : float or None, the fragment-joining similarity chosen with it (None: no
        joining chosen, or a segmenter without it)
    fragment_fold_join : float or None, the similarity chosen for joins across a depth step
        (None: none chosen)
    """

    min_confidence: float
    mfdr: float
    coverage: float
    uncalibrated_mfdr: float
    uncalibrated_coverage: float
    scenes: int
    fragment_join: float | None = None
    fragment_fold_join: float | None = None
    mfdr_se: float = 0.0


def mfdr_standard_error(scores: list) -> float:
    """Standard error of the mFDR over the items of ``scores``, clustered by image.

    The mFDR is a ratio: the summed item FDRs over the item count. Its variance across images
    (the sampling unit: one pile's items share its look-alikes and layering) is the
    cluster-robust one, ``m / (m - 1) * sum_i (S_i - n_i * mFDR)^2 / N^2`` with ``S_i`` the
    summed FDR and ``n_i`` the items of image ``i``, ``N`` all items, ``m`` images.

    Parameters
    ----------
    scores : list of :class:`~graphcloth.segment.metrics.ImageScores`

    Returns
    -------
    float >= 0 (0 for a single image)
    """
    sums = np.array([sum(item.fdr for item in image.items) for image in scores])
    counts = np.array([len(image.items) for image in scores], dtype=np.float64)
    total = counts.sum()
    if len(scores) < 2 or total == 0:
        return 0.0
    mfdr = sums.sum() / total
    spread = np.sum((sums - counts * mfdr) ** 2) * len(scores) / (len(scores) - 1)
    return float(np.sqrt(spread) / total)


def choose_min_confidence(
    found: list[Segmentation],
    instances: list[np.ndarray],
    *,
    target_fdr: float,
    step: float = 0.01,
    margin_se: float = 0.0,
) -> Calibration:
    """The least area-confidence threshold (on a ``step`` grid) of most coverage within target.

    Parameters
    ----------
    found : the segmentations of the tuning scenes with every area kept
    instances : their ground-truth instance images (H, W) int
    target_fdr : float in [0, 1], the mFDR the threshold may not exceed
    step : float in (0, 1], grid of the thresholds tried
    margin_se : float >= 0, the mFDR plus this many of its standard errors may not exceed
        ``target_fdr`` (0: the mFDR alone)

    Returns
    -------
    Calibration
    """
    if not found or len(found) != len(instances):
        raise ArgumentValueError(f"{len(found)} segmentations for {len(instances)} scenes")
    check_number(target_fdr, "target_fdr", minimum=0.0, maximum=1.0)
    check_number(step, "step", minimum=0.0, maximum=1.0, low_open=True)
    check_number(margin_se, "margin_se", minimum=0.0)
    counts = [
        (joint_counts(f.labels, i), f.confidence) for f, i in zip(found, instances, strict=True)
    ]
    return choose_from_counts(counts, target_fdr=target_fdr, step=step, margin_se=margin_se)


def threshold_curve(
    counts: list[tuple[np.ndarray, np.ndarray]], *, step: float = 0.01
) -> list[tuple[float, float, float, float]]:
    """mFDR and coverage at every area-confidence threshold that changes what is kept.

    Parameters
    ----------
    counts : per scene, the item-by-area pixel counts
        (:func:`~graphcloth.segment.metrics.joint_counts`) and the areas' confidences (K,)
    step : float in (0, 1], grid of the thresholds tried

    Returns
    -------
    list of (threshold, mFDR, coverage, mFDR standard error) in rising threshold order; the
    last threshold (1 + step) keeps nothing
    """
    if not counts:
        raise ArgumentValueError("threshold_curve needs at least one scene")
    check_number(step, "step", minimum=0.0, maximum=1.0, low_open=True)
    confidences = np.concatenate([c for _, c in counts] + [np.zeros(1)])
    # Only thresholds at (the grid points just below) some area's confidence change anything.
    grid = np.unique(np.floor(confidences / step) * step)
    grid = np.append(grid, 1.0 + step)  # drops every area: FDR 0, always within target
    results = []
    for threshold in grid:
        # scoring the counts with the dropped areas as background equals scoring the label
        # images with drop_unsure_areas, without redrawing them at every threshold
        scores = [score_counts(keep_areas(joint, conf >= threshold)) for joint, conf in counts]
        s = summarise(scores)
        results.append((float(threshold), s.mfdr, s.coverage, mfdr_standard_error(scores)))
    return results


def choose_from_counts(
    counts: list[tuple[np.ndarray, np.ndarray]],
    *,
    target_fdr: float,
    step: float = 0.01,
    margin_se: float = 0.0,
) -> Calibration:
    """:func:`choose_min_confidence` from each scene's item-by-area counts and confidences."""
    check_number(target_fdr, "target_fdr", minimum=0.0, maximum=1.0)
    check_number(margin_se, "margin_se", minimum=0.0)
    results = threshold_curve(counts, step=step)
    first = results[0]
    within = [r for r in results if r[1] + margin_se * r[3] <= target_fdr]
    # most coverage; among equals the least threshold (results are in rising threshold order)
    best = max(within, key=lambda r: (r[2], -r[0]))
    return Calibration(
        min_confidence=min(best[0], 1.0),
        mfdr=best[1],
        coverage=best[2],
        uncalibrated_mfdr=first[1],
        uncalibrated_coverage=first[2],
        scenes=len(counts),
        mfdr_se=best[3],
    )


def calibrate(segmenter, scenes: list[PileScene], *, target_fdr: float, margin_se: float = 0.0):
    """``segmenter`` with its ``min_confidence`` chosen on ``scenes``, and the :class:`Calibration`.

    Methods without a configurable confidence (no ``config.min_confidence``) come back as they
    are, with None. A segmenter that joins fragments (``config.fragment_join`` not None) has
    its joining similarity chosen too, from no joining and :data:`JOIN_GRID`, each with the
    fold similarities of :data:`FOLD_GRID` (``fragment_fold_join``): the setting (similarity,
    fold similarity, least confidence) of most tuning coverage within ``target_fdr``.

    Parameters
    ----------
    segmenter : a :class:`~graphcloth.segment.methods.NetworkSegmenter` (or any Segmenter)
    scenes : tuning scenes (not validation scenes)
    target_fdr : float in [0, 1]
    margin_se : float >= 0, see :func:`choose_min_confidence`
    """
    config = getattr(segmenter, "config", None)
    if config is None or not hasattr(config, "min_confidence"):
        return segmenter, None
    if not scenes:
        raise ArgumentValueError("calibrate needs at least one tuning scene")
    joining = joining_settings(config)[0]
    settings, fields = calibration_settings(segmenter)
    counts = segmentation_counts(segmenter, scenes, settings=fields)
    best = None
    for (join, fold), found in zip(settings, counts, strict=True):
        chosen = choose_from_counts(found, target_fdr=target_fdr, margin_se=margin_se)
        chosen = replace(chosen, fragment_join=join, fragment_fold_join=fold)
        # most coverage; among equals the first (no joining, then the most joining, no folds
        # before folds)
        if best is None or chosen.coverage > best.coverage:
            best = chosen
    joined = {}
    if joining:
        joined = {"fragment_join": best.fragment_join}
        joined["fragment_fold_join"] = best.fragment_fold_join
    segmenter.config = replace(config, min_confidence=best.min_confidence, **joined)
    return segmenter, best


def calibration_settings(segmenter) -> tuple[list[tuple], list[dict]]:
    """The (joining, fold joining) settings :func:`calibrate` tries, and their fields.

    The pairs of :func:`joining_settings`; the fields are the ``SegmenterConfig`` fields of
    each (for :func:`segmentation_counts`; none for a segmenter that does not join).
    """
    joining, settings = joining_settings(segmenter.config)
    fields = [
        {"fragment_join": join, "fragment_fold_join": fold} if joining else {}
        for join, fold in settings
    ]
    return settings, fields


def joining_settings(config) -> tuple[bool, list[tuple[float | None, float | None]]]:
    """Whether ``config`` joins fragments, and the (joining, fold joining) pairs tried.

    No joining first, then each of :data:`JOIN_GRID` with each of :data:`FOLD_GRID`; a
    config that does not join fragments has the one setting (None, None).
    """
    joining = getattr(config, "fragment_join", None) is not None
    settings: list[tuple[float | None, float | None]] = [(None, None)]
    if joining:
        settings += [(join, fold) for join in JOIN_GRID for fold in FOLD_GRID]
    return joining, settings


def segmentation_counts(
    segmenter, scenes: list[PileScene], *, settings: list[dict]
) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """Per inference setting, per scene: the item-by-area counts and the areas' confidences.

    Every area is kept (``min_confidence`` 0). The network runs once per scene
    (:meth:`~graphcloth.segment.methods.NetworkSegmenter.network_outputs`), not once per
    setting; the segmenter's config is left as it was.

    Parameters
    ----------
    segmenter : a :class:`~graphcloth.segment.methods.NetworkSegmenter` (or any Segmenter
        with a ``config``)
    scenes : PileScene list
    settings : SegmenterConfig fields that act at inference only, one dict per setting
    """
    config = segmenter.config
    counts: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in settings]
    try:
        for scene in scenes:
            # a segmenter without a network (or one that does not expose it) runs whole
            cached = {}
            if hasattr(segmenter, "network_outputs"):
                cached = {"outputs": segmenter.network_outputs(scene.rgb)}
            for setting, found in zip(settings, counts, strict=True):
                segmenter.config = replace(config, min_confidence=0.0, **setting)
                area = segmenter.segment(scene.rgb, scene.depth, **cached)
                found.append((joint_counts(area.labels, scene.instances), area.confidence))
    finally:
        segmenter.config = config
    return counts
