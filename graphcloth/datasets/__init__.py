"""Garment datasets: the synthetic Rep-fashion analogue and a DeepFashion2 reader.

Both give a :class:`GarmentCollection` (RGB images, masks, labels, skeleton and contour graphs
and a fixed train/test split), processed once and cached as plain tensors.
"""

from graphcloth.datasets.collection import (
    GarmentCollection,
    GarmentGraphs,
    build_collection,
    garment_graphs,
)
from graphcloth.datasets.deepfashion2 import (
    CATEGORY_OF_ID,
    SUBSET_RULE,
    GarmentImage,
    crop_to_square,
    deepfashion2_rep_fashion,
    keeps_item,
    subset_items,
)
from graphcloth.datasets.synthetic_rep_fashion import rep_fashion, rep_fashion_cache_path

__all__ = [
    "CATEGORY_OF_ID",
    "SUBSET_RULE",
    "GarmentCollection",
    "GarmentGraphs",
    "GarmentImage",
    "build_collection",
    "crop_to_square",
    "deepfashion2_rep_fashion",
    "garment_graphs",
    "keeps_item",
    "rep_fashion",
    "rep_fashion_cache_path",
    "subset_items",
]
