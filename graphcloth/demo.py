"""The bundled demo: fold and flatten plans for the example images shipped with the package.

The images are package data (``graphcloth/data/examples/*.jpg``, found through
:mod:`importlib.resources`, so the demo runs from a wheel as from the source tree);
``examples/make_data.py`` regenerates them.

For each garment image it writes the mask, the skeleton and contour graphs (JSON + PNG) and
the fold plan (JSON + PNG); for the flatten pair, the flatten plan; and ``demo.png``, all the
plan pictures side by side.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import cv2
import numpy as np

from graphcloth.draw import draw_graph, draw_plan
from graphcloth.graphs import contour_graph, save_graph
from graphcloth.io import read_image, write_image
from graphcloth.planning import flatten_plan_from_images, fold_plan_from_image

__all__ = ["EXAMPLES", "run_demo"]

#: Folder of the bundled example images (installed packages are unpacked, so a real folder).
EXAMPLES = Path(str(resources.files("graphcloth").joinpath("data", "examples")))
FOLD_EXAMPLES = ("short-sleeve-top", "long-sleeve-top", "trousers")


def _titled(image: np.ndarray, title: str) -> np.ndarray:
    canvas = image.copy()
    cv2.putText(canvas, title, (12, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 255), 2)
    return canvas


def run_demo(out: str | Path, *, examples: str | Path = EXAMPLES) -> list[Path]:
    """Run the demo on the images in ``examples`` and write its files to ``out``.

    Returns the paths written. Raises ``ValueError`` when an example image is missing.
    """
    out, examples = Path(out), Path(examples)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []

    def save(image: np.ndarray, name: str) -> None:
        write_image(image, out / name)
        written.append(out / name)

    pictures = []
    for category in FOLD_EXAMPLES:
        image = read_image(examples / f"{category}.jpg")
        result = fold_plan_from_image(image, category=category)
        save(result.mask, f"{category}-mask.png")
        save_graph(result.skeleton, out / f"{category}-skeleton.json")
        save(draw_graph(image, result.skeleton), f"{category}-skeleton.png")
        contour = contour_graph(result.mask, n_nodes=64, category=category)
        save_graph(contour, out / f"{category}-contour.json")
        save(draw_graph(image, contour), f"{category}-contour.png")
        result.plan.save(out / f"{category}-fold-plan.json")
        picture = draw_plan(image, result.plan, result.skeleton)
        save(picture, f"{category}-fold-plan.png")
        pictures.append(_titled(picture, f"fold {category}: {len(result.plan)} steps"))
        written += [
            out / f"{category}-{name}.json" for name in ("skeleton", "contour", "fold-plan")
        ]

    current = read_image(examples / "flatten-current.jpg")
    target = read_image(examples / "flatten-target.jpg")
    result = flatten_plan_from_images(
        current, target, n_nodes=64, max_steps=4, category="long-sleeve-top"
    )
    result.plan.save(out / "flatten-plan.json")
    written.append(out / "flatten-plan.json")
    grey = (170, 170, 170)
    canvas = draw_graph(
        current, result.target, label_nodes=False, node_colour=grey, edge_colour=grey
    )
    picture = draw_plan(canvas, result.plan, result.current)
    save(picture, "flatten-plan.png")
    pictures.append(_titled(picture, f"flatten: {len(result.plan)} steps (target in grey)"))

    rows = [np.hstack(pictures[:2]), np.hstack(pictures[2:4])]
    save(
        cv2.resize(np.vstack(rows), None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA), "demo.png"
    )
    return written
