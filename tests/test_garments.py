"""Tests of the synthetic garment generator graphcloth.garments."""

import cv2
import numpy as np
import pytest

from graphcloth.garments import (
    CATEGORIES,
    KEYPOINT_NAMES,
    PARAMETER_RANGES,
    REP_FASHION_CATEGORIES,
    render_garment,
    sample_garment,
    sample_shape,
)
from graphcloth.garments.deform import sample_deformation
from graphcloth.garments.polygon import is_simple
from graphcloth.garments.pose import apply_pose, image_margin
from graphcloth.garments.render import fill_mask
from graphcloth.garments.sheet import contact_sheet, main
from robots.geometry import distance_to_polygon, signed_area

SEEDS = range(12)
SIZES = [(160, 160), (640, 480)]

TOPS = ("neck_left", "neck_right", "shoulder_left", "shoulder_right")
BODY = ("armpit_left", "armpit_right", "hem_left", "hem_right")
SLEEVES = ("sleeve_end_left", "sleeve_end_right")
LEGS = (
    "waist_left",
    "waist_right",
    "crotch",
    "leg_end_left",
    "leg_end_right",
    "leg_outer_left",
    "leg_outer_right",
    "leg_inner_left",
    "leg_inner_right",
)
# The keypoint names of the public contract, written out independently of the package.
EXPECTED_KEYPOINTS = {
    "short-sleeve-top": TOPS + SLEEVES + BODY,
    "long-sleeve-top": TOPS + SLEEVES + BODY,
    "long-sleeve-outwear": TOPS + SLEEVES + BODY,
    "vest": TOPS + BODY,
    "shorts": LEGS,
    "trousers": LEGS,
    "skirt": ("waist_left", "waist_right", "hem_left", "hem_right"),
    "short-sleeve-dress": TOPS + SLEEVES + BODY,
    "vest-dress": TOPS + BODY,
    "socks": ("opening", "heel", "toe"),
    "underwear": ("waist_left", "waist_right", "crotch", "leg_opening_left", "leg_opening_right"),
}


@pytest.fixture(scope="module")
def garments():
    """Garments of every category and seed at 160x160 (shared: sampling is the slow part)."""
    return {(c, s): sample_garment(c, rng=s) for c in CATEGORIES for s in SEEDS}


def test_category_names_and_order():
    assert CATEGORIES == (
        "short-sleeve-top",
        "long-sleeve-top",
        "long-sleeve-outwear",
        "vest",
        "shorts",
        "trousers",
        "skirt",
        "short-sleeve-dress",
        "vest-dress",
        "socks",
        "underwear",
    )
    assert REP_FASHION_CATEGORIES == CATEGORIES[:9]
    assert set(KEYPOINT_NAMES) == set(CATEGORIES) == set(PARAMETER_RANGES)


@pytest.mark.parametrize("category", CATEGORIES)
def test_shape_outline_keypoints_and_params(category):
    for seed in SEEDS:
        shape = sample_shape(category, rng=seed)
        assert shape.category == category
        assert shape.outline.dtype == np.float64 and shape.outline.shape[1] == 2
        assert not np.array_equal(shape.outline[0], shape.outline[-1])
        assert is_simple(shape.outline)
        assert signed_area(shape.outline) > 0
        low, high = shape.outline.min(axis=0), shape.outline.max(axis=0)
        np.testing.assert_allclose(low + high, 0.0, atol=1e-12)
        # Real garments lying flat are between 15 cm and 1.8 m in each direction.
        assert np.all(high - low > 0.15) and np.all(high - low < 1.8)
        assert tuple(shape.keypoints) == EXPECTED_KEYPOINTS[category]
        points = np.stack(list(shape.keypoints.values()))
        assert points.shape == (len(EXPECTED_KEYPOINTS[category]), 2)
        assert distance_to_polygon(points, shape.outline).max() < 1e-9
        # Vertex spacing: at most 1 % of the perimeter (anchors can make pieces shorter).
        edges = np.linalg.norm(np.roll(shape.outline, -1, axis=0) - shape.outline, axis=1)
        assert edges.max() <= 0.0101 * edges.sum()
        assert set(shape.params) == set(PARAMETER_RANGES[category])
        for name, value in shape.params.items():
            lo, hi = PARAMETER_RANGES[category][name]
            assert lo <= value <= hi, (category, name, value)


