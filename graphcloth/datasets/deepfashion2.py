"""DeepFashion2 reader: the Rep-fashion subset (9 categories, frontal, moderate scale, no zoom,
little occlusion), cropped to each garment and brought to 160 x 160 pixels.

Expected layout (the DeepFashion2 release): ``<split>/image/<name>.jpg`` and
``<split>/annos/<name>.json``; each annotation has items ``item1``, ``item2``, ... with
``category_id``, ``segmentation`` (polygons as flat x, y lists), ``scale``, ``occlusion``,
``zoom_in`` and ``viewpoint``.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from tqdm import tqdm

from graphcloth.datasets.collection import GarmentCollection, build_collection
from graphcloth.garments import REP_FASHION_CATEGORIES
from graphcloth.io import ImageReadError
from graphcloth.masks import MaskError
from robots.checks import ArgumentValueError

# DeepFashion2 category ids of the 9 kept categories; 3 (short sleeve outwear), 6 (sling),
# 11 (long sleeve dress) and 13 (sling dress) are removed.
CATEGORY_OF_ID = {
    1: "short-sleeve-top",
    2: "long-sleeve-top",
    4: "long-sleeve-outwear",
    5: "vest",
    7: "shorts",
    8: "trousers",
    9: "skirt",
    10: "short-sleeve-dress",
    12: "vest-dress",
}
# DeepFashion2 codes: scale 2 = moderate, occlusion 1 = slight or none, zoom_in 1 = no,
# viewpoint 2 = frontal.
SUBSET_RULE = {"scale": 2, "occlusion": 1, "zoom_in": 1, "viewpoint": 2}


@dataclass(frozen=True)
class DeepFashion2Item:
    """One annotated garment: its image file, category and segmentation polygons (pixels)."""

    image_path: Path
    category: str
    polygons: tuple[np.ndarray, ...]


def keeps_item(item: dict) -> bool:
    """Whether an annotation item belongs to the Rep-fashion subset.

    Raises
    ------
    ValueError
        If the item lacks one of the fields of the rule or ``category_id``.
    """
    missing = [key for key in (*SUBSET_RULE, "category_id") if key not in item]
    if missing:
        raise ArgumentValueError(f"annotation item lacks {', '.join(missing)}")
    if int(item["category_id"]) not in CATEGORY_OF_ID:
        return False
    return all(int(item[key]) == value for key, value in SUBSET_RULE.items())


def _polygons(item: dict, source: Path) -> tuple[np.ndarray, ...]:
    polygons = []
    for flat in item.get("segmentation") or []:
        points = np.asarray(flat, np.float64)
        if points.size < 6 or points.size % 2:
            raise ArgumentValueError(f"{source}: a segmentation polygon needs >= 3 (x, y) points")
        polygons.append(points.reshape(-1, 2))
    if not polygons:
        raise ArgumentValueError(f"{source}: item has no segmentation polygon")
    return tuple(polygons)


def subset_items(split_dir: str | Path) -> Iterator[DeepFashion2Item]:
    """The Rep-fashion items of a DeepFashion2 split folder, in file-name order."""
    split_dir = Path(split_dir)
    annos = split_dir / "annos"
    if not annos.is_dir():
        raise FileNotFoundError(f"{split_dir} has no 'annos' folder (not a DeepFashion2 split)")
    for anno_path in sorted(annos.glob("*.json")):
        document = json.loads(anno_path.read_text())
        image_path = split_dir / "image" / f"{anno_path.stem}.jpg"
        items = [key for key in document if key.startswith("item")]
        for key in sorted(items, key=lambda k: int(k[4:])):
            item = document[key]
            if keeps_item(item):
                yield DeepFashion2Item(
                    image_path=image_path,
                    category=CATEGORY_OF_ID[int(item["category_id"])],
                    polygons=_polygons(item, anno_path),
                )


@dataclass(frozen=True, eq=False)
class GarmentImage:
    """One garment's RGB image (H, W, 3) uint8 and its mask (H, W) bool."""

    image: np.ndarray
    mask: np.ndarray


def crop_to_square(
    image: np.ndarray, mask: np.ndarray, *, size: int, margin: float = 0.05
) -> GarmentImage:
    """Crop to the mask's bounding box, downsample to fit ``size`` (aspect kept) and pad with 0.

    ``margin`` is the padding share kept around the garment on its longer side. The result is
    ``size`` x ``size`` pixels.
    """
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        raise MaskError("garment mask is empty")
    top, bottom, left, right = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    crop_image, crop_mask = image[top:bottom, left:right], mask[top:bottom, left:right]
    inner = size * (1.0 - 2 * margin)
    scale = inner / max(crop_image.shape[:2])
    width = max(1, int(round(crop_image.shape[1] * scale)))
    height = max(1, int(round(crop_image.shape[0] * scale)))
    interpolation = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
    small_image = cv2.resize(crop_image, (width, height), interpolation=interpolation)
    small_mask = cv2.resize(crop_mask.astype(np.uint8), (width, height), cv2.INTER_NEAREST) > 0
    out_image = np.zeros((size, size, 3), np.uint8)
    out_mask = np.zeros((size, size), bool)
    y0, x0 = (size - height) // 2, (size - width) // 2
    out_image[y0 : y0 + height, x0 : x0 + width] = small_image
    out_mask[y0 : y0 + height, x0 : x0 + width] = small_mask
    return GarmentImage(out_image, out_mask)


def load_item(item: DeepFashion2Item, *, size: int) -> GarmentImage:
    """RGB image (size, size, 3) uint8 and mask (size, size) bool of one item."""
    bgr = cv2.imread(str(item.image_path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ImageReadError(f"cannot read image {item.image_path}")
    image = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    mask = np.zeros(image.shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.rint(p).astype(np.int32) for p in item.polygons], 1)
    return crop_to_square(image, mask.astype(bool), size=size)


def deepfashion2_rep_fashion(
    train_dir: str | Path,
    test_dir: str | Path,
    *,
    cache: str | Path | None = None,
    image_size: int = 160,
    contour_nodes: int = 64,
    progress: bool = True,
) -> GarmentCollection:
    """The Rep-fashion subset of DeepFashion2 as a :class:`GarmentCollection`.

    ``train_dir`` and ``test_dir`` are DeepFashion2 split folders (e.g. ``train`` and
    ``validation``); their items make the train and test splits. With ``cache``, the processed
    collection is written there once and loaded on later calls.
    """
    if cache is not None and Path(cache).exists():
        return GarmentCollection.load(cache)
    samples, is_test = [], []
    for split_dir, test in ((train_dir, False), (test_dir, True)):
        items = list(subset_items(split_dir))
        for item in tqdm(items, desc=f"DeepFashion2 {Path(split_dir).name}", disable=not progress):
            loaded = load_item(item, size=image_size)
            samples.append((loaded.image, loaded.mask, item.category))
            is_test.append(test)
    if not samples:
        raise ArgumentValueError("no DeepFashion2 item matches the Rep-fashion subset rule")
    collection = build_collection(
        samples, REP_FASHION_CATEGORIES, is_test, contour_nodes=contour_nodes, progress=progress
    )
    if cache is not None:
        collection.save(cache)
    return collection
