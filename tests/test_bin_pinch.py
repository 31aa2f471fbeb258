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


def test_a_step_parts_two_garments_one_box_joins_and_the_higher_one_is_not_taken_too():
    """One box over two garments: a flat one at 10 mm and, 30 mm right of the grasp pixel, a
    strip of another lying 4 mm higher (a height step). As the box's own cloth the strip
    only lowers the window's floor, and the fingers would close under its top (both held);
    parted at the step it is another item's, higher than the grasp's, and the point is
    dropped. A pixel beyond the footprint is pinched alike either way."""
    z, own = _scene(0.014, 30)
    own[:, 90:95] = True  # the box holds the strip too
    rows, cols = np.indices(z.shape)
    world = np.stack([cols * 0.001, rows * 0.001, z], axis=-1)
    whole = PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, -1.0)
    parted = PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, -1.0, step=0.003)
    (tip,) = whole.tips(np.array([[60.0, 60.0]]), own)
    assert tip == pytest.approx(0.5 * (0.014 - 0.006 + 0.010)) and tip < 0.014
    assert np.isnan(parted.tips(np.array([[60.0, 60.0]]), own)).all()
    for descent in (whole, parted):
        (far,) = descent.tips(np.array([[20.0, 60.0]]), own)
        assert far == pytest.approx(0.007)
    # a step larger than the strip's leaves the box whole; a grasp pixel on a step has none
    wide = PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, -1.0, step=0.005)
    assert wide.tips(np.array([[60.0, 60.0]]), own)[0] == pytest.approx(tip)
    assert np.isnan(parted.tips(np.array([[89.0, 60.0]]), own)).all()
    with pytest.raises(ValueError, match="step"):
        PinchDescent(world, 1000.0, np.ones(z.shape), 0.006, -1.0, step=0.0)
