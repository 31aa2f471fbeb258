"""Shape cues read from the full mask: a belt's free end is a strap, a towel has none; a
neckline's depth, whatever the garment's rotation."""

import cv2
import numpy as np
import pytest

from graphcloth.garments.states import STATES, sample_lying_garment, state_applies
from graphcloth.masks import MaskError
from graphcloth.shape_cues import (
    _NECK_BAND,
    hem_notch,
    neck_depth,
    shoulder_spread,
    strap_share,
    top_band_width,
)

# Seeds away from the tuning seeds (200000...) and the held-out ones (100000...).
SEEDS = range(300_000, 300_004)


def test_a_belts_free_end_is_a_strap():
    shares = [
        strap_share(sample_lying_garment(category, rng=seed, state="belt").garment.mask)
        for category in ("skirt", "trousers")
        for seed in SEEDS
    ]
    assert np.median(shares) > 0.005
    assert max(shares) < 0.1  # a strap, not the garment


@pytest.mark.parametrize("state", [s for s in STATES if state_applies("towel", s)])
def test_a_towel_has_no_strap_in_any_state(state):
    for seed in SEEDS:
        mask = sample_lying_garment("towel", rng=seed, state=state).garment.mask
        assert strap_share(mask) < 0.004, seed


def test_a_strap_is_narrow_and_reaches_out():
    mask = np.zeros((120, 160), bool)
    mask[20:100, 30:110] = True  # a square body, sqrt(area) 80 px: radius 4 px
    assert strap_share(mask) == 0.0
    bump = mask.copy()
    bump[50:62, 110:122] = True  # a bump as wide as long: the opening keeps it
    assert strap_share(bump) == 0.0
    sliver = mask.copy()
    sliver[17:20, 40:100] = True  # a step 3 px high along the top edge: cut, but it stays
    assert strap_share(sliver) == 0.0
    strap = mask.copy()
    strap[54:58, 110:140] = True  # 4 px wide, 30 px out
    assert 0.01 < strap_share(strap) < 0.03


def _turned(outline, up, degrees):
    """``outline`` (N, 2) turned by ``degrees`` about its mean, filled at 1/16-pixel vertex
    precision into a 200 x 200 mask, and ``up`` turned with it."""
    theta = np.deg2rad(degrees)
    rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    points = (outline - outline.mean(axis=0)) @ rotation.T + 100.3
    mask = np.zeros((200, 200), np.uint8)
    cv2.fillPoly(mask, [np.rint(points * 16).astype(np.int32)], 1, shift=4)
    return mask.astype(bool), rotation @ np.asarray(up, np.float64)


def test_a_known_neckline_is_measured_in_the_garments_frame_at_any_rotation():
    # A 100 x 120 px body whose top edge dips in a parabola 10 px deep and 50 px wide: the
    # median of the profile over the middle band is its height at half the band's width.
    width, height, half_neck, dip = 100.0, 120.0, 25.0, 10.0
    across = np.linspace(-half_neck, half_neck, 41)
    neckline = np.column_stack([across, dip * (1 - (across / half_neck) ** 2)])
    outline = np.array(
        [(-width / 2, 0.0), *neckline, (width / 2, 0.0), (width / 2, height), (-width / 2, height)]
    )
    size = np.sqrt(width * height - 4 / 3 * half_neck * dip)
    expected = dip * (1 - (_NECK_BAND * width / 2 / half_neck) ** 2) / size
    for degrees in range(0, 360, 15):
        depth = neck_depth(*_turned(outline, (0.0, -1.0), degrees))
        assert abs(depth - expected) < 1.0 / size, degrees  # within a pixel


