"""Turn a one-pixel-wide skeleton image into nodes and pixel-path edges.

This is the part of skeleton analysis where tools such as skan and sknw have had their bugs,
so each known failure mode has an explicit rule here:

- *Staircase diagonals*: a diagonal step between two pixels that are also joined through an
  orthogonal neighbour is dropped, so that corners of a thin line do not look like junctions.
- *Junction pixel clusters*: adjacent junction pixels (degree >= 3) form one junction node.
- *Single-edge paths*: two nodes whose pixels touch directly get an edge (with a two-pixel
  path), although no path pixel lies between them.
- *Rings without junctions*: a closed loop of degree-2 pixels gets nodes of its own.
- *Parallel edges and self-loops* (two branches between the same nodes, e.g. around a hole)
  are kept as geometry: an extra node splits them, so that the result is a simple graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PixelGraph", "trace_skeleton"]

_OFFSETS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
_DIAGONALS = [(dr, dc) for dr, dc in _OFFSETS if dr and dc]


@dataclass(frozen=True)
class PixelGraph:
    """Nodes and edges traced from a skeleton image.

    Attributes
    ----------
    positions
        ``(N, 2)`` float64 node positions (x, y) in pixels; a junction sits on its cluster's
        pixel nearest the cluster centroid, so every node lies on the skeleton.
    edges
        ``(u, v, path)`` triples, ``u < v`` never equal, at most one per pair; ``path`` is an
        ``(K, 2)`` int64 array of (x, y) skeleton pixels from node ``u`` to node ``v``.
    """

    positions: np.ndarray
    edges: list[tuple[int, int, np.ndarray]]


def _pixel_neighbours(skeleton: np.ndarray) -> tuple[np.ndarray, list[list[int]]]:
    """Pixel coordinates ``(P, 2)`` as (row, col) and each pixel's neighbours, ascending."""
    padded = np.pad(skeleton, 1)
    rows, cols = np.nonzero(padded)
    index = -np.ones(padded.shape, np.int64)
    index[rows, cols] = np.arange(rows.size)
    around = {(dr, dc): index[rows + dr, cols + dc] for dr, dc in _OFFSETS}
    # A diagonal step is redundant when an orthogonal two-step path joins the same pixels.
    for dr, dc in _DIAGONALS:
        bridged = (around[(dr, 0)] >= 0) | (around[(0, dc)] >= 0)
        around[(dr, dc)] = np.where(bridged, -1, around[(dr, dc)])
    table = np.sort(np.stack([around[offset] for offset in _OFFSETS], axis=1), axis=1)
    # Plain lists: the walks visit pixels one at a time, where numpy scalars are slow.
    neighbours = [[q for q in row if q >= 0] for row in table.tolist()]
    return np.stack([rows - 1, cols - 1], axis=1), neighbours


def _junction_clusters(junction: list[int], neighbours: list[list[int]]) -> list[list[int]]:
    """Groups of junction pixels joined through each other (connected components)."""
    is_junction = set(junction)
    seen: set[int] = set()
    clusters = []
    for seed in junction:
        if seed in seen:
            continue
        seen.add(seed)
        cluster, frontier = [], [seed]
        while frontier:
            pixel = frontier.pop()
            cluster.append(pixel)
            for other in neighbours[pixel]:
                if other in is_junction and other not in seen:
                    seen.add(other)
                    frontier.append(other)
        clusters.append(sorted(cluster))
    return clusters


