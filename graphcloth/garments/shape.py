"""Canonical garment shapes: category parameters sampled from an ``rng``, outline and keypoints."""

from dataclasses import dataclass

import numpy as np

from ..randomness import as_generator
from .bottoms import BOTTOM_PARAMETER_RANGES, bottom_outline
from .categories import CATEGORIES, check_category
from .small_items import SMALL_PARAMETER_RANGES, small_item_outline
from .tops import TOP_PARAMETER_RANGES, top_outline

# PARAMETER_RANGES[category][name] = (low, high): each parameter is drawn uniformly in it.
PARAMETER_RANGES: dict[str, dict[str, tuple[float, float]]] = {
    category: {**TOP_PARAMETER_RANGES, **BOTTOM_PARAMETER_RANGES, **SMALL_PARAMETER_RANGES}[
        category
    ]
    for category in CATEGORIES
}

# Keypoint names per category (a public contract); "left"/"right" are image-left/right in
# the canonical pose.
_TOP = ("neck_left", "neck_right", "shoulder_left", "shoulder_right")
_SLEEVES = ("sleeve_end_left", "sleeve_end_right")
_BODY = ("armpit_left", "armpit_right", "hem_left", "hem_right")
_LEGS = (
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
KEYPOINT_NAMES: dict[str, tuple[str, ...]] = {
    "short-sleeve-top": _TOP + _SLEEVES + _BODY,
    "long-sleeve-top": _TOP + _SLEEVES + _BODY,
    "long-sleeve-outwear": _TOP + _SLEEVES + _BODY,
    "vest": _TOP + _BODY,
    "shorts": _LEGS,
    "trousers": _LEGS,
    "skirt": ("waist_left", "waist_right", "hem_left", "hem_right"),
    "short-sleeve-dress": _TOP + _SLEEVES + _BODY,
    "vest-dress": _TOP + _BODY,
    "socks": ("opening", "heel", "toe"),
    "underwear": ("waist_left", "waist_right", "crotch", "leg_opening_left", "leg_opening_right"),
}


@dataclass(frozen=True, eq=False)
class GarmentShape:
    """A canonical, un-posed garment lying flat.

    Attributes
    ----------
    category : str
        One of :data:`~graphcloth.garments.CATEGORIES`.
    outline : (N, 2) float64 array
        Simple polygon in metres, bounding box centred at the origin, +x to the right and
        +y down (image convention: neck or waist at small y), no repeated closing point.
        Its shoelace signed area computed on (x, y) as stored is positive: counter-clockwise
        in the (x, y) frame, which looks clockwise on screen because y points down.
    keypoints : dict of str -> (2,) float64 array
        Semantic keypoints in metres (names in :data:`KEYPOINT_NAMES`), each an outline vertex.
    params : dict of str -> float
        The sampled shape parameters (ranges in :data:`PARAMETER_RANGES`).
    """

    category: str
    outline: np.ndarray
    keypoints: dict[str, np.ndarray]
    params: dict[str, float]


def sample_shape(category: str, *, rng: int | np.random.Generator) -> GarmentShape:
    """Sample a canonical garment of `category` lying flat.

    Parameters
    ----------
    category : str
        One of :data:`~graphcloth.garments.CATEGORIES`.
    rng : int or numpy.random.Generator
        The same integer seed gives the same shape, bit for bit; a Generator is advanced.

    Returns
    -------
    GarmentShape
        Outline and keypoints in metres (see :class:`GarmentShape` for the frame).

    Raises
    ------
    ValueError
        If `category` is unknown (the message lists the valid names), or `rng` is a negative
        integer.
    TypeError
        If `rng` is neither an integer nor a Generator.
    """
    check_category(category)
    rng = as_generator(rng, name="sample_shape")
    params = {
        name: float(rng.uniform(low, high))
        for name, (low, high) in PARAMETER_RANGES[category].items()
    }
    if category in TOP_PARAMETER_RANGES:
        built = top_outline(category, params)
    elif category in BOTTOM_PARAMETER_RANGES:
        built = bottom_outline(category, params)
    else:
        built = small_item_outline(category, params)
    outline, keypoints = built.points, built.keypoints
    centre = 0.5 * (outline.min(axis=0) + outline.max(axis=0))
    outline = outline - centre
    keypoints = {name: keypoints[name] - centre for name in KEYPOINT_NAMES[category]}
    return GarmentShape(category=category, outline=outline, keypoints=keypoints, params=params)