def test_a_garments_neck_depth_does_not_depend_on_its_rotation():
    # The top profile is binned by the pixel in the garment's frame, where the outline's
    # points (on the image's grid, steps up to sqrt(2) long) left columns without a point of
    # the top edge at slanted rotations: those took a lower edge's height (these tops' depths
    # spread over 0.024-0.026 of sqrt(area) then; a pixel is about 0.013).
    for state in ("flat", "short_sleeves"):
        for seed in SEEDS:
            lying = sample_lying_garment("short-sleeve-top", rng=seed, state=state)
            outline, up = lying.garment.outline, lying.up
            depths = [neck_depth(*_turned(outline, up, degrees)) for degrees in range(0, 90, 10)]
            assert np.ptp(depths) < 0.02, (state, seed)


def test_a_hems_notch_is_measured_at_the_centre_line_and_a_straight_hem_has_none():
    # A 100 x 120 px body whose hem rises 8 px in a V 12 px wide at the middle (a jacket's
    # front split); its top edge is straight.
    width, height, rise = 100.0, 120.0, 8.0
    outline = np.array(
        [
            (-width / 2, 0.0),
            (width / 2, 0.0),
            (width / 2, height),
            (6.0, height),
            (0.0, height - rise),
            (-6.0, height),
            (-width / 2, height),
        ]
    )
    for degrees in range(0, 360, 30):
        mask, up = _turned(outline, (0.0, -1.0), degrees)
        size = np.sqrt(mask.sum())
        assert abs(hem_notch(mask, up) - rise / size) < 1.5 / size, degrees
        assert abs(hem_notch(mask, -up)) < 1.0 / size, degrees  # the straight top edge


def test_a_long_sleeve_tops_hem_has_no_notch_and_a_split_jackets_has():
    for state in ("flat", "collar", "hood", "drape"):
        for seed in SEEDS:
            lying = sample_lying_garment("long-sleeve-top", rng=seed, state=state)
            assert hem_notch(lying.garment.mask, lying.up) < 0.015, (state, seed)
    # Tuning seed 200043: a hooded jacket whose front panels part 5 cm at the hem.
    lying = sample_lying_garment("long-sleeve-outwear", rng=200_043, state="hood")
    assert hem_notch(lying.garment.mask, lying.up) > 0.04


def test_a_top_bands_width_is_that_of_the_part_standing_highest():
    # A 100 x 120 px body with a band 30 px wide standing 8 px above its top edge (a collar).
    outline = np.array(
        [
            (-50.0, 0.0),
            (-15.0, 0.0),
            (-15.0, -8.0),
            (15.0, -8.0),
            (15.0, 0.0),
            (50.0, 0.0),
            (50.0, 120.0),
            (-50.0, 120.0),
        ]
    )
    for degrees in range(0, 360, 30):
        mask, up = _turned(outline, (0.0, -1.0), degrees)
        size = np.sqrt(mask.sum())
        assert abs(top_band_width(mask, up) - 30.0 / size) < 3.0 / size, degrees
    # Upside down, the highest part is the whole straight hem.
    mask, up = _turned(outline, (0.0, -1.0), 0)
    assert abs(top_band_width(mask, -up) - 100.0 / np.sqrt(mask.sum())) < 0.02


def test_cap_sleeves_spread_past_the_chest_and_a_vest_dresss_straps_do_not():
    # 100 px tall: a body 40 px wide whose top 10 px are 60 px wide (cap sleeves), against one
    # whose top 10 px are 24 px wide (straps).
    for top_width, expected in ((60, 1.5), (24, 0.6)):
        mask = np.zeros((140, 140), bool)
        mask[20:120, 50:90] = True
        mask[20:30, 70 - top_width // 2 : 70 + top_width // 2] = True
        mask[20:30, 50:90] &= np.abs(np.arange(50, 90) - 69.5) < top_width / 2
        # Measured across the pixels' centres: widths one pixel under the columns'.
        assert shoulder_spread(mask, (0.0, -1.0)) == pytest.approx(
            (top_width - 1) / 39, abs=1e-9
        ), expected


def test_bad_masks_are_refused():
    with pytest.raises(MaskError):
        strap_share(np.zeros((10, 10), bool))
    with pytest.raises(MaskError):
        neck_depth(np.zeros((10, 10), bool), (0.0, -1.0))
