"""Edge bookkeeping shared by the transforms: pixel paths, undirected pairs and edge order.

``edge_path`` (skeleton graphs) is a list of (K, 2) int64 pixel paths, one per undirected edge
``(u, v)``, ``u < v``, in (u, v) order; a ``Batch`` holds one such list per graph. Paths are
numpy arrays of different lengths, so the functions here join the paths of all graphs of a
batch into one array, work on it at once and split it back: what remains in Python is one list
operation per edge (building and splitting the joined array), none per graph beyond regrouping
the lists.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch
from torch_geometric.data import Batch, Data


def straight_paths(starts: np.ndarray, ends: np.ndarray) -> list[np.ndarray]:
    """Integer pixel paths along straight segments, all at once.

    Parameters
    ----------
    starts, ends : ndarray, shape (M, 2)
        Segment end points (x, y) in pixels.

    Returns
    -------
    list of M int64 arrays (K_m, 2)
        Each path runs from the rounded start to the rounded end with ``ceil(max |d|) + 1``
        evenly spaced samples (at least 2), rounded to pixels, consecutive repeats removed.
    """
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 2)
    if len(starts) == 0:
        return []
    delta = ends - starts
    steps = np.maximum(np.ceil(np.abs(delta).max(axis=1)).astype(np.int64) + 1, 2)
    segment = np.repeat(np.arange(len(starts)), steps)
    first = np.cumsum(steps) - steps
    index = np.arange(int(steps.sum())) - first[segment]
    fraction = index / (steps[segment] - 1)
    points = np.rint(starts[segment] + fraction[:, None] * delta[segment]).astype(np.int64)
    last = first + steps - 1
    points[last] = np.rint(ends).astype(np.int64)
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.any(points[1:] != points[:-1], axis=1)
    keep[first] = True
    kept_per_segment = np.bincount(segment[keep], minlength=len(starts))
    return np.split(points[keep], np.cumsum(kept_per_segment)[:-1])


def straight_path(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Integer pixel path (K, 2) in (x, y) along the straight segment from ``start`` to ``end``
    (one segment of :func:`straight_paths`)."""
    return straight_paths(np.asarray(start)[None], np.asarray(end)[None])[0]


def paths_per_graph(data: Data) -> list[list[np.ndarray]]:
    """``data.edge_path`` as one list of paths per graph (B lists)."""
    paths = data.edge_path
    return list(paths) if isinstance(data, Batch) else [paths]


def paths_of_graphs(data: Data, per_graph: list[list[np.ndarray]]) -> list:
    """The ``edge_path`` value for ``data`` made of one list of paths per graph."""
    return per_graph if isinstance(data, Batch) else per_graph[0]


def map_edge_paths(
    data: Data,
    which: np.ndarray,
    function: Callable[[np.ndarray, np.ndarray], np.ndarray],
) -> list:
    """New ``edge_path`` of ``data`` with the paths of the graphs ``which`` (B,) mapped.

    ``function(points, graph)`` gets the joined points (P, 2) of those graphs' paths and the
    graph (P,) of every point, and returns the mapped points (P, 2); the other graphs' paths
    are kept (the same arrays).
    """
    per_graph = paths_per_graph(data)
    chosen = np.flatnonzero(which)
    if len(chosen) == 0:
        return data.edge_path
    paths = [path for graph in chosen for path in per_graph[graph]]
    if not paths:
        return data.edge_path
    lengths = np.fromiter((len(path) for path in paths), dtype=np.int64, count=len(paths))
    edges_per_graph = [len(per_graph[graph]) for graph in chosen]
    graph_of_point = np.repeat(np.repeat(chosen, edges_per_graph), lengths)
    mapped = function(np.concatenate(paths), graph_of_point)
    pieces = np.split(mapped, np.cumsum(lengths)[:-1])
    result = list(per_graph)
    start = 0
    for graph, count in zip(chosen.tolist(), edges_per_graph, strict=True):
        result[graph] = pieces[start : start + count]
        start += count
    return paths_of_graphs(data, result)


def undirected_pairs(edge_index: torch.Tensor) -> list[tuple[int, int]]:
    """Undirected edges ``(min, max)`` in the order of their first occurrence in ``edge_index``."""
    seen: dict[tuple[int, int], None] = {}
    for u, v in edge_index.t().tolist():
        seen.setdefault((min(u, v), max(u, v)), None)
    return list(seen)