@pytest.mark.parametrize("category", CATEGORIES)
def test_left_keypoints_are_left_of_right_ones(category):
    for seed in SEEDS:
        kp = sample_shape(category, rng=seed).keypoints
        for name in kp:
            if name.endswith("_left"):
                assert kp[name][0] < kp[name.replace("_left", "_right")][0]


def test_tops_have_neck_above_hem_and_bottoms_waist_above_legs():
    for seed in SEEDS:
        kp = sample_shape("long-sleeve-top", rng=seed).keypoints
        assert kp["neck_left"][1] < kp["armpit_left"][1] < kp["hem_left"][1]
        # Long sleeves reach at least two thirds of the way down to the hem.
        assert kp["sleeve_end_left"][1] - kp["neck_left"][1] > 0.66 * (
            kp["hem_left"][1] - kp["neck_left"][1]
        )
        kp = sample_shape("trousers", rng=seed).keypoints
        assert kp["waist_left"][1] < kp["crotch"][1] < kp["leg_end_left"][1]
        kp = sample_shape("socks", rng=seed).keypoints
        assert kp["opening"][1] < kp["heel"][1]
        assert abs(kp["toe"][0] - kp["opening"][0]) > abs(kp["heel"][0] - kp["opening"][0])


def test_same_seed_gives_identical_garment_and_other_seed_another():
    for category in CATEGORIES:
        a = sample_garment(category, rng=7)
        b = sample_garment(category, rng=7)
        c = sample_garment(category, rng=8)
        assert np.array_equal(a.outline, b.outline)
        assert np.array_equal(a.image, b.image) and np.array_equal(a.mask, b.mask)
        assert np.array_equal(a.pose, b.pose)
        assert all(np.array_equal(a.keypoints[k], b.keypoints[k]) for k in a.keypoints)
        assert not np.array_equal(a.image, c.image)
        assert not np.array_equal(a.shape.outline, c.shape.outline)


def test_generator_seed_is_advanced_and_integer_seed_matches_sample_shape():
    rng = np.random.default_rng(3)
    first = sample_garment("vest", rng=rng)
    second = sample_garment("vest", rng=rng)
    assert not np.array_equal(first.outline, second.outline)
    again = sample_garment("vest", rng=np.random.default_rng(3))
    assert np.array_equal(first.image, again.image)
    shape = sample_shape("skirt", rng=5)
    assert np.array_equal(sample_garment("skirt", rng=5).shape.outline, shape.outline)


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("category", CATEGORIES)
def test_posed_garment_is_simple_inside_and_consistent(category, size):
    seeds = SEEDS if size == (160, 160) else range(3)
    width, height = size
    margin = image_margin(size)
    for seed in seeds:
        g = sample_garment(category, rng=seed, image_size=size)
        assert g.image.shape == (height, width, 3) and g.image.dtype == np.uint8
        assert g.mask.shape == (height, width) and g.mask.dtype == bool
        assert g.image_size == size
        assert is_simple(g.outline) and signed_area(g.outline) > 0
        assert len(g.outline) == len(g.shape.outline)
        # Inside the image with the documented margin (pixel centres at integers).
        assert g.outline.min() >= margin - 1e-9
        assert np.all(g.outline.max(axis=0) <= np.array(size) - 1 - margin + 1e-9)
        rows, cols = np.flatnonzero(g.mask.any(axis=1)), np.flatnonzero(g.mask.any(axis=0))
        assert rows[0] >= margin - 1 and rows[-1] <= height - margin
        assert cols[0] >= margin - 1 and cols[-1] <= width - margin
        # Keypoints lie on the outline (as its vertices) and inside the image.
        points = np.stack([g.keypoints[k] for k in EXPECTED_KEYPOINTS[category]])
        assert distance_to_polygon(points, g.outline).max() < 1.0
        # Filled mask: one 8-connected component and no hole (background 4-connected).
        n_fg, _ = cv2.connectedComponents(g.mask.astype(np.uint8), connectivity=8)
        n_bg, _ = cv2.connectedComponents((~g.mask).astype(np.uint8), connectivity=4)
        assert n_fg == 2 and n_bg == 2
        area = cv2.contourArea(g.outline.astype(np.float32))
        assert abs(g.mask.sum() - area) / area < 0.04
        # The scale is the pose's: the shape's perimeter, deformed, is within 15 %.
        ratio = _perimeter(g.outline) / (g.pixels_per_metre * _perimeter(g.shape.outline))
        assert 0.85 < ratio < 1.15


