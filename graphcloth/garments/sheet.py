"""Contact sheet of synthetic garments: ``python -m graphcloth.garments.sheet OUT.png``."""

import argparse
from collections.abc import Sequence

import cv2
import numpy as np

from robots.checks import ArgumentValueError

from .categories import CATEGORIES, check_category
from .garment import sample_garment


def contact_sheet(
    categories: Sequence[str] = CATEGORIES,
    *,
    seeds: Sequence[int] = (0, 1, 2, 3),
    image_size: tuple[int, int] = (160, 160),
    keypoints: bool = True,
) -> np.ndarray:
    """Grid of renderings, one row per category and one column per seed.

    Parameters
    ----------
    categories : sequence of str
    seeds : sequence of int
    image_size : (width, height) of each tile, pixels
    keypoints : bool
        Draw the keypoints (red dots) and the outline (thin white line) over each tile.

    Returns
    -------
    (rows * (H + 14), columns * W, 3) uint8 RGB image, each row headed by its category.
    """
    if len(categories) == 0 or len(seeds) == 0:
        raise ArgumentValueError("contact_sheet needs at least one category and one seed")
    rows = []
    for category in categories:
        check_category(category)
        tiles = []
        for seed in seeds:
            garment = sample_garment(category, rng=seed, image_size=image_size)
            tile = garment.image.copy()
            if keypoints:
                points = np.rint(garment.outline).astype(np.int32)
                cv2.polylines(tile, [points], True, (255, 255, 255), 1)
                for xy in garment.keypoints.values():
                    cv2.circle(tile, tuple(int(v) for v in np.rint(xy)), 2, (255, 0, 0), -1)
            tiles.append(tile)
        label = np.full((14, image_size[0] * len(seeds), 3), 255, np.uint8)
        cv2.putText(label, category, (3, 11), cv2.FONT_HERSHEY_PLAIN, 0.9, (0, 0, 0), 1)
        rows.append(np.vstack([label, np.hstack(tiles)]))
    return np.vstack(rows)


def main(argv: Sequence[str] | None = None) -> int:
    """Write a contact sheet PNG of every category."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", help="PNG file to write")
    parser.add_argument("--seeds", type=int, default=4, help="columns (seeds 0..N-1)")
    parser.add_argument("--width", type=int, default=160)
    parser.add_argument("--height", type=int, default=160)
    parser.add_argument("--no-keypoints", action="store_true")
    args = parser.parse_args(argv)
    sheet = contact_sheet(
        seeds=range(args.seeds),
        image_size=(args.width, args.height),
        keypoints=not args.no_keypoints,
    )
    if not cv2.imwrite(args.out, cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write {args.out!r}")
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
