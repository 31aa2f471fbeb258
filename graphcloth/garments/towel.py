"""Towels and other rectangles (napkins, pillow cases): outline and corner keypoints.

Frame: metres, +x to the right, +y down, the long side vertical, so that "up" is the middle
of a short side.
"""

from __future__ import annotations

import numpy as np

from .polygon import OutlineBuilder
from .shape import GarmentShape, as_generator

__all__ = ["TOWEL", "TOWEL_KEYPOINTS", "TOWEL_PARAMETER_RANGES", "sample_towel_shape"]

TOWEL = "towel"
TOWEL_KEYPOINTS = (
    "corner_top_left",
    "corner_top_right",
    "corner_bottom_right",
    "corner_bottom_left",
)
# long_side in metres; aspect = short side / long side (a napkin is about 1, a bath towel 0.5).
TOWEL_PARAMETER_RANGES: dict[str, tuple[float, float]] = {
    "long_side": (0.3, 1.2),
    "aspect": (0.45, 0.95),
}


def sample_towel_shape(*, rng: int | np.random.Generator) -> GarmentShape:
    """Sample a towel, napkin or pillow case lying flat: a rectangle, its corners keypoints.

    Parameters
    ----------
    rng : int or numpy.random.Generator

    Returns
    -------
    GarmentShape
        ``category="towel"``; outline in metres, bounding box centred at the origin, positive
        shoelace area with y down; keypoints :data:`TOWEL_KEYPOINTS`.
    """
    rng = as_generator(rng)
    params = {name: float(rng.uniform(*limits)) for name, limits in TOWEL_PARAMETER_RANGES.items()}
    half_h = 0.5 * params["long_side"]
    half_w = half_h * params["aspect"]
    builder = OutlineBuilder()
    # Positive shoelace area with y down: top-left, top-right, bottom-right, bottom-left.
    corners = {
        "corner_top_left": (-half_w, -half_h),
        "corner_top_right": (half_w, -half_h),
        "corner_bottom_right": (half_w, half_h),
        "corner_bottom_left": (-half_w, half_h),
    }
    for name, xy in corners.items():
        builder.corner(np.array(xy), name)
    built = builder.build(spacing_fraction=0.01)
    keypoints = {n: built.keypoints[n] for n in TOWEL_KEYPOINTS}
    return GarmentShape(TOWEL, built.points, keypoints, params)
