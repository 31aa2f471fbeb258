"""The Rep-fashion-style synthetic dataset: the 9 categories from the garment generator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from graphcloth.datasets.collection import FORMAT_VERSION, GarmentCollection, build_collection
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.randomness import as_seed
from robots.checks import ArgumentValueError, check_integer

#: Most garments per category a synthetic Rep-fashion may hold (the study's has ~100).
MAX_PER_CATEGORY = 100_000


def rep_fashion_cache_path(
    root: str | Path,
    *,
    per_category: int,
    rng: int,
    test_fraction: float,
    image_size: int,
    contour_nodes: int,
) -> Path:
    """File holding the processed dataset for these parameters (``rng``: the integer seed).

    The name carries the cache format, so a cache written in an older format is left alone
    and made anew rather than read.
    """
    seed = as_seed(rng, name="rep_fashion")
    name = (
        f"rep_fashion_v{FORMAT_VERSION}_n{per_category}_seed{seed}_test{test_fraction:g}"
        f"_px{image_size}_contour{contour_nodes}.pt"
    )
    return Path(root) / "processed" / name


def rep_fashion(
    root: str | Path,
    *,
    per_category: int = 100,
    rng: int = 0,
    test_fraction: float = 0.2,
    image_size: int = 160,
    contour_nodes: int = 64,
    progress: bool = True,
) -> GarmentCollection:
    """Synthetic analogue of Rep-fashion, processed once and cached under ``root/processed``.

    Parameters
    ----------
    root : path
        Dataset folder; the processed file is reused on later calls with the same parameters.
    per_category : int
        Garments per category (>= 2, so that each category has train and test samples).
    rng : int
        Seed of the garments and the train/test split. An integer, not a Generator: it names
        the cached file, so that a later call with the same seed loads the same dataset.
    test_fraction : float in (0, 1)
        Share of each category's garments in the test split (at least one, at most n - 1).
    image_size : int
        Width and height of the square images, pixels (160 as in the study).
    contour_nodes : int
        Nodes of each contour graph.
    progress : bool
        Show progress bars while generating.
    """
    # >= 2: a train and a test sample each; the cap keeps a typo from generating for days
    check_integer(per_category, "per_category", minimum=2, maximum=MAX_PER_CATEGORY)
    if not 0.0 < test_fraction < 1.0:
        raise ArgumentValueError(f"test_fraction must be in (0, 1), got {test_fraction}")
    if image_size < 32:
        raise ArgumentValueError(f"image_size must be >= 32 pixels, got {image_size}")
    path = rep_fashion_cache_path(
        root,
        per_category=per_category,
        rng=rng,
        test_fraction=test_fraction,
        image_size=image_size,
        contour_nodes=contour_nodes,
    )
    if path.exists():
        return GarmentCollection.load(path)
    generator = np.random.default_rng(as_seed(rng, name="rep_fashion"))
    samples, is_test = [], []
    n_test = min(per_category - 1, max(1, int(round(test_fraction * per_category))))
    bar = tqdm(
        total=len(REP_FASHION_CATEGORIES) * per_category,
        desc="generating garments",
        disable=not progress,
    )
    for category in REP_FASHION_CATEGORIES:
        garment_seeds = generator.integers(0, 2**31 - 1, size=per_category)
        test_slots = set(generator.permutation(per_category)[:n_test].tolist())
        for slot, garment_seed in enumerate(garment_seeds):
            garment = sample_garment(
                category, rng=int(garment_seed), image_size=(image_size, image_size)
            )
            samples.append((garment.image, garment.mask, category))
            is_test.append(slot in test_slots)
            bar.update()
    bar.close()
    collection = build_collection(
        samples,
        REP_FASHION_CATEGORIES,
        is_test,
        contour_nodes=contour_nodes,
        progress=progress,
    )
    collection.save(path)
    return collection