def trace_skeleton(skeleton: np.ndarray) -> PixelGraph:
    """Trace the nodes and edges of a thin ``bool`` skeleton image of shape ``(H, W)``.

    Nodes are end points (degree 1), isolated pixels (degree 0), junction clusters (degree
    >= 3) and, for closed loops without any of these, three points evenly spaced on the loop.
    """
    coords, neighbours = _pixel_neighbours(np.asarray(skeleton, bool))
    n_pixels = coords.shape[0]
    if n_pixels == 0:
        return PixelGraph(np.zeros((0, 2)), [])
    degree = np.array([len(row) for row in neighbours])

    node_of = -np.ones(n_pixels, np.int64)
    node_pixels: list[np.ndarray] = []
    for members in _junction_clusters(np.flatnonzero(degree >= 3).tolist(), neighbours):
        node_of[members] = len(node_pixels)
        node_pixels.append(np.array(members))
    for p in np.flatnonzero(degree <= 1):
        node_of[p] = len(node_pixels)
        node_pixels.append(np.array([p]))

    edges: list[tuple[int, int, list[int]]] = []
    visited = [False] * n_pixels
    direct_pairs: set[tuple[int, int]] = set()
    node_ids = node_of.tolist()
    for start in np.flatnonzero(node_of >= 0).tolist():
        for first in neighbours[start]:
            if node_ids[first] >= 0:
                a, b = node_ids[start], node_ids[first]
                pair = (min(a, b), max(a, b))
                if a != b and pair not in direct_pairs:
                    direct_pairs.add(pair)
                    edges.append((a, b, [start, first]))
                continue
            if visited[first]:
                continue
            path = [start, first]
            previous, current = start, first
            while node_ids[current] < 0:
                visited[current] = True
                a, b = neighbours[current]
                previous, current = current, (b if a == previous else a)
                path.append(current)
            edges.append((node_ids[start], node_ids[current], path))

    unvisited = (degree == 2) & ~np.array(visited) & (node_of < 0)
    for seed in np.flatnonzero(unvisited).tolist():
        if visited[seed]:
            continue
        loop = [seed]
        visited[seed] = True
        previous, current = seed, neighbours[seed][0]
        while current != seed:
            visited[current] = True
            loop.append(current)
            a, b = neighbours[current]
            previous, current = current, (b if a == previous else a)
        thirds = [loop[0], loop[len(loop) // 3], loop[(2 * len(loop)) // 3]]
        ids = []
        for p in thirds:
            node_of[p] = len(node_pixels)
            node_pixels.append(np.array([p]))
            ids.append(node_of[p])
        cut = [0, len(loop) // 3, (2 * len(loop)) // 3, len(loop)]
        closed = loop + [loop[0]]
        for k in range(3):
            edges.append((ids[k], ids[(k + 1) % 3], closed[cut[k] : cut[k + 1] + 1]))

    xy = coords[:, ::-1].astype(np.float64)
    positions = []
    for members in node_pixels:
        centroid = xy[members].mean(axis=0)
        nearest = members[np.argmin(((xy[members] - centroid) ** 2).sum(axis=1))]
        positions.append(xy[nearest])
    return _simple_graph(np.array(positions), edges, coords[:, ::-1])


def _simple_graph(
    positions: np.ndarray, edges: list[tuple[int, int, list[int]]], pixel_xy: np.ndarray
) -> PixelGraph:
    """Split self-loops and parallel edges with extra nodes so that the graph is simple."""
    positions = [p for p in positions]
    result: list[tuple[int, int, np.ndarray]] = []
    seen: set[tuple[int, int]] = set()

    def add(u: int, v: int, path: np.ndarray) -> None:
        if u > v:
            u, v, path = v, u, path[::-1]
        seen.add((u, v))
        result.append((u, v, path))

    for u, v, pixel_path in edges:
        path = pixel_xy[np.asarray(pixel_path)]
        if u != v and (min(u, v), max(u, v)) not in seen:
            add(u, v, path)
            continue
        # A loop needs two extra nodes, a parallel edge one, to stay a simple graph.
        n_cuts = 2 if u == v else 1
        if len(path) < n_cuts + 2:
            continue  # a loop or parallel edge of one or two pixels carries no geometry
        cuts = [round(k * (len(path) - 1) / (n_cuts + 1)) for k in range(1, n_cuts + 1)]
        ends = [u]
        for c in cuts:
            positions.append(path[c].astype(np.float64))
            ends.append(len(positions) - 1)
        ends.append(v)
        bounds = [0, *cuts, len(path) - 1]
        for k in range(len(ends) - 1):
            add(ends[k], ends[k + 1], path[bounds[k] : bounds[k + 1] + 1])
    return PixelGraph(np.array(positions, np.float64).reshape(-1, 2), result)
