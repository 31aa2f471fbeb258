"""A processed garment collection: images, masks, labels, graphs and a fixed train/test split."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch_geometric.data import Data
from tqdm import tqdm

from graphcloth.datasets.storage import pack_graphs, unpack_graphs
from graphcloth.graphs import GraphKind, contour_graph, skeleton_graph, to_pyg
from robots.checks import ArgumentValueError

# 2: edge lengths moved from ``edge_weight`` to ``edge_attr`` (2E, 1), the PyG convention.
FORMAT_VERSION = 2


@dataclass
class GarmentCollection:
    """Garment samples with every representation used by the experiments.

    Attributes
    ----------
    images : Tensor uint8 (S, H, W, 3)
        RGB images.
    masks : Tensor bool (S, H, W)
        Binary garment masks.
    labels : Tensor long (S,)
        Index into ``categories``.
    categories : list of str
        Category names, in label order.
    skeletons, contours : list of Data
        Skeleton and contour graphs (:mod:`graphcloth.graphs.pyg` fields).
    train_index, test_index : Tensor long
        The fixed split.
    """

    images: torch.Tensor
    masks: torch.Tensor
    labels: torch.Tensor
    categories: list[str]
    skeletons: list[Data]
    contours: list[Data]
    train_index: torch.Tensor
    test_index: torch.Tensor

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def masked_images(self) -> torch.Tensor:
        """RGB images (S, H, W, 3) uint8 with the background set to 0."""
        return self.images * self.masks.unsqueeze(-1).to(torch.uint8)

    def graphs(self, kind: str) -> list[Data]:
        """The skeleton or contour graphs."""
        if kind == GraphKind.SKELETON:
            return self.skeletons
        if kind == GraphKind.CONTOUR:
            return self.contours
        raise ArgumentValueError(f"graph kind must be 'skeleton' or 'contour', got {kind!r}")

    def save(self, path: str | Path) -> None:
        """Write the collection as one file of plain tensors (loadable with weights_only)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        payload = {
            "version": FORMAT_VERSION,
            "images": self.images,
            "masks": self.masks,
            "labels": self.labels,
            "categories": list(self.categories),
            "skeletons": pack_graphs(self.skeletons),
            "contours": pack_graphs(self.contours),
            "train_index": self.train_index,
            "test_index": self.test_index,
        }
        partial = path.with_suffix(path.suffix + ".partial")
        torch.save(payload, partial)
        partial.replace(path)

    @classmethod
    def load(cls, path: str | Path) -> GarmentCollection:
        payload = torch.load(Path(path), weights_only=True)
        if payload.get("version") != FORMAT_VERSION:
            raise ArgumentValueError(
                f"{path} has cache format {payload.get('version')}, not {FORMAT_VERSION}"
            )
        return cls(
            images=payload["images"],
            masks=payload["masks"],
            labels=payload["labels"],
            categories=payload["categories"],
            skeletons=unpack_graphs(payload["skeletons"]),
            contours=unpack_graphs(payload["contours"]),
            train_index=payload["train_index"],
            test_index=payload["test_index"],
        )


@dataclass(frozen=True, eq=False)
class GarmentGraphs:
    """The skeleton and contour graphs (PyG ``Data``, :mod:`graphcloth.graphs.pyg` fields) of
    one garment."""

    skeleton: Data
    contour: Data


def garment_graphs(mask: np.ndarray, *, category: str, contour_nodes: int) -> GarmentGraphs:
    """Skeleton and contour graphs (PyG ``Data``) of one garment mask (H, W) bool."""
    skeleton = to_pyg(skeleton_graph(mask, category=category))
    contour = to_pyg(contour_graph(mask, n_nodes=contour_nodes, category=category))
    return GarmentGraphs(skeleton, contour)


def build_collection(
    samples: Sequence[tuple[np.ndarray, np.ndarray, str]],
    categories: Sequence[str],
    is_test: Sequence[bool],
    *,
    contour_nodes: int,
    progress: bool,
) -> GarmentCollection:
    """Collection from ``(image RGB (H, W, 3) uint8, mask (H, W) bool, category)`` samples."""
    if len(samples) == 0:
        raise ArgumentValueError("no garment samples to build a collection from")
    label_of = {name: i for i, name in enumerate(categories)}
    images, masks, labels, skeletons, contours = [], [], [], [], []
    for image, mask, category in tqdm(samples, desc="garment graphs", disable=not progress):
        graphs = garment_graphs(mask, category=category, contour_nodes=contour_nodes)
        images.append(torch.from_numpy(np.ascontiguousarray(image)))
        masks.append(torch.from_numpy(np.ascontiguousarray(mask, dtype=bool)))
        labels.append(label_of[category])
        skeletons.append(graphs.skeleton)
        contours.append(graphs.contour)
    flags = np.asarray(is_test, dtype=bool)
    return GarmentCollection(
        images=torch.stack(images),
        masks=torch.stack(masks),
        labels=torch.tensor(labels, dtype=torch.long),
        categories=list(categories),
        skeletons=skeletons,
        contours=contours,
        train_index=torch.from_numpy(np.flatnonzero(~flags)),
        test_index=torch.from_numpy(np.flatnonzero(flags)),
    )
