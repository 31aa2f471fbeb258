"""Synthetic garments: parametric outlines, semantic keypoints, masks and RGB renderings.

>>> from graphcloth.garments import sample_garment
>>> garment = sample_garment("trousers", rng=0)
>>> garment.image.shape, sorted(garment.keypoints)[:2]
((160, 160, 3), ['crotch', 'leg_end_left'])
"""

from .categories import CATEGORIES, REP_FASHION_CATEGORIES, check_category
from .garment import Garment, sample_garment
from .render import BACKGROUNDS, TEXTURES, Rendering, render_garment
from .shape import KEYPOINT_NAMES, PARAMETER_RANGES, GarmentShape, sample_shape

__all__ = [
    "BACKGROUNDS",
    "CATEGORIES",
    "KEYPOINT_NAMES",
    "PARAMETER_RANGES",
    "REP_FASHION_CATEGORIES",
    "TEXTURES",
    "Garment",
    "GarmentShape",
    "Rendering",
    "check_category",
    "render_garment",
    "sample_garment",
    "sample_shape",
]
