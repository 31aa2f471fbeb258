"""The fast kernels of the mask path agree with the plain OpenCV computations they replace."""

import cv2
import numpy as np
from scipy import ndimage

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.mask_boundary import _TEXTURE_SHARE, lit_table, replace_boundary
from graphcloth.masks import component_areas, fill_holes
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


def test_component_areas_of_one_region_are_opencvs():
    # One region (two labels with the background) is counted without the labelling's tally.
    for seed in range(5):
        binary = np.zeros((60 + seed, 80), np.uint8)
        cv2.ellipse(binary, (40, 30), (20 + seed, 12), seed * 20, 0, 360, 1, -1)
        for connectivity in (4, 8):
            count, labels, areas = component_areas(binary, connectivity)
            expected = cv2.connectedComponentsWithStats(binary, connectivity=connectivity)
            assert count == expected[0] == 2
            np.testing.assert_array_equal(labels, expected[1])
            np.testing.assert_array_equal(areas, expected[2][:, cv2.CC_STAT_AREA])
            assert areas.dtype == np.int64


def _numpy_replace_boundary(image, region, lit=0.0, texture=_TEXTURE_SHARE):
    """The boundary re-decided by numpy expressions over the whole image: the kernel's
    reference (window sums by box filters with the border replicated; the interior pixel
    nearest each band pixel's colour from the 25 window offsets, the border replicated, the
    first in the kernel's raster order)."""
    r = region.view(np.uint8)
    cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
    inner, outer = cv2.erode(r, cross), 1 - cv2.dilate(r, cross)
    ys, xs = np.nonzero((inner == 0) & (outer == 0))

    def window_sum(values):
        box = cv2.boxFilter(values, -1, (5, 5), normalize=False, borderType=cv2.BORDER_REPLICATE)
        return box[ys, xs].astype(np.float32)  # integer sums: exact in float32

    colours = image.astype(np.float64)
    g_sum, g_count = window_sum(colours * inner[..., None]), window_sum(inner.astype(np.float64))
    t_sum, t_count = window_sum(colours * outer[..., None]), window_sum(outer.astype(np.float64))
    known = (g_count > 0.5) & (t_count > 0.5)
    one = np.float32(1.0)
    p = image[ys[known], xs[known]].astype(np.float32) + one
    g = g_sum[known] / g_count[known][:, None] + one
    t = t_sum[known] / t_count[known][:, None] + one
    # The nearest interior colour: squared RGB distances at each window offset (clamped
    # indices, as the kernel's), the first least in raster order.
    height, width = region.shape
    yk, xk = ys[known], xs[known]
    own = image[yk, xk].astype(np.int64)
    offsets = [(dy, dx) for dy in range(-2, 3) for dx in range(-2, 3)]
    candidates = np.empty((len(offsets), len(yk), 3), np.int64)
    squared = np.empty((len(offsets), len(yk)), np.int64)
    for k, (dy, dx) in enumerate(offsets):
        yy, xx = np.clip(yk + dy, 0, height - 1), np.clip(xk + dx, 0, width - 1)
        candidates[k] = image[yy, xx]
        squared[k] = np.where(inner[yy, xx] == 1, ((candidates[k] - own) ** 2).sum(1), 1 << 40)
    near = candidates[np.argmin(squared, axis=0), np.arange(len(yk))].astype(np.float32) + one
    lit_sum = np.float32(lit + 3.0)
    shadowed = t.sum(1) < lit_sum
    spread, contrast = ((near - g) ** 2).sum(1), ((g - t) ** 2).sum(1)
    textured = shadowed & (spread > np.float32(texture**2) * contrast)
    g = np.where(textured[:, None], near, g)
    gg, tt, gt = (g * g).sum(1), (t * t).sum(1), (g * t).sum(1)
    gp, tp = (g * p).sum(1), (t * p).sum(1)
    det = gg * tt - gt * gt
    a = (tt * gp - gt * tp) / np.maximum(det, 1e-6)
    b = (gg * tp - gt * gp) / np.maximum(det, 1e-6)
    b = np.where(shadowed, b * (t.sum(1) / lit_sum), b)
    total = a + b
    share = np.where(a <= 0, 0.0, np.where(b < 0, 1.0, a / np.where(total > 0, total, 1.0)))
    d = g - t
    along = ((p - t) * d).sum(1) / np.maximum((d * d).sum(1), 1e-6)
    share = np.where(det > 0.05**2 * gg * tt, share, along)
    share = np.where(p.sum(1) < np.float32(SHADOW_DARKEST) * t.sum(1), 1.0, share)
    out = region.copy()
    out[ys[known], xs[known]] = share > 0.5
    return out


