"""FDR, coverage, IoU, pixel accuracy and the Hungarian matching on hand-made label images."""

import numpy as np
import pytest

from graphcloth.segment.metrics import score_image, summarise
from robots.checks import ArgumentValueError


def _two_items() -> np.ndarray:
    """10 x 10 image: item 1 in columns 0-3, item 2 in columns 5-9 (rows 0-9), table column 4."""
    instances = np.zeros((10, 10), dtype=np.int32)
    instances[:, :4] = 1
    instances[:, 5:] = 2
    return instances


def test_perfect_prediction_has_no_false_discovery_and_full_coverage():
    instances = _two_items()
    labels = np.where(instances == 1, 2, np.where(instances == 2, 1, 0))  # swapped numbering
    scores = score_image(labels, instances)
    assert [(s.item, s.area) for s in scores.items] == [(1, 2), (2, 1)]
    assert all(s.fdr == 0.0 and s.coverage == 1.0 and s.iou == 1.0 for s in scores.items)
    assert scores.pixel_accuracy == 1.0
    assert scores.unmatched_area_px == 0


def test_fdr_and_coverage_of_an_area_spilling_onto_the_table_and_a_neighbour():
    instances = _two_items()
    labels = np.zeros_like(instances)
    labels[:5, :6] = 1  # 20 px of item 1, 5 px table, 5 px of item 2
    labels[:, 7:] = 2  # 30 px of item 2 out of its 50
    scores = score_image(labels, instances)
    first, second = scores.items
    assert first.area == 1 and second.area == 2
    assert first.fdr == pytest.approx(10 / 30)
    assert first.coverage == pytest.approx(20 / 40)
    assert first.iou == pytest.approx(20 / (30 + 40 - 20))
    assert second.fdr == 0.0
    assert second.coverage == pytest.approx(30 / 50)
    # Right: table column 4 below row 5 (5 px), item 1 claimed (20), item 2 claimed (30).
    assert scores.pixel_accuracy == pytest.approx((5 + 20 + 30) / 100)


def test_matching_is_one_to_one_and_maximises_total_iou():
    instances = _two_items()
    labels = np.zeros_like(instances)
    labels[:, :6] = 1  # all of item 1 + the table column + one column of item 2
    labels[:, 6:] = 2  # the rest of item 2
    labels[:2, 8:] = 3  # a small piece of item 2
    scores = score_image(labels, instances)
    assert {s.item: s.area for s in scores.items} == {1: 1, 2: 2}
    assert scores.unmatched_area_px == 4  # area 3 lies on item 2 but is matched to nothing


def test_empty_prediction_has_zero_fdr_and_zero_coverage():
    instances = _two_items()
    scores = score_image(np.zeros_like(instances), instances)
    assert [s.fdr for s in scores.items] == [0.0, 0.0]
    assert [s.coverage for s in scores.items] == [0.0, 0.0]
    summary = summarise([scores])
    assert summary.mfdr == 0.0 and summary.coverage == 0.0 and summary.covered_share == 0.0


def test_summary_pools_items_over_images():
    instances = _two_items()
    labels = np.zeros_like(instances)
    labels[:, :5] = 1  # item 1 plus the table column: FDR 10/50, coverage 1
    summary = summarise([score_image(labels, instances), score_image(instances, instances)])
    assert summary.n_items == 4 and summary.n_images == 2
    assert summary.mfdr == pytest.approx((0.2 + 0 + 0 + 0) / 4)
    assert summary.coverage == pytest.approx((1 + 0 + 1 + 1) / 4)
    assert summary.covered_share == pytest.approx(3 / 4)


def test_bad_label_images_are_refused():
    instances = _two_items()
    with pytest.raises(ValueError, match="must be equal"):
        score_image(np.zeros((5, 5), dtype=np.int32), instances)
    with pytest.raises(ValueError, match="non-negative integer"):
        score_image(np.zeros((10, 10), dtype=np.float32), instances)


def test_scoring_counts_with_areas_dropped_equals_scoring_the_redrawn_image():
    from graphcloth.segment.interface import Segmentation
    from graphcloth.segment.metrics import joint_counts, keep_areas, score_counts
    from graphcloth.segment.refine import drop_unsure_areas

    rng = np.random.default_rng(3)
    instances = rng.integers(0, 4, size=(30, 40)).astype(np.int32)
    labels = rng.integers(0, 6, size=(30, 40)).astype(np.int32)
    found = Segmentation(labels, np.array([0.9, 0.2, 0.6, 0.4, 0.8]), "t")
    joint = joint_counts(labels, instances)
    assert joint.shape == (4, 6) and joint.sum() == labels.size
    for threshold in (0.0, 0.5, 0.85, 1.0):
        kept = drop_unsure_areas(found, min_confidence=threshold)
        redrawn = score_image(kept.labels, instances)
        counted = score_counts(keep_areas(joint, found.confidence >= threshold))
        assert counted.items == redrawn.items
        assert counted.pixel_accuracy == pytest.approx(redrawn.pixel_accuracy)
        assert (counted.unmatched_area_px, counted.predicted_px) == (
            redrawn.unmatched_area_px,
            redrawn.predicted_px,
        )
    with pytest.raises(ArgumentValueError):
        keep_areas(joint, np.ones(3, bool))
