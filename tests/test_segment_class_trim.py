"""The decoder's pixel trim inside each area, on hand-made labels and class probabilities."""

import numpy as np
import pytest

from graphcloth.segment.class_trim import drop_empty_areas, trim_unsure_pixels
from robots.checks import ArgumentValueError


def _probabilities(classes: np.ndarray, certainty: np.ndarray, n_classes: int = 3) -> np.ndarray:
    """(C, H, W) probabilities: ``certainty`` on each pixel's class, the rest shared evenly."""
    rest = (1.0 - certainty) / (n_classes - 1)
    out = np.repeat(rest[None], n_classes, axis=0)
    np.put_along_axis(out, classes[None], certainty[None], axis=0)
    return out.astype(np.float32)


def test_an_area_loses_the_pixels_of_another_decoder_class():
    labels = np.zeros((8, 12), np.int32)
    labels[:, :9] = 1  # one area over two looks: class 0 on 6 columns, class 1 on 3
    labels[:, 9:] = 2
    classes = np.zeros((8, 12), np.int64)
    classes[:, 6:9] = 1
    classes[:, 9:] = 2
    probabilities = _probabilities(classes, np.full((8, 12), 0.9))
    trimmed = trim_unsure_pixels(labels, probabilities, min_probability=0.0)
    assert (trimmed[:, :6] == 1).all() and (trimmed[:, 6:9] == 0).all()
    assert (trimmed[:, 9:] == 2).all()  # one class throughout: untouched
    nothing = trim_unsure_pixels(np.zeros_like(labels), probabilities, min_probability=0.5)
    assert (nothing == 0).all()


def test_min_probability_trims_the_majority_class_pixels_the_decoder_is_unsure_of():
    labels = np.ones((6, 6), np.int32)
    certainty = np.full((6, 6), 0.9)
    certainty[0, :3] = 0.4  # still class 0, but unsure
    probabilities = _probabilities(np.zeros((6, 6), np.int64), certainty)
    assert (trim_unsure_pixels(labels, probabilities, min_probability=0.0) == 1).all()
    trimmed = trim_unsure_pixels(labels, probabilities, min_probability=0.5)
    assert (trimmed[0, :3] == 0).all() and trimmed.sum() == 36 - 3


def test_the_probabilities_come_to_the_labels_size():
    labels = np.ones((8, 8), np.int32)
    classes = np.zeros((4, 4), np.int64)
    classes[:, 3] = 1  # a quarter of the decoder's grid: another class
    trimmed = trim_unsure_pixels(
        labels, _probabilities(classes, np.full((4, 4), 0.9)), min_probability=0.0
    )
    assert trimmed.shape == (8, 8)
    assert (trimmed[:, :5] == 1).all() and (trimmed[:, 7] == 0).all()


def test_emptied_areas_are_dropped_and_the_rest_renumbered():
    labels = np.array([[0, 1, 3], [3, 3, 0]], np.int32)
    kept, confidence = drop_empty_areas(labels, np.array([0.9, 0.8, 0.7]))
    assert np.array_equal(kept, [[0, 1, 2], [2, 2, 0]])
    assert np.array_equal(confidence, [0.9, 0.7])


def test_bad_input_is_refused():
    probabilities = _probabilities(np.zeros((4, 4), np.int64), np.full((4, 4), 0.9))
    with pytest.raises(ArgumentValueError):
        trim_unsure_pixels(np.ones((4, 4), np.int32), probabilities, min_probability=1.5)
    with pytest.raises(ArgumentValueError):
        trim_unsure_pixels(-np.ones((4, 4), np.int32), probabilities, min_probability=0.5)
    with pytest.raises(ArgumentValueError):
        trim_unsure_pixels(np.ones((4, 4), np.int32), probabilities[0], min_probability=0.5)
    with pytest.raises(ArgumentValueError):
        drop_empty_areas(np.full((2, 2), 3, np.int32), np.array([0.5]))
