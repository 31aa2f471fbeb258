import numpy as np
import pytest

from graphcloth.sorting.stereo import block_matching_disparity, depth_from_disparity, top_item

BACK, FRONT = 8, 24  # disparities of the background plane and of a raised square, pixels


def _pair(rng: np.random.Generator):
    """A rectified pair of random-dot planes: a raised square in front of a background."""
    h, w = 120, 200
    back = rng.integers(0, 256, size=(h, w + 64)).astype(np.uint8)
    front = rng.integers(0, 256, size=(h, w + 64)).astype(np.uint8)
    left = back[:, :w].copy()  # left(x) = right(x - d)
    right = back[:, BACK : BACK + w].copy()
    rows, cols = slice(40, 80), slice(100, 150)
    left[rows, cols] = front[rows, cols]
    shifted = slice(cols.start - FRONT, cols.stop - FRONT)
    right[rows, shifted] = front[rows, cols]
    square = np.zeros((h, w), bool)
    square[rows, cols] = True
    # Background pixels just left of the square in the left image are hidden in the right one.
    occluded = np.zeros((h, w), bool)
    occluded[rows, cols.start - (FRONT - BACK) : cols.start] = True
    return left, right, square, occluded


def test_block_matching_recovers_known_disparity_and_drops_occlusions():
    left, right, square, occluded = _pair(np.random.default_rng(0))
    result = block_matching_disparity(left, right, max_disparity=32, block=11)
    core = np.zeros_like(square)
    core[46:74, 106:144] = True
    assert result.valid[core].mean() > 0.95
    np.testing.assert_allclose(result.disparity[core & result.valid], FRONT, atol=1.0)
    background = np.zeros_like(square)
    background[5:30, 60:190] = True
    np.testing.assert_allclose(result.disparity[background & result.valid], BACK, atol=1.0)
    # The left-right check removes most of the occluded strip (block edges keep a few).
    inner_occluded = np.zeros_like(occluded)
    inner_occluded[46:74] = occluded[46:74]
    assert result.valid[inner_occluded].mean() < 0.3
    without_check = block_matching_disparity(left, right, max_disparity=32, lr_tolerance=1e6)
    assert without_check.valid[inner_occluded].mean() > result.valid[inner_occluded].mean()


def test_top_item_is_the_raised_square():
    left, right, square, _ = _pair(np.random.default_rng(1))
    result = block_matching_disparity(left, right, max_disparity=32)
    depth = depth_from_disparity(result.disparity, focal_px=400.0, baseline_m=0.1)
    labels = np.ones(square.shape, np.int32)
    labels[square] = 2
    top = top_item(labels, depth)
    assert top.area == 2
    assert top.mean_depth == pytest.approx(400.0 * 0.1 / FRONT, rel=0.05)


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="multiple of 16"):
        block_matching_disparity(
            np.zeros((20, 20), np.uint8), np.zeros((20, 20), np.uint8), max_disparity=10
        )
    with pytest.raises(ValueError, match="one shape"):
        block_matching_disparity(np.zeros((20, 20), np.uint8), np.zeros((20, 21), np.uint8))
    with pytest.raises(ValueError, match="valid depth"):
        top_item(np.ones((4, 4), int), np.full((4, 4), np.nan))
