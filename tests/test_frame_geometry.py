"""frame_geometry.boundary_points and outer_contours trace the garment's box only: the whole
image's points."""

import cv2
import numpy as np
import pytest

from graphcloth.frame_geometry import boundary_points, outer_contours, pixel_moments
from graphcloth.garments import sample_garment
from robots.checks import ArgumentValueError


def _masks():
    rng = np.random.default_rng(0)
    for _ in range(200):
        # Overlapping boxes toggled on: holes, islands and pieces at the image's edges.
        mask = np.zeros((50, 70), bool)
        for _ in range(rng.integers(1, 6)):
            y, x = rng.integers(0, 50), rng.integers(0, 70)
            mask[y : y + rng.integers(1, 30), x : x + rng.integers(1, 30)] ^= True
        if mask.any():
            yield mask
    yield sample_garment("trousers", rng=0, image_size=(640, 480)).mask


def test_boundary_points_are_the_whole_images_contours_and_moments():
    for mask in _masks():
        contours, _ = cv2.findContours(mask.view(np.uint8), cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
        moments = cv2.moments(mask.view(np.uint8), binaryImage=True)
        points, centre, size = boundary_points(mask)
        np.testing.assert_array_equal(points, np.concatenate([c[:, 0] for c in contours]))
        assert size == np.sqrt(moments["m00"])
        expected = np.array([moments["m10"], moments["m01"]]) / moments["m00"]
        np.testing.assert_allclose(centre, expected, rtol=1e-12)


def test_outer_contours_are_the_whole_images():
    for mask in _masks():
        contours, _ = cv2.findContours(
            mask.view(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE
        )
        found = outer_contours(mask)
        assert len(found) == len(contours)
        for a, b in zip(found, contours, strict=True):
            np.testing.assert_array_equal(a, b)


def test_pixel_moments_are_opencvs():
    for mask in _masks():
        moments = cv2.moments(mask.view(np.uint8), binaryImage=True)
        found = pixel_moments(mask)
        assert found == (moments["m00"], moments["m10"], moments["m01"])
        assert all(type(value) is float for value in found)
    with pytest.raises(ArgumentValueError, match="bool"):
        pixel_moments(np.full((4, 4), 255, np.uint8))


def test_boundary_points_take_a_0_255_mask_as_its_bool_one():
    mask = next(iter(_masks()))
    points, centre, size = boundary_points(mask.astype(np.uint8) * 255)
    expected = boundary_points(mask)
    np.testing.assert_array_equal(points, expected[0])
    np.testing.assert_array_equal(centre, expected[1])
    assert size == expected[2]
