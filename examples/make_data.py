"""Write the bundled example images, ``graphcloth/data/examples/*.jpg`` (run once; the files
are committed and shipped as package data for ``graphcloth demo``).

Three garments for fold plans, and a flatten pair: a long sleeve top lying flat (the target)
and the same top with a sleeve and the hem dragged out of place (the current state).
"""

from pathlib import Path

import numpy as np

from graphcloth.garments import render_garment, sample_garment
from graphcloth.io import write_image

OUT = Path(__file__).resolve().parent.parent / "graphcloth" / "data" / "examples"
SIZE = (640, 480)


def dragged(
    outline: np.ndarray, anchor: np.ndarray, offset: np.ndarray, radius: float
) -> np.ndarray:
    """Move outline points near ``anchor`` by ``offset``, fading out over ``radius`` pixels."""
    weight = np.clip(1.0 - np.linalg.norm(outline - anchor, axis=1) / radius, 0.0, 1.0)
    return outline + weight[:, None] ** 2 * offset


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for category, seed in (("short-sleeve-top", 3), ("long-sleeve-top", 1), ("trousers", 2)):
        garment = sample_garment(category, rng=seed, image_size=SIZE, fill=0.6)
        write_image(garment.image, OUT / f"{category}.jpg")
    flat = sample_garment("long-sleeve-top", rng=11, image_size=SIZE, fill=0.55)
    target = render_garment(
        flat.outline, SIZE, rng=np.random.default_rng(11), background="table"
    ).image
    write_image(target, OUT / "flatten-target.jpg")
    outline = dragged(flat.outline, flat.keypoints["sleeve_end_left"], np.array([50.0, -60.0]), 90)
    outline = dragged(outline, flat.keypoints["hem_right"], np.array([-40.0, -35.0]), 70)
    image = render_garment(outline, SIZE, rng=np.random.default_rng(11), background="table").image
    write_image(image, OUT / "flatten-current.jpg")


if __name__ == "__main__":
    main()
