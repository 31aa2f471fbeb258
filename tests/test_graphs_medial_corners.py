"""``convex_corners`` (numba chords and minima) finds the corners the plain numpy rule finds:
the chords' angle, the convex ones sharper than the limit, the local minima of the angle
over ``arm`` points either way (scipy's wrapped minimum filter), the first of each run."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from scipy import ndimage

from graphcloth.graphs.medial import convex_corners
from robots.geometry import signed_area


def _reference(mask: np.ndarray, max_angle_deg: float = 135.0) -> np.ndarray:
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    corners = []
    for contour in contours:
        points = contour[:, 0, :].astype(np.float64)
        arm = max(int(round(0.025 * len(points))), 3)
        if len(points) < 2 * arm + 1:
            continue
        before = np.roll(points, arm, axis=0) - points
        after = np.roll(points, -arm, axis=0) - points
        with np.errstate(invalid="ignore"):
            cosine = (before * after).sum(axis=1) / (
                np.linalg.norm(before, axis=1) * np.linalg.norm(after, axis=1)
            )
        angle = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
        turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
        convex = turn * (1.0 if signed_area(points) > 0 else -1.0) < 0
        minimum = angle <= ndimage.minimum_filter1d(angle, 2 * arm + 1, mode="wrap")
        keep = convex & (angle < max_angle_deg) & minimum
        keep &= ~np.roll(keep, 1)
        corners.append(points[keep][:, ::-1])
    return np.concatenate(corners).astype(np.int64) if corners else np.zeros((0, 2), np.int64)


@pytest.mark.parametrize("density", [0.35, 0.5, 0.65])
def test_random_masks_give_the_reference_corners(density: float) -> None:
    rng = np.random.default_rng(7)
    for _ in range(60):
        mask = np.zeros((42, 42), bool)
        mask[1:-1, 1:-1] = rng.random((40, 40)) < density
        np.testing.assert_array_equal(convex_corners(mask), _reference(mask))


def test_shapes_with_one_pixel_spurs_give_the_reference_corners() -> None:
    # Spurs one pixel wide make outlines that double back (chords of length zero).
    rng = np.random.default_rng(3)
    for _ in range(40):
        mask = np.zeros((80, 80), bool)
        cv2.ellipse(
            mask.view(np.uint8),
            (40, 40),
            tuple(rng.integers(8, 30, 2).tolist()),
            float(rng.uniform(0, 180)),
            0,
            360,
            1,
            -1,
        )
        for _ in range(4):
            x, y = rng.integers(5, 75, 2)
            cv2.line(mask.view(np.uint8), (40, 40), (int(x), int(y)), 1, 1)
        np.testing.assert_array_equal(convex_corners(mask), _reference(mask))
    triangle = np.zeros((60, 60), np.uint8)
    cv2.fillPoly(triangle, [np.array([[5, 50], [55, 50], [30, 5]])], 1)
    found = convex_corners(triangle.astype(bool))
    assert len(found) == 3  # the triangle's three corners
    np.testing.assert_array_equal(found, _reference(triangle.astype(bool)))
