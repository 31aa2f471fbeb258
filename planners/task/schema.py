"""The garment graph schema: what every skeleton and contour graph carries.

The task planners read these graphs and :mod:`graphcloth.graphs` builds them; both import the
names from here, the lower layer, so that a builder and a planner cannot disagree on a key or
a kind. Plain Python only (no numpy, networkx or torch), so importing it costs nothing.

Node attributes: ``pos`` (:data:`POS`) -- (x, y) in pixels; ``kind`` (:data:`KIND`) -- a
:class:`NodeKind` value.
Edge attributes: ``length`` (:data:`LENGTH`) -- pixels; skeleton edges also carry ``path``
(:data:`PATH`), the (x, y) pixels of the branch from the lower node id to the higher one.
Graph attributes: ``kind`` (:data:`KIND`, a :class:`GraphKind` value), ``image_size``
(:data:`IMAGE_SIZE`, (W, H) pixels) and ``category`` (:data:`CATEGORY`, a garment category
name or ``None``).
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["CATEGORY", "IMAGE_SIZE", "KIND", "LENGTH", "PATH", "POS", "GraphKind", "NodeKind"]

#: Node attribute: (x, y) position in pixels.
POS = "pos"
#: Node attribute (a :class:`NodeKind` value) and graph attribute (a :class:`GraphKind` value).
KIND = "kind"
#: Edge attribute: length in pixels.
LENGTH = "length"
#: Skeleton edge attribute: (x, y) pixels of the branch, from the lower node id to the higher.
PATH = "path"
#: Graph attribute: (width, height) in pixels of the image the graph came from.
IMAGE_SIZE = "image_size"
#: Graph attribute: garment category name, or ``None`` when unknown.
CATEGORY = "category"


class NodeKind(StrEnum):
    """Kinds of graph node. Their integer codes (order here) are used in PyG tensors."""

    LEAF = "leaf"
    JUNCTION = "junction"
    INNER = "inner"
    CONTOUR = "contour"

    @property
    def code(self) -> int:
        """Integer code of the kind (its position in this enumeration)."""
        return list(NodeKind).index(self)


class GraphKind(StrEnum):
    """Kinds of garment graph: a skeleton (folding) or a contour ring (flattening)."""

    SKELETON = "skeleton"
    CONTOUR = "contour"
