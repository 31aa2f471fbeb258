"""Outlines of socks and underwear (briefs) lying flat.

Frame: metres, +x to the right, +y down, y = 0 at the opening (socks) or waistband (briefs).
"""

import numpy as np

from .polygon import Outline, OutlineBuilder, arc, quadratic_bezier

# Ranges (low, high) of the shape parameters, metres unless the name says otherwise.
# socks: `foot_right` >= 0.5 points the toe to image-right, otherwise to image-left.
SMALL_PARAMETER_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "socks": {
        "leg_width": (0.08, 0.11),
        "leg_length": (0.12, 0.30),
        "foot_length": (0.20, 0.27),
        "foot_height": (0.075, 0.10),
        "heel_radius": (0.025, 0.04),
        "foot_right": (0.0, 1.0),
    },
    "underwear": {
        "waist_width": (0.28, 0.38),
        "height": (0.20, 0.30),
        "side_length": (0.03, 0.09),
        "hip_flare": (0.0, 0.03),
        "gusset_width": (0.06, 0.11),
        "leg_curve": (0.015, 0.05),
    },
}


def small_item_outline(category: str, p: dict[str, float]) -> Outline:
    """Build the outline and keypoints of socks or underwear from its parameters.

    Returns
    -------
    Outline
        ``points`` (N, 2) float64 in metres, positive shoelace area with y down; ``keypoints``
        name -> (2,) float64 on the outline.
    """
    if category == "socks":
        return _sock(p)
    return _briefs(p)


def _sock(p: dict[str, float]) -> Outline:
    """An L shape: the leg down from the opening, the foot out to the toe."""
    w = p["leg_width"]
    bottom = p["leg_length"] + p["foot_height"]
    top = p["leg_length"]
    toe_radius = p["foot_height"] / 2
    tip_x = p["foot_length"] - 0.01
    heel_r = p["heel_radius"]
    # The heel bulges a little behind the back of the leg.
    back = -0.01
    ankle_round = 0.35 * min(w, p["foot_height"])
    b = OutlineBuilder()
    b.corner([0.0, 0.0])
    b.corner([w / 2, 0.0], "opening")
    b.corner([w, 0.0])
    b.curve(quadratic_bezier([w, top - ankle_round], [w, top], [w + ankle_round, top], 3))
    b.corner([tip_x - toe_radius, top])
    b.curve(arc([tip_x - toe_radius, top + toe_radius], toe_radius, -np.pi / 2, 0.0, 3))
    b.corner([tip_x, top + toe_radius], "toe")
    b.curve(arc([tip_x - toe_radius, top + toe_radius], toe_radius, 0.0, np.pi / 2, 3))
    b.corner([tip_x - toe_radius, bottom])
    heel_centre = np.array([back + heel_r, bottom - heel_r])
    b.corner(heel_centre + [0.0, heel_r])
    b.curve(arc(heel_centre, heel_r, np.pi / 2, 0.75 * np.pi, 2))
    b.corner(heel_centre + heel_r * np.array([-np.sqrt(0.5), np.sqrt(0.5)]), "heel")
    b.curve(arc(heel_centre, heel_r, 0.75 * np.pi, np.pi, 2))
    b.corner(heel_centre - [heel_r, 0.0])
    b.curve(quadratic_bezier(heel_centre - [heel_r, 0.0], [0.0, top], [0.0, 0.5 * top], 3))
    built = b.build(spacing_fraction=0.01)
    if p["foot_right"] >= 0.5:
        return built
    # Mirrored sock: negate x and walk the outline backwards to keep the orientation.
    return Outline(
        built.points[::-1] * [-1.0, 1.0], {k: v * [-1.0, 1.0] for k, v in built.keypoints.items()}
    )


def _briefs(p: dict[str, float]) -> Outline:
    """A trapezoid narrowing to the gusset, with concave leg openings on both sides."""
    half_waist = p["waist_width"] / 2
    side = np.array([half_waist + p["hip_flare"], p["side_length"]])
    gusset = np.array([p["gusset_width"] / 2, p["height"]])
    chord = gusset - side
    # Inward normal of the chord (pointing up towards the waist centre).
    inward = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
    if inward[1] > 0:
        inward = -inward
    control = (side + gusset) / 2 + 2 * p["leg_curve"] * inward
    curve = np.vstack([side, quadratic_bezier(side, control, gusset, 9), gusset])
    b = OutlineBuilder()
    b.corner([-half_waist, 0.0], "waist_left")
    b.corner([half_waist, 0.0], "waist_right")
    b.corner(side)
    b.curve(curve[1:5])
    b.corner(curve[5], "leg_opening_right")
    b.curve(curve[6:-1])
    b.corner(gusset)
    b.corner([0.0, p["height"]], "crotch")
    left = curve[::-1] * [-1.0, 1.0]
    b.corner(left[0])
    b.curve(left[1:5])
    b.corner(left[5], "leg_opening_left")
    b.curve(left[6:-1])
    b.corner(left[-1])
    return b.build(spacing_fraction=0.01)
