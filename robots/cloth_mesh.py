"""Triangle meshes of garment outlines: a polygon in metres becomes a cloth mesh.

The mesh follows the outline (concavities such as the gap between trouser legs or a neckline
are kept): the boundary is resampled at about the requested edge length (sharp corners and
requested points kept exactly), the inside is filled with a triangular lattice of the same
spacing, and a Delaunay triangulation is refined until every boundary segment is one of its
edges (a *conforming* Delaunay triangulation), after which the triangles outside the polygon
are dropped. Strips of the outline (:class:`FineBand`, e.g. along the creases of planned folds)
can be meshed finer than the rest: there the outline is split and the lattice is the strip's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import Delaunay

from robots.geometry import distance_to_polygon, points_in_polygon, signed_area

#: Outline corners that turn by more than this are kept as mesh vertices (degrees).
CORNER_ANGLE_DEG = 25.0
#: Lattice points closer than this share of the edge length to the boundary are dropped.
_BOUNDARY_CLEARANCE = 0.5
_MAX_REFINEMENTS = 12
#: Triangles with less area than this share of the squared shortest edge are degenerate.
_DEGENERATE = 1e-6


class OutlineError(ValueError):
    """A garment outline that cannot be meshed (too few points, not a simple polygon, ...)."""


@dataclass(frozen=True)
class ClothMesh:
    """A planar triangle mesh.

    Attributes
    ----------
    vertices : np.ndarray, shape (V, 2)
        Metres, in the outline's frame.
    triangles : np.ndarray, shape (T, 3)
        Vertex indices, counter-clockwise.
    boundary : np.ndarray, shape (B,)
        Indices of the boundary vertices in counter-clockwise order around the outline.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    boundary: np.ndarray

    @property
    def triangle_areas(self) -> np.ndarray:
        """Area of each triangle, m^2, shape (T,)."""
        a, b, c = (self.vertices[self.triangles[:, k]] for k in range(3))
        return 0.5 * _cross(b - a, c - a)

    def vertex_areas(self) -> np.ndarray:
        """Area lumped at each vertex (a third of every incident triangle), m^2, shape (V,)."""
        areas = np.zeros(len(self.vertices))
        np.add.at(areas, self.triangles.ravel(), np.repeat(self.triangle_areas / 3.0, 3))
        return areas


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _segments_cross(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether segments p-q and a-b (broadcast arrays of shape (..., 2)) properly intersect."""
    d1 = _cross(q - p, a - p)
    d2 = _cross(q - p, b - p)
    d3 = _cross(b - a, p - a)
    d4 = _cross(b - a, q - a)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def check_outline(outline: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    """Validate a garment outline and return it as a counter-clockwise (N, 2) float array.

    Parameters
    ----------
    outline : array_like, shape (N, 2)
        Polygon vertices in metres, open (a repeated closing point is dropped).

    Raises
    ------
    OutlineError
        Fewer than 3 distinct points, non-finite values, repeated consecutive points, zero
        area, or edges that cross (not a simple polygon).
    """
    try:
        polygon = np.asarray(outline, dtype=float)
    except (TypeError, ValueError) as error:
        raise OutlineError(f"outline must be (N, 2) numbers, got {outline!r}") from error
    if polygon.ndim != 2 or polygon.shape[1] != 2:
        raise OutlineError(f"outline must have shape (N, 2), got {polygon.shape}")
    if not np.all(np.isfinite(polygon)):
        raise OutlineError("outline contains non-finite coordinates")
    if len(polygon) > 1 and np.allclose(polygon[0], polygon[-1]):
        polygon = polygon[:-1]
    if len(polygon) < 3:
        raise OutlineError(f"outline needs at least 3 distinct points, got {len(polygon)}")
    steps = np.linalg.norm(np.roll(polygon, -1, axis=0) - polygon, axis=1)
    if np.any(steps < 1e-9):
        raise OutlineError("outline has repeated consecutive points")
    start, end = polygon, np.roll(polygon, -1, axis=0)
    n = len(polygon)
    crosses = _segments_cross(start[:, None], end[:, None], start[None], end[None])
    # neighbouring edges share an end point and never cross properly; any crossing is real
    i, j = np.nonzero(np.triu(crosses, k=2))
    if len(i):
        raise OutlineError(
            f"outline is not a simple polygon: edge {i[0]} crosses edge {j[0]} "
            f"(of {n} edges); the outline must not intersect itself"
        )
    area = signed_area(polygon)
    if abs(area) < 1e-9:
        raise OutlineError("outline encloses no area")
    return polygon if area > 0 else polygon[::-1].copy()


def _resample_boundary(
    polygon: np.ndarray, edge_length: float, keep: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Boundary points about ``edge_length`` apart that keep sharp corners and ``keep``.

    Returns the points and, for each ``keep`` point, the index of its boundary point.
    """
    n = len(polygon)
    edges = np.roll(polygon, -1, axis=0) - polygon
    lengths = np.linalg.norm(edges, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    perimeter = arc[-1]
    incoming = np.roll(edges, 1, axis=0)
    turn = np.degrees(np.abs(np.arctan2(_cross(incoming, edges), np.sum(incoming * edges, axis=1))))
    fixed = [float(a) for a in arc[:-1][turn > CORNER_ANGLE_DEG]]
    keep_arcs = []
    for point in keep:
        rel = point - polygon
        t = np.clip(np.sum(rel * edges, axis=1) / lengths**2, 0.0, 1.0)
        distances = np.linalg.norm(polygon + t[:, None] * edges - point, axis=1)
        edge = int(np.argmin(distances))
        keep_arcs.append(float(arc[edge] + t[edge] * lengths[edge]) % perimeter)
    fixed = np.unique(np.concatenate([fixed, keep_arcs, [0.0] if not fixed else []]))
    # merge fixed positions closer than a fifth of the edge length (e.g. a keypoint at a corner)
    merged = [fixed[0]]
    for position in fixed[1:]:
        if position - merged[-1] > 0.2 * edge_length:
            merged.append(position)
    if len(merged) > 1 and merged[0] + perimeter - merged[-1] <= 0.2 * edge_length:
        merged.pop()
    merged = np.array(merged)
    gaps = np.diff(np.concatenate([merged, [merged[0] + perimeter]]))
    positions = []
    for start, gap in zip(merged, gaps, strict=True):
        count = max(1, int(np.ceil(gap / edge_length - 1e-9)))
        positions.extend(start + gap * np.arange(count) / count)
    positions = np.mod(positions, perimeter)
    edge_index = np.clip(np.searchsorted(arc, positions, side="right") - 1, 0, n - 1)
    t = (positions - arc[edge_index]) / lengths[edge_index]
    points = polygon[edge_index] + t[:, None] * edges[edge_index]
    keep_index = np.array(
        [int(np.argmin(np.abs((positions - a + perimeter / 2) % perimeter - perimeter / 2)))
         for a in keep_arcs],
        dtype=int,
    )  # fmt: skip
    return points, keep_index


def _lattice(polygon: np.ndarray, edge_length: float) -> np.ndarray:
    """Points of an equilateral triangular lattice inside the polygon, clear of its boundary."""
    low, high = polygon.min(axis=0), polygon.max(axis=0)
    row_step = edge_length * np.sqrt(3.0) / 2.0
    rows = np.arange(low[1], high[1] + row_step, row_step)
    columns = np.arange(low[0], high[0] + edge_length, edge_length)
    x = columns[None, :] + 0.5 * edge_length * (np.arange(len(rows)) % 2)[:, None]
    y = np.broadcast_to(rows[:, None], x.shape)
    points = np.column_stack([x.ravel(), y.ravel()])
    inside = points_in_polygon(points, polygon)
    points = points[inside]
    clear = distance_to_polygon(points, polygon) >= _BOUNDARY_CLEARANCE * edge_length
    return points[clear]


def triangulate_outline(
    outline: np.ndarray | Sequence[Sequence[float]],
    edge_length: float,
    *,
    keep_points: np.ndarray | Sequence[Sequence[float]] = (),
    fine_bands: Sequence[FineBand] = (),
) -> tuple[ClothMesh, np.ndarray]:
    """Mesh the inside of a garment outline with triangles of about ``edge_length`` sides.

    Parameters
    ----------
    outline : array_like, shape (N, 2)
        Simple polygon, metres (either orientation).
    edge_length : float
        Target triangle side, metres (> 0, at most half the outline's smaller extent).
    keep_points : array_like, shape (K, 2)
        Points that must be mesh vertices (e.g. keypoints); each is snapped onto the nearest
        point of the outline, where its vertex is placed.
    fine_bands : sequence of FineBand
        Strips meshed finer (each at its own edge length, below ``edge_length``): the outline
        splits where it crosses one, the lattice there is the band's.

    Returns
    -------
    mesh : ClothMesh
    keep_vertices : np.ndarray, shape (K,)
        The vertex index of each ``keep_points`` entry.

    Raises
    ------
    OutlineError
        If the outline is invalid or cannot be meshed at this edge length.
    """
    polygon = check_outline(outline)
    extent = polygon.max(axis=0) - polygon.min(axis=0)
    if isinstance(edge_length, bool) or not isinstance(edge_length, int | float | np.number):
        raise OutlineError(f"edge length must be a number of metres, got {edge_length!r}")
    if not np.isfinite(edge_length) or edge_length <= 0.0:
        raise OutlineError(f"edge length must be positive, got {edge_length}")
    # about (extent / edge)^2 vertices: past 100 per side, MuJoCo's cloth stops being a cloth
    # one can simulate here (and meshing 1e-9 m edges would not end)
    if edge_length < extent.max() / 1000.0:
        raise OutlineError(
            f"edge length {edge_length} m is too fine for an outline of {extent[0]:.3f} x "
            f"{extent[1]:.3f} m (at least a thousandth of its larger extent)"
        )
    if edge_length > 0.5 * extent.min():
        raise OutlineError(
            f"edge length {edge_length} m is too coarse for an outline of "
            f"{extent[0]:.3f} x {extent[1]:.3f} m (at most half its smaller extent)"
        )
    for band in fine_bands:
        if not isinstance(band, FineBand):
            raise OutlineError(f"fine bands must be FineBand, got {band!r}")
        if band.edge_length >= edge_length:
            raise OutlineError(
                f"a fine band's edge length ({band.edge_length} m) must be below the mesh's "
                f"({edge_length} m)"
            )
    keep = np.asarray(keep_points, dtype=float).reshape(-1, 2)
    boundary, keep_index = _resample_boundary(polygon, edge_length, keep)
    try:
        check_outline(boundary)
    except OutlineError as error:
        raise OutlineError(
            f"edge length {edge_length} m is too coarse for this outline: {error}"
        ) from error
    if signed_area(boundary) <= 0:
        raise OutlineError("the resampled outline changed orientation; use a finer edge length")
    interior = _lattice(boundary, edge_length)
    if fine_bands:
        boundary, keep_index, interior = _refine(
            boundary, keep_index, interior, edge_length, fine_bands
        )
    boundary, triangles = _conforming_triangulation(boundary, interior)
    points = np.vstack([boundary, interior])
    centroids = points[triangles].mean(axis=1)
    triangles = triangles[points_in_polygon(centroids, boundary)]
    a, b, c = (points[triangles[:, k]] for k in range(3))
    twice_area = _cross(b - a, c - a)
    triangles[twice_area < 0] = triangles[twice_area < 0][:, [0, 2, 1]]
    used = np.unique(triangles)
    remap = np.full(len(points), -1)
    remap[used] = np.arange(len(used))
    boundary_ids = remap[np.arange(len(boundary))]
    if np.any(boundary_ids < 0):
        raise OutlineError("an outline point is in no triangle; use a finer edge length")
    mesh = ClothMesh(points[used], remap[triangles], boundary_ids)
    return mesh, boundary_ids[keep_index] if len(keep) else np.zeros(0, dtype=int)


@dataclass(frozen=True)
class FineBand:
    """A strip of the outline meshed finer: the points within ``half_width`` of the segment
    from ``start`` to ``end`` (outline frame, m) get triangles of about ``edge_length`` sides.

    A fold's crease on a mesh of ``E`` m edges cannot bend tighter than about one edge: a
    fold across a 4 cm mesh stands as a ~5 cm arch that leans and slides its flap back
    (``benchmarks/flap_release.py``); a strip of finer triangles along the crease lets it
    lie down at a fraction of a finer mesh's cost.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    half_width: float
    edge_length: float

    def __post_init__(self) -> None:
        for name in ("half_width", "edge_length"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise OutlineError(f"fine band {name} must be a number of metres, got {value!r}")
            if not np.isfinite(value) or value <= 0.0:
                raise OutlineError(f"fine band {name} must be positive, got {value}")
        ends = np.array([self.start, self.end], dtype=float)
        if ends.shape != (2, 2) or not np.all(np.isfinite(ends)):
            raise OutlineError(f"fine band start and end must be finite (x, y) points, got {ends}")

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance of each point (shape (N, 2)) from the band's segment, m, shape (N,)."""
        a, b = np.asarray(self.start, dtype=float), np.asarray(self.end, dtype=float)
        span = b - a
        length2 = float(span @ span)
        t = np.zeros(len(points)) if length2 == 0.0 else (points - a) @ span / length2
        closest = a + np.clip(t, 0.0, 1.0)[:, None] * span
        return np.linalg.norm(points - closest, axis=1)


def _refine(
    boundary: np.ndarray,
    keep_index: np.ndarray,
    interior: np.ndarray,
    edge_length: float,
    bands: Sequence[FineBand],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Boundary and interior points with each band meshed at its own spacing: the boundary
    segments that touch a band split, the coarse lattice points in (or half an edge from) it
    replaced by a fine lattice clipped to it."""
    n = len(boundary)
    ends = np.roll(boundary, -1, axis=0)
    points, new_index = [], np.zeros(n, dtype=int)
    for i in range(n):
        new_index[i] = len(points)
        points.append(boundary[i])
        fine = min(
            (b.edge_length for b in bands
             if min(b.distance(np.array([boundary[i], 0.5 * (boundary[i] + ends[i]), ends[i]])))
             <= b.half_width),
            default=None,
        )  # fmt: skip
        if fine is not None:
            count = int(np.ceil(np.linalg.norm(ends[i] - boundary[i]) / fine - 1e-9))
            for k in range(1, count):
                points.append(boundary[i] + (ends[i] - boundary[i]) * k / count)
    refined = np.array(points)
    coarse = interior
    for band in bands:
        coarse = coarse[band.distance(coarse) > band.half_width + 0.5 * edge_length]
    fine_points = []
    for band in bands:
        lattice = _lattice(refined, band.edge_length)
        fine_points.append(
            lattice[band.distance(lattice) <= band.half_width + 0.5 * band.edge_length]
        )
    merged = np.vstack([coarse, *fine_points])
    # overlapping bands of one edge length share their lattice: keep each point once
    keys = np.round(merged / 1e-4).astype(np.int64)
    merged = merged[np.sort(np.unique(keys, axis=0, return_index=True)[1])]
    return refined, new_index[keep_index], merged


def _conforming_triangulation(
    boundary: np.ndarray, interior: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangles of boundary + interior points, splitting boundary segments that are
    not triangle edges until all are (then no triangle crosses the outline)."""
    for _ in range(_MAX_REFINEMENTS):
        points = np.vstack([boundary, interior])
        min_edge = np.min(np.linalg.norm(np.roll(boundary, -1, axis=0) - boundary, axis=1))
        triangles = Delaunay(points).simplices
        # collinear outline points can give zero-area hull facets: they cover nothing
        a, b, c = (points[triangles[:, k]] for k in range(3))
        triangles = triangles[np.abs(_cross(b - a, c - a)) > _DEGENERATE * min_edge**2]
        edges = np.sort(
            np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]),
            axis=1,
        )
        present = set(map(tuple, edges.tolist()))
        n = len(boundary)
        segments = np.sort(np.column_stack([np.arange(n), (np.arange(n) + 1) % n]), axis=1)
        missing = np.array([tuple(s) not in present for s in segments.tolist()])
        if not np.any(missing):
            return boundary, triangles
        midpoints = 0.5 * (boundary + np.roll(boundary, -1, axis=0))
        refined = np.empty((n + int(missing.sum()), 2))
        index = np.arange(n) + np.concatenate([[0], np.cumsum(missing)[:-1]])
        refined[index] = boundary
        refined[index[missing] + 1] = midpoints[missing]
        boundary = refined
    raise OutlineError("could not mesh the outline so that it follows the boundary")
