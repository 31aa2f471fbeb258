"""The fast kernels of the mask path agree with the plain OpenCV computations they replace."""

import cv2
import numpy as np

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.mask_boundary import _window_sums, replace_boundary
from graphcloth.masks import component_areas
from graphcloth.table_distance import SHADOW_DARKEST, median, table_distances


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


def _numpy_table_distances(rgb, border, chroma_floor):
    """The table distances as plain numpy expressions (the kernels' reference)."""
    rgb = rgb + np.float32(1.0)
    red, green, blue = cv2.split(rgb)
    total = red + green + blue
    log_total = cv2.log(total)

    def frame(values):
        parts = [values[:border], values[-border:], values[:, :border], values[:, -border:]]
        return np.concatenate([p.reshape(-1) for p in parts])

    scaled = []
    for plane in (red / total, green / total):
        values = frame(plane)
        centre = np.median(values)
        spread = max(np.median(np.abs(values - centre)) * 1.4826, chroma_floor)
        scaled.append((plane - np.float32(centre)) / np.float32(spread))
    log_frame = frame(log_total)
    log_centre = float(np.median(log_frame))
    log_spread = max(float(np.median(np.abs(log_frame - log_centre))) * 1.4826, 0.02)
    colour = cv2.magnitude(*scaled)
    relative = log_total - np.float32(log_centre)
    darkest = np.float32(np.log(SHADOW_DARKEST))
    dimmed = colour * np.exp(np.clip(relative, darkest, np.float32(0.0)))
    excess = np.maximum(relative, 0) + np.minimum(relative - darkest, 0)
    shadowless = cv2.magnitude(dimmed, excess * np.float32(1.0 / log_spread))
    plain = cv2.magnitude(colour, relative * np.float32(1.0 / (3.0 * log_spread)))
    return shadowless, plain


def test_table_distances_are_the_numpy_expressions():
    rng = np.random.default_rng(5)
    for seed in range(3):
        garment = sample_garment(CATEGORIES[seed], rng=seed, image_size=(120, 90))
        rgb = cv2.GaussianBlur(garment.image.astype(np.float32), (0, 0), 1.0)
        for chroma_floor in (0.004, 0.008):
            fast = table_distances(rgb, 2, chroma_floor)
            reference = _numpy_table_distances(rgb, 2, chroma_floor)
            for ours, expected in zip(fast, reference, strict=True):
                # OpenCV's log and magnitude round by a unit in the last place or so
                # differently with the buffer's alignment: equal to float32 rounding.
                np.testing.assert_allclose(ours, expected, rtol=1e-6, atol=1e-6)
    for n in (1, 2, 7, 8, 101, 1000):
        values = rng.random(n).astype(np.float32)
        assert median(values) == np.median(values) and median(values).dtype == np.float32
