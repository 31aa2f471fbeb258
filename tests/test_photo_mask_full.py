"""The photograph mask's full-resolution step on the region's box gives the whole image's."""

import cv2
import numpy as np
import pytest

from graphcloth.photo_mask import _full_resolution


def _whole_image(sharp, region, edge_level, shape, scale):
    # The step as written before the box: everything upsampled.
    h, w = shape
    full_distance = cv2.resize(sharp, (w, h), interpolation=cv2.INTER_LINEAR)
    full_region = cv2.resize(region.view(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST)
    band = np.ones((2 * max(int(round(1.5 / scale)), 1) + 1,) * 2, np.uint8)
    near = cv2.dilate(full_region, band) > 0
    inside = cv2.erode(full_region, band) > 0
    return ((full_distance > edge_level) & near) | inside


@pytest.mark.parametrize("factor", [2, 3, 4])
def test_box_step_equals_whole_image_step(factor):
    rng = np.random.default_rng(factor)
    for _ in range(20):
        sh, sw = (int(v) for v in rng.integers(20, 120, size=2))
        # A smooth distance map whose level crosses near the region's edge.
        sharp = cv2.GaussianBlur((rng.random((sh, sw)) * 10).astype(np.float32), (0, 0), 1.5)
        region = np.zeros((sh, sw), bool)
        y0, x0 = (int(v) for v in rng.integers(0, [sh - 5, sw - 5]))
        y1, x1 = int(rng.integers(y0 + 3, sh + 1)), int(rng.integers(x0 + 3, sw + 1))
        region[y0:y1, x0:x1] = rng.random((y1 - y0, x1 - x0)) < 0.97
        shape = (factor * sh, factor * sw)
        for level in np.quantile(sharp, [0.2, 0.5, 0.8]).tolist():
            found = _full_resolution(sharp, region, level, shape, 1.0 / factor)
            assert found.shape == shape
            np.testing.assert_array_equal(
                found, _whole_image(sharp, region, level, shape, 1.0 / factor)
            )
