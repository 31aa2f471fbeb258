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
from numba import njit

from graphcloth.masks import framed

__all__ = ["PixelGraph", "trace_skeleton"]

# The 8 neighbour offsets (row, col), in the order their pixel indices are collected.
_OFFSETS = np.array([(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)])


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


def trace_skeleton(skeleton: np.ndarray) -> PixelGraph:
    """Trace the nodes and edges of a thin ``bool`` skeleton image of shape ``(H, W)``.

    Nodes are end points (degree 1), isolated pixels (degree 0), junction clusters (degree
    >= 3) and, for closed loops without any of these, three points evenly spaced on the loop.
    """
    padded = framed(np.asarray(skeleton, bool), 0)
    coords, positions, ends, path_pixels, path_starts = _trace(padded, _OFFSETS)
    if coords.shape[0] == 0:
        return PixelGraph(np.zeros((0, 2)), [])
    edges = [
        (int(u), int(v), path_pixels[path_starts[k] : path_starts[k + 1]])
        for k, (u, v) in enumerate(ends.tolist())
    ]
    return _simple_graph(positions, edges, coords[:, ::-1])


@njit(cache=True)
def _trace(padded: np.ndarray, offsets: np.ndarray):
    """The tracing of :func:`trace_skeleton` on a skeleton with a one-pixel empty frame
    (``uint8`` (H + 2, W + 2)): the pixels' (row, col) in the unpadded image ``(P, 2)``, in
    raster order; the node positions ``(N, 2)`` (x, y); the edges' node pairs ``(E, 2)`` and
    their pixel paths, concatenated (pixel indices) with their start offsets ``(E + 1,)``.

    Each pixel's neighbours are its 8 neighbours less the diagonal ones that an orthogonal
    neighbour of both bridges (staircases), in ascending pixel order. Junction pixels
    (degree >= 3) joined through each other form one node, numbered first (by their first
    pixel), then end points and isolated pixels; node pixels that touch get a two-pixel
    edge; every other edge is a walk from a node pixel along degree-2 pixels; loops of
    degree-2 pixels left over get three nodes."""
    height, width = padded.shape
    index = np.full((height, width), -1, np.int64)
    n = 0
    for r in range(height):
        for c in range(width):
            if padded[r, c]:
                index[r, c] = n
                n += 1
    rows = np.empty(n, np.int64)
    cols = np.empty(n, np.int64)
    for r in range(height):
        for c in range(width):
            if index[r, c] >= 0:
                rows[index[r, c]] = r
                cols[index[r, c]] = c
    neighbours = np.full((n, 8), -1, np.int64)
    degree = np.zeros(n, np.int64)
    for p in range(n):
        r, c = rows[p], cols[p]
        k = 0
        for o in range(8):
            dr, dc = offsets[o, 0], offsets[o, 1]
            q = index[r + dr, c + dc]
            if q < 0:
                continue
            if dr != 0 and dc != 0 and (index[r + dr, c] >= 0 or index[r, c + dc] >= 0):
                continue  # a staircase step: an orthogonal two-step path joins the pixels
            neighbours[p, k] = q
            k += 1
        # Ascending pixel order: the offsets run in raster order, as the indices do, so the
        # insertion sort (in place: np.sort would allocate for every pixel) moves nothing.
        for i in range(1, k):
            value, j = neighbours[p, i], i - 1
            while j >= 0 and neighbours[p, j] > value:
                neighbours[p, j + 1] = neighbours[p, j]
                j -= 1
            neighbours[p, j + 1] = value
        degree[p] = k

    node_of = np.full(n, -1, np.int64)
    members = [0]
    member_starts = [0]
    members.pop()
    seen = np.zeros(n, np.bool_)
    for seed in range(n):
        if degree[seed] < 3 or seen[seed]:
            continue
        seen[seed] = True
        frontier = [seed]
        cluster = []
        while frontier:
            pixel = frontier.pop()
            cluster.append(pixel)
            for j in range(degree[pixel]):
                other = neighbours[pixel, j]
                if degree[other] >= 3 and not seen[other]:
                    seen[other] = True
                    frontier.append(other)
        cluster.sort()
        for pixel in cluster:
            node_of[pixel] = len(member_starts) - 1
            members.append(pixel)
        member_starts.append(len(members))
    for p in range(n):
        if degree[p] <= 1:
            node_of[p] = len(member_starts) - 1
            members.append(p)
            member_starts.append(len(members))

    ends = [(0, 0)]
    ends.pop()
    path = [0]
    path.pop()
    path_starts = [0]
    visited = np.zeros(n, np.bool_)
    direct = {-1}
    n_nodes = len(member_starts) - 1
    for start in range(n):
        if node_of[start] < 0:
            continue
        for j in range(degree[start]):
            first = neighbours[start, j]
            if node_of[first] >= 0:
                a, b = node_of[start], node_of[first]
                key = min(a, b) * n_nodes + max(a, b)
                if a != b and key not in direct:
                    direct.add(key)
                    ends.append((a, b))
                    path.append(start)
                    path.append(first)
                    path_starts.append(len(path))
                continue
            if visited[first]:
                continue
            path.append(start)
            path.append(first)
            previous, current = start, first
            while node_of[current] < 0:
                visited[current] = True
                a, b = neighbours[current, 0], neighbours[current, 1]
                previous, current = current, (b if a == previous else a)
                path.append(current)
            ends.append((node_of[start], node_of[current]))
            path_starts.append(len(path))

    for seed in range(n):
        if degree[seed] != 2 or visited[seed] or node_of[seed] >= 0:
            continue
        loop = [seed]
        visited[seed] = True
        previous, current = seed, neighbours[seed, 0]
        while current != seed:
            visited[current] = True
            loop.append(current)
            a, b = neighbours[current, 0], neighbours[current, 1]
            previous, current = current, (b if a == previous else a)
        size = len(loop)
        cut = (0, size // 3, (2 * size) // 3, size)
        ids = []
        for k in range(3):
            node_of[loop[cut[k]]] = len(member_starts) - 1
            ids.append(len(member_starts) - 1)
            members.append(loop[cut[k]])
            member_starts.append(len(members))
        loop.append(loop[0])
        for k in range(3):
            ends.append((ids[k], ids[(k + 1) % 3]))
            for i in range(cut[k], cut[k + 1] + 1):
                path.append(loop[i])
            path_starts.append(len(path))

    # Each node at its pixel nearest its pixels' centroid (the first such pixel).
    n_nodes = len(member_starts) - 1
    positions = np.empty((n_nodes, 2), np.float64)
    for node in range(n_nodes):
        lo, hi = member_starts[node], member_starts[node + 1]
        cx, cy = 0.0, 0.0
        for i in range(lo, hi):
            cx += float(cols[members[i]] - 1)
            cy += float(rows[members[i]] - 1)
        cx /= hi - lo
        cy /= hi - lo
        best, best_distance = members[lo], np.inf
        for i in range(lo, hi):
            dx = float(cols[members[i]] - 1) - cx
            dy = float(rows[members[i]] - 1) - cy
            distance = dx * dx + dy * dy
            if distance < best_distance:
                best, best_distance = members[i], distance
        positions[node, 0] = float(cols[best] - 1)
        positions[node, 1] = float(rows[best] - 1)
    coords = np.empty((n, 2), np.int64)
    coords[:, 0] = rows - 1
    coords[:, 1] = cols - 1
    end_pairs = np.empty((len(ends), 2), np.int64)
    for k in range(len(ends)):
        end_pairs[k, 0], end_pairs[k, 1] = ends[k]
    return coords, positions, end_pairs, np.array(path, np.int64), np.array(path_starts, np.int64)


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
