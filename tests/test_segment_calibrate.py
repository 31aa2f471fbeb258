"""Area-confidence thresholds chosen on tuning scenes for a target mFDR."""

import numpy as np
import pytest

from graphcloth.segment.calibrate import choose_min_confidence
from graphcloth.segment.experiment import split_tuning
from graphcloth.segment.interface import Segmentation


def _scene() -> tuple[Segmentation, np.ndarray]:
    """Three items; area 1 lies on item 1, area 2 spills over items 2 and 3 (FDR 0.5)."""
    instances = np.zeros((20, 30), np.int32)
    instances[:, :10], instances[:, 10:20], instances[:, 20:] = 1, 2, 3
    labels = np.zeros_like(instances)
    labels[:, :10] = 1
    labels[:, 12:28] = 2
    return Segmentation(labels, np.array([0.93, 0.71]), "t"), instances


def test_the_threshold_drops_the_unsure_bad_area_for_a_strict_target():
    found, instances = _scene()
    strict = choose_min_confidence([found], [instances], target_fdr=0.005)
    assert 0.71 < strict.min_confidence <= 0.93
    assert strict.mfdr == 0.0 and strict.coverage == pytest.approx(1 / 3)
    assert strict.uncalibrated_mfdr > 0.1
    # a lax target keeps both areas: more coverage
    lax = choose_min_confidence([found], [instances], target_fdr=0.5)
    assert lax.min_confidence <= 0.71 and lax.coverage > strict.coverage


def test_no_area_meets_the_target_then_nothing_is_kept():
    found, instances = _scene()
    bad = Segmentation((found.labels == 2).astype(np.int32), np.array([0.71]), "t")
    chosen = choose_min_confidence([bad], [instances], target_fdr=0.0)
    assert chosen.coverage == 0.0 and chosen.mfdr == 0.0 and chosen.min_confidence > 0.71


def test_the_tuning_scenes_are_the_last_training_scenes_and_one_is_left_to_train():
    scenes = list(range(36))
    fit, tune = split_tuning(scenes, 0.28)
    assert fit == list(range(26)) and tune == list(range(26, 36))
    assert split_tuning([0, 1], 0.9) == ([0], [1])
    assert split_tuning(scenes, 0.0) == (scenes, [])


class _JoiningSegmenter:
    """Areas that depend on ``config.fragment_join`` as fragment joining would make them.

    No joining: half of item 1; a similarity under 0.95: items 1 and 2 in one area (FDR 0.5);
    0.95 or more: all of item 1.
    """

    name = "t"

    def __init__(self) -> None:
        from graphcloth.segment.settings import SegmenterConfig

        self.config = SegmenterConfig(fragment_join=0.9)

    def segment(self, rgb, depth=None):
        labels = np.zeros((20, 30), np.int32)
        join = self.config.fragment_join
        if join is None:
            labels[:, :5] = 1
        elif join < 0.95:
            labels[:, :20] = 1
        else:
            labels[:, :10] = 1
        return Segmentation(labels, np.array([0.8]), "t")


def test_calibrate_chooses_the_joining_of_most_coverage_within_target():
    from graphcloth.segment.calibrate import calibrate
    from graphcloth.segment.data import PileScene

    _, instances = _scene()
    scene = PileScene(
        rgb=np.zeros((20, 30, 3), np.uint8), depth=np.ones((20, 30), np.float32),
        instances=instances, categories=("towel", "top", "shorts"), name="t",
    )  # fmt: skip
    segmenter, chosen = calibrate(_JoiningSegmenter(), [scene], target_fdr=0.005)
    assert chosen.fragment_join == 0.95 and segmenter.config.fragment_join == 0.95
    assert chosen.mfdr == 0.0 and chosen.coverage == pytest.approx(1 / 3)
    # a lax target lets the merged area in: as much coverage, and the most joining comes first
    _, lax = calibrate(_JoiningSegmenter(), [scene], target_fdr=0.5)
    assert lax.fragment_join is not None and lax.fragment_join < 0.95


def test_the_mfdr_standard_error_is_clustered_by_image_and_widens_the_margin():
    from graphcloth.segment.calibrate import mfdr_standard_error
    from graphcloth.segment.metrics import ImageScores, ItemScore

    def image(*fdrs: float) -> ImageScores:
        items = tuple(ItemScore(k + 1, k + 1, f, 1.0, 1.0, 10) for k, f in enumerate(fdrs))
        return ImageScores(items=items, pixel_accuracy=1.0, unmatched_area_px=0, predicted_px=10)

    # two images of two items: summed FDRs 0.2 and 0 around a mean of 0.05 per item
    se = mfdr_standard_error([image(0.1, 0.1), image(0.0, 0.0)])
    assert se == pytest.approx(np.sqrt(2 * (0.1**2 + 0.1**2)) / 4)
    assert mfdr_standard_error([image(0.1, 0.0)]) == 0.0
    assert mfdr_standard_error([image(0.02, 0.02), image(0.02, 0.02)]) == pytest.approx(0.0)
    # one scene with the spilled area (summed FDR 0.5 over 3 items), one clean: mFDR 0.083,
    # standard error 0.083; a 10 % target keeps the spilled area, unless one error is added
    found, instances = _scene()
    clean = Segmentation((found.labels == 1).astype(np.int32), np.array([0.93]), "t")
    pair = ([found, clean], [instances, instances])
    kept = choose_min_confidence(*pair, target_fdr=0.1)
    assert kept.min_confidence <= 0.71 and kept.mfdr == pytest.approx(0.5 / 6)
    assert kept.mfdr_se == pytest.approx(0.5 / 6)
    careful = choose_min_confidence(*pair, target_fdr=0.1, margin_se=1.0)
    assert careful.min_confidence > 0.71 and careful.mfdr == 0.0


def test_the_threshold_curve_runs_from_every_area_kept_to_none():
    from graphcloth.segment.calibrate import threshold_curve
    from graphcloth.segment.metrics import joint_counts

    found, instances = _scene()
    curve = threshold_curve([(joint_counts(found.labels, instances), found.confidence)])
    thresholds = [point[0] for point in curve]
    assert thresholds == sorted(thresholds)
    assert curve[0][1] > 0.1 and curve[0][2] > 0.5  # both areas kept: the spilling one too
    assert curve[-1][1:3] == (0.0, 0.0)  # the last threshold keeps nothing
    # coverage never rises as the threshold does
    assert all(a[2] >= b[2] for a, b in zip(curve[:-1], curve[1:], strict=True))
