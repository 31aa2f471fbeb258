"""The bin-picking pinch descent on hand-made depth maps: fingertips half a layer spacing into
a flat item, the middle of the window where another item lies lower in the footprint, and no
pinch (the filter chain's ``pinch`` drops the point) where another item lies higher."""

import numpy as np
import pytest

from graphcloth.grasp.filter_chain import filter_points
from graphcloth.pipeline.bin_pinch import FOOTPRINT_RADIUS, INNER_RADIUS, PinchDescent

SIZE = 121  # pixels a side; 1 mm a pixel at 1 m with a focal length of 1000 px


def _descent(z: np.ndarray, *, lowest: float = -1.0) -> PinchDescent:
    rows, cols = np.indices(z.shape)
    world = np.stack([cols * 0.001, rows * 0.001, z], axis=-1)
    return PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, lowest)


def _scene(other_height: float, other_distance_mm: int):
    """A flat item at 10 mm over the left of the map, another item at ``other_height`` in a
    5-px strip ``other_distance_mm`` right of the centre pixel (60, 60)."""
    z = np.full((SIZE, SIZE), 0.0)
    own = np.zeros((SIZE, SIZE), dtype=bool)
    own[:, : 60 + other_distance_mm] = True
    z[own] = 0.010
    strip = slice(60 + other_distance_mm, 65 + other_distance_mm)
    z[:, strip] = other_height
    return z, own


def test_the_footprint_is_the_pads_half_diagonal_and_the_inner_disc_half_their_width():
    # the pads' box, 0.042 m by the 0.0607 m opening, grown by the cloth's 3 mm radius
    assert FOOTPRINT_RADIUS == pytest.approx(0.5 * np.hypot(0.048, 0.019 + 2 * 0.020833 + 0.006))
    assert INNER_RADIUS == pytest.approx(0.021)


def test_fingertips_go_half_a_spacing_into_a_flat_item_alone():
    z, own = _scene(0.0, 50)  # the other item beyond the footprint
    (tip,) = _descent(z).tips(np.array([[60.0, 60.0]]), own)
    assert tip == pytest.approx(0.010 - 0.003)


def test_a_lower_item_in_the_footprint_raises_the_fingertips_to_the_window_middle():
    z, own = _scene(0.009, 30)  # 30 mm away: swept by the pads at some yaw, 1 mm lower
    (tip,) = _descent(z).tips(np.array([[60.0, 60.0]]), own)
    assert tip == pytest.approx(0.5 * (0.009 + 0.010))


def test_a_higher_item_in_the_footprint_leaves_no_pinch_and_the_chain_drops_the_point():
    z, own = _scene(0.011, 30)
    descent = _descent(z)
    assert np.isnan(descent.tips(np.array([[60.0, 60.0]]), own)).all()
    # far from the high strip the item can be pinched alone
    (far,) = descent.tips(np.array([[20.0, 60.0]]), own)
    assert far == pytest.approx(0.007)

    def takes_more(xy, area):
        return np.isnan(descent.tips(xy, area))

    depth = np.full(z.shape, 1.0) - z
    kept = filter_points(
        own, depth, edge_margin=0.0, height_percentiles=(0, 100), pinch=takes_more,
    ).kept  # fmt: skip
    cols = np.flatnonzero(kept.any(axis=0))
    # every kept point is more than the footprint (41.1 mm) left of the strip at column 90
    assert cols.max() < 90 - FOOTPRINT_RADIUS * 1000 + 1
    assert cols.max() > 90 - FOOTPRINT_RADIUS * 1000 - 3


def test_the_arms_lowest_reach_leaves_no_pinch_on_an_item_below_it():
    z, own = _scene(0.0, 50)
    (tip,) = _descent(z, lowest=0.0105).tips(np.array([[60.0, 60.0]]), own)
    assert np.isnan(tip)
    (tip,) = _descent(z, lowest=0.008).tips(np.array([[60.0, 60.0]]), own)
    assert tip == pytest.approx(0.008)


def test_a_bite_drops_a_pinch_the_lowest_reach_leaves_shallow():
    z, own = _scene(0.0, 50)  # a flat item, its top at 10 mm
    rows, cols = np.indices(z.shape)
    world = np.stack([cols * 0.001, rows * 0.001, z], axis=-1)
    # the lowest reach 0.5 mm under the top: a pinch without a bite, none with 1.5 mm
    shallow = PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, 0.0095)
    (tip,) = shallow.tips(np.array([[60.0, 60.0]]), own)
    assert tip == pytest.approx(0.0095)
    bitten = PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, 0.0095, bite=0.0015)
    assert np.isnan(bitten.tips(np.array([[60.0, 60.0]]), own)).all()
    # half a spacing in, as without the bite, where the reach allows it
    deep = PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, -1.0, bite=0.0015)
    assert deep.tips(np.array([[60.0, 60.0]]), own)[0] == pytest.approx(0.007)
    with pytest.raises(ValueError, match="bite"):
        PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, -1.0, bite=-0.001)
