"""Outlines of tops, vests and dresses lying flat, front up.

Frame: metres, +x to the right, +y down, y = 0 at the neck points. The outline is built for
the right half and mirrored, so the canonical shape is left-right symmetric; the garment's
deformation adds asymmetry later.
"""

import numpy as np

from .polygon import Outline, OutlineBuilder, mirror_x, quadratic_bezier

# Ranges (low, high) of the shape parameters, metres unless the name says otherwise. Widths
# are full widths across the garment lying flat.
_SLEEVED_COMMON = {
    "neck_width": (0.15, 0.21),
    "neck_depth": (0.03, 0.09),
    "shoulder_drop": (0.03, 0.06),
}
TOP_PARAMETER_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "short-sleeve-top": {
        "body_width": (0.44, 0.58),
        "body_length": (0.60, 0.76),
        "hem_flare": (0.02, 0.07),
        **_SLEEVED_COMMON,
        "sleeve_length": (0.17, 0.26),
        "sleeve_angle_deg": (18.0, 35.0),
        "cuff_width": (0.13, 0.18),
        "armhole_depth": (0.17, 0.22),
    },
    "long-sleeve-top": {
        "body_width": (0.42, 0.56),
        "body_length": (0.60, 0.74),
        "hem_flare": (0.02, 0.06),
        **_SLEEVED_COMMON,
        "sleeve_length": (0.54, 0.66),
        "sleeve_angle_deg": (52.0, 66.0),
        "cuff_width": (0.085, 0.12),
        "armhole_depth": (0.17, 0.23),
    },
    "long-sleeve-outwear": {
        "body_width": (0.52, 0.66),
        "body_length": (0.70, 0.90),
        "hem_flare": (0.02, 0.10),
        "neck_width": (0.17, 0.23),
        "shoulder_drop": (0.04, 0.07),
        "collar_height": (0.02, 0.05),
        "front_split_depth": (0.0, 0.06),
        "sleeve_length": (0.58, 0.72),
        "sleeve_angle_deg": (44.0, 58.0),
        "cuff_width": (0.11, 0.15),
        "armhole_depth": (0.21, 0.27),
    },
    "vest": {
        "body_width": (0.40, 0.52),
        "body_length": (0.58, 0.72),
        "hem_flare": (0.0, 0.04),
        "neck_width": (0.16, 0.24),
        "neck_depth": (0.10, 0.20),
        "shoulder_drop": (0.01, 0.04),
        "strap_width": (0.045, 0.09),
        "armhole_depth": (0.18, 0.25),
    },
    "short-sleeve-dress": {
        "body_width": (0.40, 0.52),
        "body_length": (0.85, 1.15),
        "waist_width": (0.34, 0.44),
        "waist_height": (0.36, 0.44),
        "hem_width": (0.55, 0.90),
        "hem_curve": (0.0, 0.05),
        **_SLEEVED_COMMON,
        "sleeve_length": (0.14, 0.22),
        "sleeve_angle_deg": (20.0, 35.0),
        "cuff_width": (0.11, 0.16),
        "armhole_depth": (0.16, 0.21),
    },
    "vest-dress": {
        "body_width": (0.38, 0.50),
        "body_length": (0.85, 1.15),
        "waist_width": (0.32, 0.42),
        "waist_height": (0.34, 0.42),
        "hem_width": (0.55, 0.95),
        "hem_curve": (0.0, 0.05),
        "neck_width": (0.16, 0.24),
        "neck_depth": (0.10, 0.20),
        "shoulder_drop": (0.01, 0.04),
        "strap_width": (0.04, 0.08),
        "armhole_depth": (0.17, 0.24),
    },
}

_NECK_POINTS = 7
_CURVE_POINTS = 8


def top_outline(category: str, p: dict[str, float]) -> Outline:
    """Build the outline and keypoints of a top, vest or dress from its parameters.

    Parameters
    ----------
    category : str
        One of the keys of :data:`TOP_PARAMETER_RANGES`.
    p : dict
        Shape parameters (metres, degrees for ``sleeve_angle_deg``).

    Returns
    -------
    Outline
        ``points`` (N, 2) float64 in metres, positive shoelace area with y down; ``keypoints``
        name -> (2,) float64 on the outline.
    """
    right = _right_half(p)
    builder = OutlineBuilder()
    builder.corner(mirror_x(right[0][1]).reshape(2), "neck_left")
    builder.curve(_neck_curve(category, p))
    for kind, value, name in right:
        _add(builder, kind, value, name)
    builder.curve(_hem_curve(p))
    # Left half: the right half mirrored and walked backwards, from the hem to the shoulder.
    for kind, value, name in reversed(right[1:]):
        left_name = name.replace("_right", "_left") if name else None
        _add(builder, kind, mirror_x(value)[::-1], left_name)
    return builder.build(spacing_fraction=0.01)