def _perimeter(polygon):
    return np.linalg.norm(np.roll(polygon, -1, axis=0) - polygon, axis=1).sum()


def test_fill_rotation_and_no_deformation(garments):
    for category in CATEGORIES:
        for fill in (0.5, 0.75, 1.0):
            g = sample_garment(category, rng=2, fill=fill, deform=False, max_rotation_deg=0.0)
            np.testing.assert_allclose(apply_pose(g.shape.outline, g.pose), g.outline)
            assert np.allclose(g.pose[:2, :2], np.eye(2) * g.pixels_per_metre)
            room = np.array(g.image_size) - 1 - 2 * image_margin(g.image_size)
            span = np.ptp(g.outline, axis=0) / room
            assert span.max() == pytest.approx(fill)
    # The default pose rotates by at most 15 degrees, and does rotate.
    angles = [np.degrees(np.arctan2(g.pose[1, 0], g.pose[0, 0])) for (c, s), g in garments.items()]
    assert max(np.abs(angles)) <= 15.0 and np.std(angles) > 3.0


def test_deformation_is_mild_and_bounded():
    rng = np.random.default_rng(0)
    shape = sample_shape("trousers", rng=0)
    for _ in range(20):
        deformation = sample_deformation(1.0, rng=rng)
        assert 0.0 < deformation.max_strain <= 0.12
        moved = deformation(shape.outline)
        shift = np.linalg.norm(moved - shape.outline, axis=1)
        assert 0.0 < shift.max() < 0.06
        assert is_simple(moved)
    with pytest.raises(ValueError, match="max_strain"):
        sample_deformation(1.0, rng=rng, max_strain=1.0)


@pytest.mark.parametrize("category", ["shorts", "trousers"])
def test_legs_are_separated_by_a_visible_gap(category, garments):
    for seed in SEEDS:
        g = garments[(category, seed)]
        kp = g.keypoints
        # Across the legs halfway between the crotch and the cuffs.
        start = 0.5 * (kp["crotch"] + kp["leg_inner_left"])
        stop = 0.5 * (kp["crotch"] + kp["leg_inner_right"])
        assert _background_run(g.mask, start, stop) >= 3, seed


@pytest.mark.parametrize("category", ["short-sleeve-top", "long-sleeve-top", "short-sleeve-dress"])
def test_sleeves_stand_off_the_body_with_an_armpit_notch(category, garments):
    for seed in SEEDS:
        g = garments[(category, seed)]
        for side in ("left", "right"):
            start, stop = g.keypoints[f"hem_{side}"], g.keypoints[f"sleeve_end_{side}"]
            assert _background_run(g.mask, start, stop) >= 3, (seed, side)


def _background_run(mask, start, stop):
    """Longest run of background pixels along the segment start -> stop."""
    t = np.linspace(0.0, 1.0, 400)[:, None]
    xy = np.rint(start + t * (stop - start)).astype(int)
    inside = mask[xy[:, 1], xy[:, 0]]
    _, first = np.unique(xy, axis=0, return_index=True)
    inside = inside[np.sort(first)]
    best = run = 0
    for value in inside:
        run = 0 if value else run + 1
        best = max(best, run)
    return best