def test_replace_boundary_is_the_numpy_fit_on_every_band_pixel():
    rng = np.random.default_rng(3)
    moved_by_lit = 0
    for seed in range(6):
        region = _blobs(seed).astype(bool)
        # Garment and table colours with noise, and random ones: every branch of the fit.
        image = np.where(region[..., None], (70, 110, 160), (215, 210, 200)).astype(np.float64)
        image += rng.normal(0, 8 + 30 * seed, image.shape)
        image = np.clip(image, 0, 255).astype(np.uint8)
        shifted = np.roll(region, seed % 3 - 1, axis=1)
        expected = _numpy_replace_boundary(image, shifted)
        np.testing.assert_array_equal(replace_boundary(image, shifted), expected)
        assert (expected != shifted).any(), "the fit moves some band pixels"
        # With the table as lit brighter than the table here: its share in lit table.
        lit = 1.5 * float(np.median(image[~region].sum(axis=1)))
        expected_lit = _numpy_replace_boundary(image, shifted, lit)
        np.testing.assert_array_equal(replace_boundary(image, shifted, lit), expected_lit)
        moved_by_lit += int((expected_lit != expected).sum())
    assert moved_by_lit > 0, "the lit table's share moves some band pixels"


def test_a_rim_darker_than_any_shadow_of_the_table_stays_garment():
    # A purple garment square with a black stripe along its left edge, on a grey table: the
    # black rim fits as a dim mix nearer the table's grey, but no shadow darkens the table
    # below SHADOW_DARKEST of its brightness.
    image = np.empty((40, 40, 3), np.uint8)
    image[:] = (160, 160, 150)
    image[10:30, 10:30] = (150, 30, 150)
    image[10:30, 10] = (10, 10, 10)
    region = np.zeros((40, 40), bool)
    region[10:30, 10:30] = True
    np.testing.assert_array_equal(replace_boundary(image, region), region)
    # A table pixel in the deepest shadow the model allows, next to the garment, stays table.
    shadowed = image.copy()
    shadowed[10:30, 30] = (np.array([160, 160, 150]) * (SHADOW_DARKEST + 0.02)).astype(np.uint8)
    np.testing.assert_array_equal(replace_boundary(shadowed, region), region)


def test_a_garment_rim_beside_a_cast_shadow_stays_garment():
    # A blue garment square on a grey table whose right side lies in a shadow keeping 55 % of
    # the light; the garment's right column is 60 % garment, 40 % table as lit (the shadow
    # falls beside the garment's pixels, as in graphcloth.garments.photo).
    table = np.array([180.0, 175.0, 165.0])
    garment = np.array([40.0, 60.0, 150.0])
    image = np.empty((40, 40, 3))
    image[:] = table
    image[5:35, 30:35] *= 0.55  # inside the frame, which samples the table as lit
    image[10:30, 10:30] = garment
    image[10:30, 29] = 0.6 * garment + 0.4 * table
    image = image.astype(np.uint8)
    region = np.zeros((40, 40), bool)
    region[10:30, 10:30] = True
    lit = lit_table(image, 4)
    np.testing.assert_array_equal(replace_boundary(image, region, lit), region)
    # Measured against the shadowed table, the rim's table share is too large: lost.
    assert not replace_boundary(image, region)[12:28, 29].any()
    # A table pixel in the shadow beside the garment stays table with the lit table too.
    halo = image.copy()
    halo[10:30, 30] = ((0.3 * garment + 0.7 * table) * 0.55).astype(np.uint8)
    np.testing.assert_array_equal(replace_boundary(halo, region, lit), region)


