"""The fast kernels of the mask path agree with the plain OpenCV computations they replace."""

import cv2
import numpy as np

from graphcloth.mask_boundary import _window_sums, replace_boundary
from graphcloth.masks import component_areas


def _blobs(seed: int, shape=(90, 120)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    noise = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 3.0)
    return (noise > np.median(noise)).astype(np.uint8)


def test_component_areas_are_opencvs_labels_and_areas():
    for seed in range(5):
        binary = _blobs(seed)
        for connectivity in (4, 8):
            count, labels, areas = component_areas(binary, connectivity)
            expected = cv2.connectedComponentsWithStats(binary, connectivity=connectivity)
            assert count == expected[0] > 2
            np.testing.assert_array_equal(labels, expected[1])
            np.testing.assert_array_equal(areas, expected[2][:, cv2.CC_STAT_AREA])


def test_window_sums_are_box_filters_with_the_border_replicated():
    rng = np.random.default_rng(3)
    region = _blobs(7)
    colours = rng.integers(0, 256, (*region.shape, 3), dtype=np.uint8)
    inner = cv2.erode(region, np.ones((3, 3), np.uint8))
    outer = 1 - cv2.dilate(region, np.ones((3, 3), np.uint8))
    ys, xs = np.nonzero((inner == 0) & (outer == 0))
    sums, counts = _window_sums(colours.reshape(-1, 3), inner, outer, ys, xs, 2)
    for k, reference in enumerate((inner, outer)):
        weighted = colours.astype(np.float64) * reference[..., None]
        box = cv2.boxFilter(weighted, -1, (5, 5), normalize=False, borderType=cv2.BORDER_REPLICATE)
        total = cv2.boxFilter(
            reference.astype(np.float64),
            -1,
            (5, 5),
            normalize=False,
            borderType=cv2.BORDER_REPLICATE,
        )
        np.testing.assert_array_equal(sums[k], box[ys, xs])
        np.testing.assert_array_equal(counts[k], total[ys, xs])


def test_replace_boundary_moves_a_shifted_edge_back():
    # A grey garment on a white table, its mask one pixel too wide on the right.
    image = np.full((60, 80, 3), 230, np.uint8)
    image[15:45, 20:50] = (60, 90, 140)
    region = np.zeros((60, 80), bool)
    region[15:45, 20:51] = True
    fixed = replace_boundary(image, region)
    truth = np.zeros_like(region)
    truth[15:45, 20:50] = True
    np.testing.assert_array_equal(fixed, truth)
