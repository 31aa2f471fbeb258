"""A 2-D stand-in for rendered piles: garments composited over each other on a table.

Each garment is sampled with :func:`graphcloth.garments.sample_garment` and rendered *onto the
image so far* (its fabric, seam and shadow over the garments below it), bottom item first, so
the visible instance masks follow the painter's order exactly. Depth is a flat table at
``camera_height`` metres from the camera minus ``layer_thickness`` per layer below each visible
pixel's top item. The fabrics' colours and textures are drawn per item by the renderer, a
share of them close to the table's colour, as in the simulated piles.

This is not a physical pile (no folds over itself, no crumpling): it keeps the segmentation
code testable without MuJoCo. Experiments use rendered piles where they exist
(:func:`graphcloth.segment.data.load_piles`).
"""

from __future__ import annotations

import numpy as np

from graphcloth.garments import sample_garment
from graphcloth.randomness import as_generator
from robots.checks import ArgumentValueError, as_seed

from .data import PileScene

PILE_ITEMS: tuple[str, ...] = (
    "underwear",  # stands in for the towel: a compact flat item
    "short-sleeve-top",
    "long-sleeve-top",
    "vest",
    "shorts",
    "shorts",
    "skirt",
)


def synthetic_pile(
    *,
    rng: int | np.random.Generator,
    image_size: tuple[int, int] = (320, 240),
    items: tuple[str, ...] = PILE_ITEMS,
    spread: float = 0.8,
    fill: tuple[float, float] = (0.5, 0.8),
    camera_height: float = 1.0,
    layer_thickness: float = 0.01,
) -> PileScene:
    """Sample one stand-in pile image.

    Parameters
    ----------
    rng : int or numpy.random.Generator
    image_size : (width, height), pixels
    items : categories, bottom first
    spread : float in (0, 1]
        Garments are placed inside the central ``spread`` share of the image (smaller: more
        overlap).
    fill : (low, high)
        Range of each garment's size as a share of the placement window.
    camera_height : float, metres from the camera to the table
    layer_thickness : float, metres per garment layer

    Returns
    -------
    PileScene
    """
    if not items:
        raise ArgumentValueError("items must name at least one garment category")
    if not 0.0 < spread <= 1.0:
        raise ArgumentValueError(f"spread must be in (0, 1], got {spread}")
    generator = as_generator(rng, name="rng")
    width, height = image_size
    window = (max(int(spread * width), 16), max(int(spread * height), 16))
    x0, y0 = (width - window[0]) // 2, (height - window[1]) // 2
    offset = generator.integers(-x0, x0 + 1), generator.integers(-y0, y0 + 1)
    scene = _bare_table(image_size, generator)
    instances = np.zeros((height, width), dtype=np.int32)
    layers = np.zeros((height, width), dtype=np.int32)
    box = (
        slice(y0 + offset[1], y0 + offset[1] + window[1]),
        slice(x0 + offset[0], x0 + offset[0] + window[0]),
    )
    for index, category in enumerate(items, start=1):
        garment = sample_garment(
            category,
            rng=generator,
            image_size=window,
            fill=float(generator.uniform(*fill)),
            background=np.ascontiguousarray(scene[box]),
            max_rotation_deg=180.0,
        )
        scene[box] = garment.image
        instances[box][garment.mask] = index
        layers[box] += garment.mask
    depth = (camera_height - layer_thickness * layers).astype(np.float32)
    return PileScene(
        rgb=scene,
        depth=depth,
        instances=instances,
        categories=tuple(items),
        name=f"synthetic-{rng}" if isinstance(rng, int) else "synthetic",
    )


def _bare_table(image_size: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    from graphcloth.garments.render import _table

    width, height = image_size
    return np.clip(_table((height, width), rng), 0, 255).astype(np.uint8)


def synthetic_split(
    train_scenes: int, val_scenes: int, *, rng: int = 0, **options
) -> tuple[list[PileScene], list[PileScene]]:
    """Training and validation stand-in piles from disjoint seed ranges.

    Training scene ``i`` has seed ``rng * 10_000_000 + i``; validation scene ``i`` seed
    ``rng * 10_000_000 + 5_000_000 + i``, so that no validation scene is a training scene.
    ``options`` go to :func:`synthetic_pile`.
    """
    if train_scenes < 1 or val_scenes < 1:
        raise ArgumentValueError(f"need >= 1 scene per split, got {train_scenes} and {val_scenes}")
    base = as_seed(rng, name="synthetic_split") * 10_000_000
    train = [synthetic_pile(rng=base + i, **options) for i in range(train_scenes)]
    val = [synthetic_pile(rng=base + 5_000_000 + i, **options) for i in range(val_scenes)]
    return train, val