def test_a_dark_check_at_the_outline_beside_a_cast_shadow_stays_garment(monkeypatch):
    # A checked garment (3-pixel checks, yellow and a dark grey of the table's hue) on a grey
    # table whose right side lies in a shadow keeping 55 % of the light: the dark checks of
    # the right column fitted against the checks' mean come out nearer the shadowed table;
    # fitted against the dark check next to them they are garment. (On the lit sides the
    # mean stays, and the dark checks there are lost either way.)
    import graphcloth.mask_boundary as mask_boundary

    table = np.array([180.0, 175.0, 165.0])
    image = np.empty((40, 40, 3))
    image[:] = table
    image[5:35, 30:35] *= 0.55
    rows, cols = np.mgrid[10:30, 10:30]
    dark = ((rows // 3 + cols // 3) % 2).astype(bool)
    image[10:30, 10:30] = np.where(dark[..., None], (70, 68, 64), (220, 200, 60))
    image = image.astype(np.uint8)
    region = np.zeros((40, 40), bool)
    region[10:30, 10:30] = True
    lit = lit_table(image, 4)
    found = replace_boundary(image, region, lit)
    np.testing.assert_array_equal(found, _numpy_replace_boundary(image, region, lit))
    assert found[10:30, 29].all() and not found[:, 30].any()
    monkeypatch.setattr(mask_boundary, "_TEXTURE_SHARE", 100.0)  # the mean always
    assert (~replace_boundary(image, region, lit)[10:30, 29]).sum() >= 6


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


def test_fill_holes_is_scipys_with_and_without_an_area_limit():
    rng = np.random.default_rng(4)
    for _ in range(200):
        h, w = (int(v) for v in rng.integers(2, 40, 2))
        noise = rng.random((h, w)).astype(np.float32)
        mask = cv2.GaussianBlur(noise, (0, 0), float(rng.uniform(0.5, 3.0))) > 0.5
        np.testing.assert_array_equal(fill_holes(mask), ndimage.binary_fill_holes(mask))
        # Holes (background regions off the border, 4-connected) below 6 px only.
        labels, count = ndimage.label(~np.pad(mask, 1))
        areas = np.bincount(labels.ravel(), minlength=count + 1)
        small = (areas < 6) & (np.arange(count + 1) != labels[0, 0])
        small[0] = False
        expected = mask | small[labels[1:-1, 1:-1]]
        np.testing.assert_array_equal(fill_holes(mask, max_area=6), expected)


def test_frame_tones_take_a_terrace_of_the_table_as_table():
    # Strong JPEG leaves a table's shading as flat terraces: here the left third is 35 %
    # brighter than the rest, a garment square in the middle.
    rgb = np.empty((60, 60, 3), np.float32)
    rgb[:] = (100.0, 90.0, 80.0)
    rgb[:, :20] *= np.float32(1.35)
    rgb[25:35, 30:40] = (200.0, 60.0, 50.0)
    terrace, garment = (slice(None), slice(0, 20)), (slice(25, 35), slice(30, 40))
    one_tone = table_distances(rgb, 2, 0.008)
    tones = table_distances(rgb, 2, 0.008, segments=8)
    for single, several in zip(one_tone, tones, strict=True):
        assert single[terrace].min() > 4.0  # one frame tone: the terrace is garment-like
        assert several[terrace].max() < 1e-3  # the terrace's own tone is in the frame
        np.testing.assert_array_equal(several[garment] > 4.0, True)
        # A pixel's distance is the least over the tones, the whole frame's included.
        assert np.all(several <= single)


def test_lit_table_is_the_percentile_of_the_frames_rgb_sums():
    rng = np.random.default_rng(3)
    for _ in range(60):
        height, width = rng.integers(8, 90, 2)
        border = int(rng.integers(1, min(height, width) // 2 + 1))  # strips may overlap
        low, high = sorted(rng.integers(0, 256, 2))
        image = rng.integers(low, high + 1, (height, width, 3)).astype(np.uint8)
        strips = (image[:border], image[-border:], image[:, :border], image[:, -border:])
        sums = np.concatenate([s.reshape(-1, 3).sum(axis=1, dtype=np.int32) for s in strips])
        assert lit_table(image, border) == 0.9 * float(np.percentile(sums, 5))
