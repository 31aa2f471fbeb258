"""Pile scenes: RGB, depth, per-item visible masks and categories, and their loader."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graphcloth.io import ImageReadError
from robots.checks import ArgumentValueError


@dataclass(frozen=True, eq=False)
class PileScene:
    """One image of a pile of garments on a table.

    Attributes
    ----------
    rgb : (H, W, 3) uint8
    depth : (H, W) float32, metres from the camera
    instances : (H, W) int32
        0 = no item (table, basket), ``i`` in 1..N = item ``i`` is the visible (top) surface.
    categories : tuple of str, length N
        ``categories[i - 1]`` is item ``i``'s category.
    name : str
        Where it came from (file stem or synthetic seed).
    """

    rgb: np.ndarray
    depth: np.ndarray
    instances: np.ndarray
    categories: tuple[str, ...]
    name: str

    def __post_init__(self) -> None:
        shape = self.rgb.shape[:2]
        if self.rgb.ndim != 3 or self.rgb.dtype != np.uint8:
            raise ArgumentValueError(
                f"rgb must be (H, W, 3) uint8, got {self.rgb.dtype} {self.rgb.shape}"
            )
        if self.depth.shape != shape or self.instances.shape != shape:
            raise ArgumentValueError(
                f"depth {self.depth.shape} and instances {self.instances.shape} must match rgb "
                f"{shape}"
            )
        if self.instances.max(initial=0) > len(self.categories):
            raise ArgumentValueError(
                f"instances has label {self.instances.max()} but only {len(self.categories)} "
                "categories"
            )


def load_piles(root: str | Path, *, split: str, limit: int | None = None) -> list[PileScene]:
    """Read the ``split`` scenes of a rendered pile dataset (``graphcloth dataset piles``).

    Reads the files ``DIR/FORMAT.md`` describes: ``manifest.json`` (``entries`` with ``index``,
    ``split``, ``path``) and per scene ``rgb.png`` (8-bit RGB), ``depth.npy`` (float32 metres),
    ``labels.png`` (uint8, 0 = no cloth, k = item k on top) and ``scene.json`` (``items`` in
    label order, each with ``category``).

    Parameters
    ----------
    root : the dataset folder
    split : "train" or "val"
    limit : read at most this many scenes (in index order)

    Raises
    ------
    ValueError
        Not a pile dataset, an unknown split, or a split with no scene.
    """
    import cv2

    from graphcloth.io import read_image

    root = Path(root)
    manifest_path = root / "manifest.json"
    if not manifest_path.is_file():
        raise FileNotFoundError(f"{root} has no manifest.json: not a pile dataset")
    if split not in ("train", "val"):
        raise ArgumentValueError(f"split must be 'train' or 'val', got {split!r}")
    manifest = json.loads(manifest_path.read_text())
    entries = sorted(
        (e for e in manifest.get("entries", []) if e.get("split") == split),
        key=lambda e: e["index"],
    )
    if limit is not None:
        entries = entries[:limit]
    if not entries:
        raise FileNotFoundError(f"{root} has no {split!r} scene")
    scenes = []
    for entry in entries:
        folder = root / entry["path"]
        labels = cv2.imread(str(folder / "labels.png"), cv2.IMREAD_UNCHANGED)
        if labels is None:
            raise ImageReadError(f"could not read {folder / 'labels.png'}")
        description = json.loads((folder / "scene.json").read_text())
        scenes.append(
            PileScene(
                rgb=read_image(folder / "rgb.png"),
                depth=np.load(folder / "depth.npy").astype(np.float32),
                instances=labels.astype(np.int32),
                categories=tuple(item["category"] for item in description["items"]),
                name=f"{root.name}/{entry['index']:06d}",
            )
        )
    return scenes
