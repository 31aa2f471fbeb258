"""The shape cues read the garment's bounding box only: the values a whole-image reading gives
(OpenCV's contours, moments, pixel list, opening, labels and distances over the image)."""

import cv2
import numpy as np

from graphcloth.garments.states import sample_lying_garment
from graphcloth.shape_cues import (
    _STRAP_RADIUS,
    _STRAP_REACH,
    _subdivided,
    shoulder_spread,
    strap_share,
)
from graphcloth.shape_cues import _profile as box_profile


def _masks():
    rng = np.random.default_rng(1)
    for _ in range(150):
        # Overlapping boxes toggled on: holes, islands, straps and pieces at the image's edges.
        mask = np.zeros((60, 80), bool)
        for _ in range(rng.integers(1, 6)):
            y, x = rng.integers(0, 60), rng.integers(0, 80)
            mask[y : y + rng.integers(1, 40), x : x + rng.integers(1, 40)] ^= True
        if mask.any() and not (mask[0].any() and mask[-1].any() and mask[:, 0].any()):
            yield mask
    for category, state in (("skirt", "belt"), ("trousers", "belt"), ("vest", "flat")):
        yield sample_lying_garment(category, rng=5, state=state).garment.mask


def _whole_profile(mask, up):
    """_profile read from the whole image."""
    contours, _ = cv2.findContours(mask.view(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    points = np.concatenate([_subdivided(c[:, 0].astype(np.float64)) for c in contours])
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    frame = points @ np.array([[-uy, ux], [-ux, -uy]]).T
    moments = cv2.moments(mask.view(np.uint8), binaryImage=True)
    area = moments["m00"]
    across = frame[:, 0] - (-uy * moments["m10"] + ux * moments["m01"]) / area
    columns = np.rint(across).astype(np.int64)
    order = np.argsort(columns, kind="stable")
    positions, first = np.unique(columns[order], return_index=True)
    heights = frame[order, 1]
    return (
        positions,
        np.minimum.reduceat(heights, first),
        np.maximum.reduceat(heights, first),
        float(np.ptp(across)),
        float(np.sqrt(area)),
    )


def _whole_strap_share(mask):
    pixels = mask.view(np.uint8)
    area = int(np.count_nonzero(pixels))
    size = float(np.sqrt(area))
    radius = max(1, int(round(_STRAP_RADIUS * size)))
    disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    kept = cv2.morphologyEx(pixels, cv2.MORPH_OPEN, disk)
    cut = pixels & (1 - kept)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(cut, connectivity=8)
    if n <= 1:
        return 0.0
    beyond = cv2.distanceTransform(1 - kept, cv2.DIST_L2, 3)
    reach = np.zeros(n, np.float32)
    np.maximum.at(reach, labels[cut > 0], beyond[cut > 0])
    straps = np.flatnonzero(reach[1:] >= _STRAP_REACH * size) + 1
    return float(stats[straps, cv2.CC_STAT_AREA].max()) / area if len(straps) else 0.0


def _whole_shoulder_spread(mask, up):
    ys, xs = np.nonzero(mask)
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    frame = np.column_stack([xs, ys]).astype(np.float64) @ np.array([[-uy, ux], [-ux, -uy]]).T
    top, height = float(frame[:, 1].min()), float(np.ptp(frame[:, 1]))

    def width(level):
        row = np.abs(frame[:, 1] - (top + level * height)) <= 1.0
        return float(np.ptp(frame[row, 0])) if row.any() else 0.0

    chest = max(width(level) for level in (0.25, 0.3))
    return width(0.06) / chest if chest > 0.0 else 0.0


def test_box_readings_are_the_whole_images():
    straps = 0
    for k, mask in enumerate(_masks()):
        up = (np.sin(0.7 * k), -np.cos(0.7 * k))
        profile = box_profile(mask, up)
        positions, top, bottom, width, size = _whole_profile(mask, up)
        np.testing.assert_array_equal(profile.positions, positions)
        np.testing.assert_array_equal(profile.top, top)
        np.testing.assert_array_equal(profile.bottom, bottom)
        assert (profile.width, profile.size) == (width, size)
        assert shoulder_spread(mask, up) == _whole_shoulder_spread(mask, up)
        share = strap_share(mask)
        assert share == _whole_strap_share(mask), k
        straps += share > 0
    assert straps >= 3