def _add(builder: OutlineBuilder, kind: str, value: np.ndarray, name: str | None) -> None:
    if kind == "corner":
        builder.corner(value.reshape(2), name)
    else:
        builder.curve(value)


def _right_half(p: dict[str, float]) -> list[tuple[str, np.ndarray, str | None]]:
    """Right half from the neck point to the hem corner as (kind, points, name) items.

    kind is "corner" (one anchor point, shape (1, 2)) or "curve" (interior points (K, 2)).
    """
    items: list[tuple[str, np.ndarray, str | None]] = []

    def corner(xy: np.ndarray, name: str | None = None) -> None:
        items.append(("corner", np.asarray(xy, dtype=np.float64).reshape(1, 2), name))

    def curve(points: np.ndarray) -> None:
        items.append(("curve", np.asarray(points, dtype=np.float64).reshape(-1, 2), None))

    neck = np.array([p["neck_width"] / 2, 0.0])
    corner(neck, "neck_right")
    half_body = p["body_width"] / 2
    armpit = np.array([half_body, p["shoulder_drop"] + p["armhole_depth"]])
    if "sleeve_length" in p:
        shoulder = np.array([half_body * 0.96, p["shoulder_drop"]])
        corner(shoulder, "shoulder_right")
        angle = np.deg2rad(p["sleeve_angle_deg"])
        along = np.array([np.cos(angle), np.sin(angle)])
        across = np.array([-np.sin(angle), np.cos(angle)])
        cuff_top = shoulder + p["sleeve_length"] * along
        cuff_bottom = cuff_top + p["cuff_width"] * across
        corner(cuff_top)
        corner((cuff_top + cuff_bottom) / 2, "sleeve_end_right")
        corner(cuff_bottom)
    else:
        shoulder = neck + [p["strap_width"], p["shoulder_drop"]]
        corner(shoulder, "shoulder_right")
        # The armhole curves inwards, towards the neck, like a tank top's.
        control = np.array([shoulder[0] + 0.01, armpit[1] - 0.015])
        curve(quadratic_bezier(shoulder, control, armpit, _CURVE_POINTS))
    corner(armpit, "armpit_right")
    length = p["body_length"]
    if "waist_width" in p:
        waist = np.array([p["waist_width"] / 2, p["waist_height"]])
        hem = np.array([p["hem_width"] / 2, length])
        curve(quadratic_bezier(armpit, [half_body * 0.97, (armpit[1] + waist[1]) / 2], waist, 3))
        curve(waist)
        # The skirt part bulges slightly outwards below the waist.
        bulge = (waist + hem) / 2 + [0.015, -0.02]
        curve(quadratic_bezier(waist, bulge, hem, _CURVE_POINTS))
    else:
        hem = np.array([half_body + p["hem_flare"] / 2, length])
    corner(hem, "hem_right")
    return items


def _neck_curve(category: str, p: dict[str, float]) -> np.ndarray:
    """Interior points of the neck line, from the left neck point to the right one."""
    half = p["neck_width"] / 2
    left, right = np.array([-half, 0.0]), np.array([half, 0.0])
    if "collar_height" in p:
        # Lying flat, a jacket shows the back of its collar: a band standing above the neck.
        h = p["collar_height"]
        top_left, top_right = np.array([-half + 0.015, -h]), np.array([half - 0.015, -h])
        return np.vstack(
            [
                quadratic_bezier(left, [-half, -h], top_left, 2),
                top_left,
                quadratic_bezier(top_left, [0.0, -h - 0.01], top_right, 5),
                top_right,
                quadratic_bezier(top_right, [half, -h], right, 2),
            ]
        )
    # Round neck: an arc-like Bezier dipping `neck_depth` below the neck points at its middle.
    return quadratic_bezier(left, [0.0, 2 * p["neck_depth"]], right, _NECK_POINTS)


def _hem_curve(p: dict[str, float]) -> np.ndarray:
    """Interior points of the hem from the right corner to the left one."""
    if "hem_width" in p:
        half, length = p["hem_width"] / 2, p["body_length"]
        dip = p["hem_curve"]
        return quadratic_bezier([half, length], [0.0, length + 2 * dip], [-half, length], 9)
    if "front_split_depth" in p:
        # An open jacket's front panels part a little at the hem.
        length = p["body_length"]
        return np.array([[0.02, length], [0.0, length - p["front_split_depth"]], [-0.02, length]])
    return np.empty((0, 2))
