"""shrink_mask gives OpenCV's INTER_AREA values bit for bit, on the garment's box only."""

import cv2
import numpy as np
import pytest

from graphcloth.mask_resize import shrink_mask
from robots.checks import ArgumentValueError


def _opencv(mask, factor=None, size=None):
    source = mask.astype(np.float32)
    if factor is not None:
        return cv2.resize(source, None, fx=factor, fy=factor, interpolation=cv2.INTER_AREA)
    return cv2.resize(source, size, interpolation=cv2.INTER_AREA)


@pytest.mark.parametrize("seed", range(6))
def test_equals_opencv_area_resize(seed):
    rng = np.random.default_rng(seed)
    height, width = rng.integers(40, 200, size=2)
    mask = np.zeros((height, width), bool)
    # A blob somewhere inside, touching an edge on some seeds, with noise in it.
    y0, x0 = rng.integers(0, height // 2), rng.integers(0, width // 2)
    y1, x1 = rng.integers(y0 + 5, height + 1), rng.integers(x0 + 5, width + 1)
    mask[y0:y1, x0:x1] = rng.random((y1 - y0, x1 - x0)) < 0.8
    for factor in (rng.uniform(0.05, 0.95), 0.5, 1 / 3, 0.37):
        np.testing.assert_array_equal(shrink_mask(mask, factor=factor), _opencv(mask, factor))
    size = (int(rng.integers(5, width + 1)), int(rng.integers(5, height + 1)))
    np.testing.assert_array_equal(shrink_mask(mask, size=size), _opencv(mask, size=size))


def test_empty_mask_and_bad_arguments():
    empty = np.zeros((30, 40), bool)
    assert shrink_mask(empty, factor=0.3).shape == (9, 12)
    assert not shrink_mask(empty, factor=0.3).any()
    with pytest.raises(ArgumentValueError, match="bool"):
        shrink_mask(empty.astype(np.uint8), factor=0.5)
    with pytest.raises(ArgumentValueError, match="one of"):
        shrink_mask(empty)
    with pytest.raises(ArgumentValueError, match="shrinks"):
        shrink_mask(empty, factor=1.5)
