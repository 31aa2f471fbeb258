"""Polygon helpers: outline construction with named anchors, resampling and checks.

All polygons are (N, 2) float arrays of (x, y) vertices without a repeated closing point.
Signed area, point-in-polygon and distance to a polygon live in :mod:`robots.geometry`, the one
home of the polygon helpers every layer uses.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Outline:
    """A closed outline and its named keypoints.

    Attributes
    ----------
    points : (N, 2) float64
        Vertices (x, y), no repeated closing point.
    keypoints : dict of name -> (2,) float64
        Named points, each equal to a vertex.
    """

    points: np.ndarray
    keypoints: dict[str, np.ndarray]


class OutlineBuilder:
    """Collects a closed outline as anchor vertices and curve points between them.

    Anchors (corners and named keypoints) are kept exactly when the outline is resampled;
    curve points only shape the path between anchors.
    """

    def __init__(self) -> None:
        self._points: list[np.ndarray] = []
        self._is_anchor: list[bool] = []
        self._names: dict[str, int] = {}

    def corner(self, xy: np.ndarray, name: str | None = None) -> None:
        """Append an anchor vertex, optionally naming it as a keypoint."""
        if name is not None:
            self._names[name] = len(self._points)
        self._points.append(np.asarray(xy, dtype=np.float64))
        self._is_anchor.append(True)

    def curve(self, points: np.ndarray) -> None:
        """Append (K, 2) curve points that lie between the previous and the next anchor."""
        for point in np.asarray(points, dtype=np.float64).reshape(-1, 2):
            self._points.append(point)
            self._is_anchor.append(False)

    def build(self, *, spacing_fraction: float) -> Outline:
        """Resample the outline with every anchor kept and return it with its keypoints.

        Parameters
        ----------
        spacing_fraction : float
            Largest vertex spacing as a fraction of the perimeter.

        Returns
        -------
        Outline
            Its keypoints are the named anchors, each equal to an outline vertex.
        """
        points = np.stack(self._points)
        anchors = np.flatnonzero(self._is_anchor)
        perimeter = polygon_perimeter(points)
        spacing = spacing_fraction * perimeter
        pieces = []
        new_index = {}
        count = 0
        # Each piece runs from one anchor to the next; the last wraps round to the first.
        stops = np.r_[anchors[1:], anchors[0] + len(points)]
        for start, stop in zip(anchors, stops, strict=True):
            idx = np.arange(start, stop + 1) % len(points)
            piece = resample_polyline(points[idx], spacing)
            new_index[start] = count
            pieces.append(piece[:-1])
            count += len(piece) - 1
        outline = np.concatenate(pieces)
        keypoints = {name: outline[new_index[i]].copy() for name, i in self._names.items()}
        return Outline(outline, keypoints)


def resample_polyline(polyline: np.ndarray, spacing: float) -> np.ndarray:
    """Resample an open polyline evenly by arc length, keeping both end points.

    Parameters
    ----------
    polyline : (K, 2) array, K >= 2
    spacing : float
        Largest distance between consecutive output points (same unit as `polyline`).

    Returns
    -------
    (M, 2) float64 array whose first and last points are those of `polyline`.
    """
    steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    arc = np.r_[0.0, np.cumsum(steps)]
    n_segments = max(1, int(np.ceil(arc[-1] / spacing)))
    targets = np.linspace(0.0, arc[-1], n_segments + 1)
    keep = np.r_[True, steps > 0]
    x = np.interp(targets, arc[keep], polyline[keep, 0])
    y = np.interp(targets, arc[keep], polyline[keep, 1])
    out = np.column_stack([x, y])
    out[0], out[-1] = polyline[0], polyline[-1]
    return out


def polygon_perimeter(polygon: np.ndarray) -> float:
    """Length of the closed polygon (N, 2)."""
    return float(np.linalg.norm(np.roll(polygon, -1, axis=0) - polygon, axis=1).sum())


def is_simple(polygon: np.ndarray) -> bool:
    """Whether the closed polygon (N, 2) has no repeated vertex and no crossing edges."""
    p = np.asarray(polygon, dtype=np.float64)
    n = len(p)
    if n < 3:
        return False
    a, b = p, np.roll(p, -1, axis=0)
    if np.any(np.all(a == b, axis=1)):
        return False
    d = b - a

    def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    # Orientation of the end points of edge j relative to edge i, for all pairs (i, j).
    o1 = cross(d[:, None], a[None, :] - a[:, None])
    o2 = cross(d[:, None], b[None, :] - a[:, None])
    o3 = cross(d[None, :], a[:, None] - a[None, :])
    o4 = cross(d[None, :], b[:, None] - a[None, :])
    proper = (np.sign(o1) * np.sign(o2) < 0) & (np.sign(o3) * np.sign(o4) < 0)
    # Touching or collinear overlap: an end point of one edge lies on the other edge.
    touch = _on_segment(o1, a[None, :], a[:, None], b[:, None])
    touch |= _on_segment(o2, b[None, :], a[:, None], b[:, None])
    hit = proper | touch | touch.T
    i, j = np.triu_indices(n, k=2)
    adjacent = (i == 0) & (j == n - 1)
    return not bool(np.any(hit[i[~adjacent], j[~adjacent]]))


def _on_segment(orientation: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether point q is collinear with and inside the box of segment (a, b)."""
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    inside = np.all((q >= lo) & (q <= hi), axis=-1)
    return (orientation == 0) & inside


def quadratic_bezier(p0: np.ndarray, control: np.ndarray, p1: np.ndarray, n: int) -> np.ndarray:
    """Interior points (excluding both ends) of a quadratic Bezier curve, shape (n, 2)."""
    t = np.linspace(0.0, 1.0, n + 2)[1:-1, None]
    p0, control, p1 = (np.asarray(v, dtype=np.float64) for v in (p0, control, p1))
    return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * control + t**2 * p1


def arc(centre: np.ndarray, radius: float, start: float, stop: float, n: int) -> np.ndarray:
    """Interior points of a circular arc from angle `start` to `stop` (radians), shape (n, 2).

    Angles are measured in the (x, y) frame: with y down, increasing angles turn clockwise on
    screen.
    """
    t = np.linspace(start, stop, n + 2)[1:-1]
    return np.asarray(centre, dtype=np.float64) + radius * np.column_stack([np.cos(t), np.sin(t)])


def mirror_x(points: np.ndarray) -> np.ndarray:
    """Mirror (K, 2) points about the y axis."""
    out = np.array(points, dtype=np.float64)
    out[..., 0] *= -1.0
    return out
