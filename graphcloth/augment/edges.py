"""Edge bookkeeping shared by the transforms: lengths, pixel paths and their order."""

from __future__ import annotations

import numpy as np
import torch


def edge_lengths(pos: torch.Tensor, edge_index: torch.Tensor) -> torch.Tensor:
    """Euclidean length (pixels) of every edge, float32 (E,)."""
    source, target = edge_index
    return (pos[source] - pos[target]).to(torch.float32).norm(dim=1)


def undirected_pairs(edge_index: torch.Tensor) -> list[tuple[int, int]]:
    """Undirected edges ``(min, max)`` in the order of their first occurrence in ``edge_index``."""
    seen: dict[tuple[int, int], None] = {}
    for u, v in edge_index.t().tolist():
        seen.setdefault((min(u, v), max(u, v)), None)
    return list(seen)


def straight_path(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Integer pixel path (K, 2) in (x, y) along the straight segment from ``start`` to ``end``."""
    start = np.asarray(start, dtype=np.float64)
    end = np.asarray(end, dtype=np.float64)
    steps = int(np.ceil(np.abs(end - start).max())) + 1
    points = np.rint(np.linspace(start, end, max(steps, 2))).astype(np.int64)
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.any(points[1:] != points[:-1], axis=1)
    return points[keep]


def coalesce_edges(edge_index: torch.Tensor, *values: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """Sort edges by (source, target) and reorder per-edge ``values`` the same way."""
    source, target = edge_index
    order = np.lexsort((target.numpy(), source.numpy()))
    order = torch.from_numpy(order)
    return (edge_index[:, order], *(value[order] for value in values))
