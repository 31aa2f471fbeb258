"""The thinning kernel gives scikit-image's Zhang-Suen skeleton, pixel for pixel."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from skimage.morphology import skeletonize

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.graphs.thinning import thin


def _random_masks(seed: int, n: int) -> list[np.ndarray]:
    """Speckle (every neighbourhood occurs) and smooth blobs of random sizes."""
    rng = np.random.default_rng(seed)
    masks = []
    for k in range(n):
        h, w = (int(v) for v in rng.integers(3, 60, 2))
        if k % 2:
            masks.append(rng.random((h, w)) < rng.uniform(0.2, 0.95))
        else:
            noise = rng.random((h, w)).astype(np.float32)
            blurred = cv2.GaussianBlur(noise, (0, 0), float(rng.uniform(0.5, 4.0)))
            masks.append(blurred > rng.uniform(0.3, 0.7))
    return masks


def test_thin_is_skimage_skeletonize_on_random_masks():
    for mask in _random_masks(0, 600):
        np.testing.assert_array_equal(thin(mask), skeletonize(mask))


@pytest.mark.parametrize("category", CATEGORIES)
def test_thin_is_skimage_skeletonize_on_garments(category):
    # Garment masks at the skeleton's working size (128 px), touching the border or not.
    for seed in range(2):
        mask = sample_garment(category, rng=seed, image_size=(128, 128)).mask
        for image in (mask, np.pad(mask, 1), mask[10:-10, 5:]):
            np.testing.assert_array_equal(thin(image), skeletonize(image))


def test_thin_keeps_edge_cases():
    assert not thin(np.zeros((5, 7), bool)).any()
    single = np.zeros((5, 5), bool)
    single[2, 2] = True
    np.testing.assert_array_equal(thin(single), single)
    full = np.ones((6, 9), bool)  # touching every border
    np.testing.assert_array_equal(thin(full), skeletonize(full))
    assert thin(np.ones((4, 4), np.uint8)).dtype == bool