def test_rendering_separates_garment_from_background(garments):
    for (category, seed), g in garments.items():
        inner = cv2.erode(g.mask.astype(np.uint8), np.ones((5, 5), np.uint8)).astype(bool)
        ring = cv2.dilate(g.mask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
        ring &= ~cv2.dilate(g.mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
        lab = cv2.cvtColor(g.image, cv2.COLOR_RGB2Lab).astype(float)
        # Nearly every fabric pixel differs from the surrounding table's mean colour.
        delta = np.linalg.norm(lab[inner] - lab[ring].mean(axis=0), axis=1)
        assert np.mean(delta > 6.0) > 0.9, (category, seed)


def test_render_garment_with_given_backgrounds():
    outline = np.array([[20.0, 20.0], [100.0, 25.0], [90.0, 110.0], [30.0, 100.0]])
    rng = np.random.default_rng(0)
    rendering = render_garment(outline, (128, 120), rng=rng, background=(10, 200, 30))
    image, mask = rendering.image, rendering.mask
    assert image.shape == (120, 128, 3) and mask.shape == (120, 128)
    assert np.array_equal(mask, fill_mask(outline, (128, 120)))
    # Far from the garment and its shadow the backdrop keeps its colour (plus faint noise).
    corner = image[-8:, -8:].reshape(-1, 3).astype(float)
    assert np.all(np.abs(np.median(corner, axis=0) - [10, 200, 30]) <= 3)
    backdrop = np.zeros((120, 128, 3), np.uint8)
    backdrop[:, :, 2] = 255
    image = render_garment(
        outline, (128, 120), rng=rng, background=backdrop, texture="checks"
    ).image
    assert np.all(np.abs(np.median(image[:6, -6:].reshape(-1, 3), axis=0) - [0, 0, 255]) <= 3)
    for texture in ("plain", "stripes", "checks", "noise"):
        for background in ("table", "plain"):
            rendering = render_garment(
                outline, (64, 64), rng=rng, texture=texture, background=background
            )
            image, mask = rendering.image, rendering.mask
            assert image.shape == (64, 64, 3) and mask.any()


def test_render_garment_takes_a_seed_or_a_generator():
    outline = np.array([[20.0, 20.0], [100.0, 25.0], [90.0, 110.0], [30.0, 100.0]])
    seeded = render_garment(outline, (128, 120), rng=5)
    generated = render_garment(outline, (128, 120), rng=np.random.default_rng(5))
    assert np.array_equal(seeded.image, generated.image)
    assert np.array_equal(seeded.mask, generated.mask)
    assert not np.array_equal(render_garment(outline, (128, 120), rng=6).image, seeded.image)
    with pytest.raises(TypeError, match="rng must be an int seed or a numpy.random.Generator"):
        render_garment(outline, (128, 120), rng=0.5)


def test_textured_fabric_varies_and_plain_does_not():
    outline = np.array([[10.0, 10.0], [150.0, 10.0], [150.0, 150.0], [10.0, 150.0]])
    inside = (slice(30, 130), slice(30, 130))
    spread = {}
    for texture in ("plain", "stripes"):
        image = render_garment(
            outline,
            (160, 160),
            rng=np.random.default_rng(1),
            texture=texture,
            background=(128, 128, 128),
            close_colour_probability=0.0,
        ).image
        spread[texture] = image[inside].astype(float).std(axis=(0, 1)).max()
    assert spread["stripes"] > 3 * spread["plain"]


def test_bad_inputs_raise_clear_errors():
    with pytest.raises(ValueError, match="unknown garment category 'jacket'.*short-sleeve-top"):
        sample_shape("jacket", rng=0)
    with pytest.raises(ValueError, match="valid categories"):
        sample_garment("T-shirt", rng=0)
    for size in [(0, 160), (160,), "160x160", (160.0, 160), (8, 160), None, (True, 160)]:
        with pytest.raises(ValueError, match="image_size"):
            sample_garment("vest", rng=0, image_size=size)
    for fill in (0.0, -0.5, 1.01, float("nan"), True, "0.5"):
        with pytest.raises(ValueError, match="fill"):
            sample_garment("vest", rng=0, fill=fill)
    with pytest.raises(ValueError, match="max_rotation_deg"):
        sample_garment("vest", rng=0, max_rotation_deg=-1.0)
    with pytest.raises(TypeError, match="rng must be an int seed or a numpy.random.Generator"):
        sample_shape("vest", rng="zero")
    with pytest.raises(ValueError, match="non-negative integer seed"):
        sample_shape("vest", rng=-1)
    with pytest.raises(ValueError, match="background"):
        sample_garment("vest", rng=0, background="grass")
    with pytest.raises(ValueError, match="background colour"):
        sample_garment("vest", rng=0, background=(300, 0, 0))
    with pytest.raises(ValueError, match="background image"):
        sample_garment("vest", rng=0, background=np.zeros((10, 10, 3), np.uint8))
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="outline_px"):
        render_garment(np.zeros((2, 2)), (64, 64), rng=rng)
    with pytest.raises(ValueError, match="non-finite"):
        render_garment(np.array([[0, 0], [10, 0], [np.nan, 5]]), (64, 64), rng=rng)
    with pytest.raises(ValueError, match="unknown texture"):
        render_garment(np.array([[0, 0], [10, 0], [5, 5]]), (64, 64), rng=rng, texture="silk")


def test_contact_sheet_and_its_script(tmp_path):
    sheet = contact_sheet(["socks", "trousers"], seeds=[0, 1, 2], image_size=(64, 48))
    assert sheet.shape == (2 * (48 + 14), 3 * 64, 3) and sheet.dtype == np.uint8
    out = tmp_path / "sheet.png"
    assert main([str(out), "--seeds", "1", "--width", "48", "--height", "48"]) == 0
    written = cv2.imread(str(out))
    assert written.shape == (len(CATEGORIES) * (48 + 14), 48, 3)
    with pytest.raises(ValueError, match="unknown garment category"):
        contact_sheet(["hat"])


@pytest.mark.parametrize("category", CATEGORIES)
def test_many_seeds_stay_simple_with_keypoints_on_the_outline(category):
    for seed in range(100, 160):
        g = sample_garment(category, rng=seed, max_rotation_deg=30.0)
        assert is_simple(g.outline), seed
        assert signed_area(g.outline) > 0
        points = np.stack(list(g.keypoints.values()))
        assert distance_to_polygon(points, g.outline).max() < 1e-6


def test_mask_does_not_depend_on_outline_direction():
    outline = sample_garment("trousers", rng=4).outline
    forward = fill_mask(outline, (160, 160))
    backward = fill_mask(outline[::-1], (160, 160))
    assert np.array_equal(forward, backward)
    area = cv2.contourArea(outline.astype(np.float32))
    assert abs(forward.sum() - area) / area < 0.02


def _lab(rgb):
    """True CIE Lab (L in [0, 100]) of uint8 RGB pixels (..., 3)."""
    return cv2.cvtColor(rgb.astype(np.float32) / 255.0, cv2.COLOR_RGB2Lab)


@pytest.mark.parametrize("seed", range(8))
def test_close_colours_are_close_but_separable(seed):
    outline = np.array([[30.0, 30.0], [130.0, 30.0], [130.0, 130.0], [30.0, 130.0]])
    image = render_garment(
        outline,
        (160, 160),
        rng=np.random.default_rng(seed),
        background=(120, 140, 110),
        texture="plain",
        close_colour_probability=1.0,
    ).image
    fabric = _lab(image[50:110, 50:110]).reshape(-1, 3).mean(axis=0)
    table = _lab(image[:12, :12]).reshape(-1, 3).mean(axis=0)
    assert 8.0 < np.linalg.norm(fabric - table) < 40.0
