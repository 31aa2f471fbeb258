"""single_garment: the one-region shortcut gives what labelling gives; garment_in_box the
garment's own box and area, also where specks were dropped."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from graphcloth.graphs.attributes import GraphError
from graphcloth.graphs.region import SPECK_SHARE, garment_in_box, single_garment
from graphcloth.masks import MaskError


def _by_labelling(mask: np.ndarray) -> np.ndarray:
    """The garment by labelling alone: the one region of at least SPECK_SHARE of the largest."""
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), None, 8)
    areas = stats[1:, cv2.CC_STAT_AREA]
    parts = np.flatnonzero(areas >= SPECK_SHARE * areas.max())
    if len(parts) > 1:
        raise GraphError("several regions")
    return labels == parts[0] + 1


def _masks(seed: int, n: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    masks = []
    for k in range(n):
        h, w = (int(v) for v in rng.integers(4, 50, 2))
        noise = rng.random((h, w)).astype(np.float32)
        sigma = float(rng.uniform(1.0, 8.0))
        # Padded: a mask touching all four borders is refused before any labelling.
        mask = np.pad(cv2.GaussianBlur(noise, (0, 0), sigma) > rng.uniform(0.3, 0.7), 1)
        if k % 3 == 0:
            # A frame around it: whatever lies inside is islands in a hole.
            mask = np.pad(mask, 3)
            mask[1:-1, [1, -2]] = True
            mask[[1, -2], 1:-1] = True
        if mask.any():
            masks.append(mask)
    return masks


def test_single_garment_is_the_labelled_region():
    checked = 0
    for mask in _masks(0, 800):
        try:
            expected = _by_labelling(mask)
        except GraphError:
            with pytest.raises((GraphError, MaskError)):
                single_garment(mask)
            continue
        try:
            found = single_garment(mask)
        except (GraphError, MaskError) as error:
            assert "too small" in str(error) or "all four" in str(error)
            continue
        np.testing.assert_array_equal(found, expected)
        checked += 1
    assert checked > 150


def test_single_garment_drops_an_island_speck_in_a_hole():
    mask = np.zeros((40, 40), bool)
    mask[5:35, 5:35] = True
    mask[12:28, 12:28] = False  # a hole
    mask[19:21, 19:21] = True  # a speck inside it: a region of its own
    found = single_garment(mask)
    assert not found[19:21, 19:21].any()
    assert found.sum() == mask.sum() - 4


def test_garment_in_box_gives_the_garments_own_box_and_area():
    checked = dropped = 0
    for mask in _masks(1, 400):
        try:
            garment, box, area = garment_in_box(mask)
        except (GraphError, MaskError):
            continue
        np.testing.assert_array_equal(garment, single_garment(mask))
        assert box == cv2.boundingRect(garment.view(np.uint8))
        assert area == int(garment.sum())
        checked += 1
        dropped += bool((mask & ~garment).any())
    assert checked > 80 and dropped >= 1
    # A speck far off the garment: the garment's box, not the mask's.
    mask = np.zeros((60, 80), bool)
    mask[10:40, 20:50] = True
    mask[55, 75] = True
    garment, box, area = garment_in_box(mask)
    assert not garment[55, 75]
    assert box == (20, 10, 30, 30) and area == 900
