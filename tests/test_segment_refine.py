"""Cutting class maps into areas at depth steps, edge margins and confidence filtering."""

import numpy as np
import pytest

from graphcloth.segment.interface import Segmentation, relabel_areas
from graphcloth.segment.refine import (
    above_table,
    depth_steps,
    drop_unsure_areas,
    fill_depth_regions,
    split_areas,
)
from graphcloth.segment.supervised import class_balance_weights


def _two_layered_items() -> tuple[np.ndarray, np.ndarray]:
    """One class over two touching items; the right one lies 6 mm higher (nearer)."""
    classes = np.zeros((40, 60), dtype=np.int32)
    classes[5:35, 5:55] = 3
    depth = np.full((40, 60), 0.95)
    depth[5:35, 5:55] = 0.93
    depth[5:35, 30:55] = 0.924
    return classes, depth


def test_depth_steps_mark_both_sides_of_a_jump_only():
    _, depth = _two_layered_items()
    steps = depth_steps(depth, step_m=0.004)
    assert steps[20, 29] and steps[20, 30]
    assert not steps[20, 15] and not steps[20, 45]
    # A 6 mm layer step is missed when the step asked for is larger.
    assert not depth_steps(depth, step_m=0.01)[20, 29:31].any()


def test_one_class_over_two_layered_items_becomes_two_areas():
    classes, depth = _two_layered_items()
    without = relabel_areas(
        split_areas(classes, None, margin_px=0), np.ones(classes.shape), min_area=10, method="t"
    )
    assert without.n_areas == 1
    cut = split_areas(classes, depth, step_m=0.004, margin_px=1)
    found = relabel_areas(cut, np.ones(classes.shape), min_area=10, method="t")
    assert found.n_areas == 2
    left, right = found.labels[20, 10], found.labels[20, 50]
    assert left != right and left > 0 and right > 0
    # The band along the step and along the outline is left at 0.
    assert not cut[20, 28:32].any() and not cut[4:7, 20].any()
    assert cut[20, 27] == 3 and cut[20, 32] == 3


def test_drop_unsure_areas_renumbers_the_kept_ones():
    labels = np.array([[1, 1, 2, 3], [0, 2, 2, 3]], dtype=np.int32)
    found = Segmentation(labels=labels, confidence=np.array([0.99, 0.5, 0.97]), method="t")
    kept = drop_unsure_areas(found, min_confidence=0.95)
    np.testing.assert_array_equal(kept.labels, [[1, 1, 0, 2], [0, 0, 0, 2]])
    np.testing.assert_allclose(kept.confidence, [0.99, 0.97])
    with pytest.raises(ValueError, match="min_confidence"):
        drop_unsure_areas(found, min_confidence=1.5)


def test_bad_inputs_are_refused():
    classes, depth = _two_layered_items()
    with pytest.raises(ValueError, match="must match"):
        split_areas(classes, depth[:-1])
    with pytest.raises(ValueError, match="step_m"):
        depth_steps(depth, step_m=0.0)
    with pytest.raises(ValueError, match="non-finite"):
        depth_steps(np.full((4, 4), np.nan), step_m=0.01)


def test_class_balance_weights_give_each_class_the_same_total():
    targets = np.array([0] * 90 + [1] * 8 + [2] * 2)
    weights = class_balance_weights(targets)
    totals = [weights[targets == c].sum() for c in range(3)]
    np.testing.assert_allclose(totals, [100 / 3] * 3, rtol=1e-5)
    assert weights.mean() == pytest.approx(1.0)


def test_above_table_is_the_cloth_nearer_than_the_most_common_depth():
    _, depth = _two_layered_items()
    cloth = above_table(depth, tolerance_m=0.004)
    assert cloth[20, 10] and cloth[20, 50] and not cloth[1, 1]
    assert not above_table(depth, tolerance_m=0.03).any()


def test_a_region_is_filled_only_when_one_class_clearly_claims_it():
    regions = np.zeros((10, 20), dtype=np.int32)
    regions[:, :10], regions[:, 10:] = 1, 2
    classes = np.zeros((10, 20), dtype=np.int32)
    classes[:6, :10] = 4  # region 1: 60% claimed, all by class 4
    classes[:3, 10:], classes[3:6, 10:] = 4, 5  # region 2: two looks
    filled = fill_depth_regions(classes, regions, purity=0.9, support=0.3)
    assert np.all(filled[:, :10] == 4)
    np.testing.assert_array_equal(filled[:, 10:], classes[:, 10:])
    assert np.all(fill_depth_regions(classes, regions, purity=0.9, support=0.7) == classes)
