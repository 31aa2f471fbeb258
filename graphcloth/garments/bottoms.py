"""Outlines of shorts, trousers and skirts lying flat, front up.

Frame: metres, +x to the right, +y down, y = 0 at the waistband.
"""

import numpy as np

from .polygon import Outline, OutlineBuilder, arc, quadratic_bezier

# Ranges (low, high) of the shape parameters, metres. Widths are full widths lying flat;
# `leg_opening` is the width of one cuff, `hem_gap` the gap between the two inner cuff corners
# and `crotch_width` the width of the rounded notch at the top of the gap between the legs.
BOTTOM_PARAMETER_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "shorts": {
        "waist_width": (0.34, 0.46),
        "hip_width": (0.46, 0.58),
        "rise": (0.24, 0.31),
        "length": (0.34, 0.52),
        "leg_opening": (0.24, 0.32),
        "hem_gap": (0.05, 0.12),
        "crotch_width": (0.025, 0.04),
    },
    "trousers": {
        "waist_width": (0.34, 0.46),
        "hip_width": (0.44, 0.56),
        "rise": (0.24, 0.32),
        "length": (0.92, 1.10),
        "leg_opening": (0.16, 0.24),
        "hem_gap": (0.07, 0.16),
        "crotch_width": (0.03, 0.045),
    },
    "skirt": {
        "waist_width": (0.30, 0.44),
        "hip_width": (0.40, 0.54),
        "length": (0.38, 0.82),
        "hem_width": (0.48, 0.95),
        "hem_curve": (0.0, 0.06),
    },
}

_ARC_POINTS = 6


def bottom_outline(category: str, p: dict[str, float]) -> Outline:
    """Build the outline and keypoints of shorts, trousers or a skirt from its parameters.

    Parameters
    ----------
    category : str
        One of the keys of :data:`BOTTOM_PARAMETER_RANGES`.
    p : dict
        Shape parameters in metres.

    Returns
    -------
    Outline
        ``points`` (N, 2) float64 in metres, positive shoelace area with y down; ``keypoints``
        name -> (2,) float64 on the outline.
    """
    if category == "skirt":
        return _skirt(p)
    return _legged(p)


def _legged(p: dict[str, float]) -> Outline:
    half_waist, half_hip = p["waist_width"] / 2, p["hip_width"] / 2
    hip_y = 0.75 * p["rise"]
    length = p["length"]
    inner = p["hem_gap"] / 2
    outer = inner + p["leg_opening"]
    radius = p["crotch_width"] / 2
    b = OutlineBuilder()
    b.corner([-half_waist, 0.0], "waist_left")
    b.corner([half_waist, 0.0], "waist_right")
    b.curve(quadratic_bezier([half_waist, 0.0], [half_hip, 0.35 * hip_y], [half_hip, hip_y], 4))
    b.corner([half_hip, hip_y])
    b.corner([outer, length], "leg_outer_right")
    b.corner([(outer + inner) / 2, length], "leg_end_right")
    b.corner([inner, length], "leg_inner_right")
    # The gap between the legs ends in a rounded notch whose top is the crotch.
    centre = np.array([0.0, p["rise"] + radius])
    b.corner(centre + [radius, 0.0])
    b.curve(arc(centre, radius, 0.0, -np.pi / 2, _ARC_POINTS // 2))
    b.corner([0.0, p["rise"]], "crotch")
    b.curve(arc(centre, radius, -np.pi / 2, -np.pi, _ARC_POINTS // 2))
    b.corner(centre - [radius, 0.0])
    b.corner([-inner, length], "leg_inner_left")
    b.corner([-(outer + inner) / 2, length], "leg_end_left")
    b.corner([-outer, length], "leg_outer_left")
    b.corner([-half_hip, hip_y])
    b.curve(quadratic_bezier([-half_hip, hip_y], [-half_hip, 0.35 * hip_y], [-half_waist, 0], 4))
    return b.build(spacing_fraction=0.01)


def _skirt(p: dict[str, float]) -> Outline:
    half_waist, half_hip, half_hem = p["waist_width"] / 2, p["hip_width"] / 2, p["hem_width"] / 2
    length = p["length"]
    hip_y = min(0.18, 0.4 * length)
    # Sides: out over the hips, then straight (or flared) down to the hem.
    side = np.vstack(
        [
            quadratic_bezier([half_waist, 0.0], [half_hip, 0.3 * hip_y], [half_hip, hip_y], 4),
            [max(half_hip, 0.5 * (half_hip + half_hem)), 0.5 * (hip_y + length)],
        ]
    )
    b = OutlineBuilder()
    b.corner([-half_waist, 0.0], "waist_left")
    b.corner([half_waist, 0.0], "waist_right")
    b.curve(side)
    b.corner([half_hem, length], "hem_right")
    # Lying flat, a flared skirt's hem is an arc, lowest at the middle.
    b.curve(
        quadratic_bezier(
            [half_hem, length], [0, length + 2 * p["hem_curve"]], [-half_hem, length], 9
        )
    )
    b.corner([-half_hem, length], "hem_left")
    b.curve(side[::-1] * [-1.0, 1.0])
    return b.build(spacing_fraction=0.01)
