"""Shapes real garments lie in that change the garment itself, not only how it lies.

Each state takes a canonical :class:`~graphcloth.garments.shape.GarmentShape` (metres, upright,
front up) and returns a new one, drawn from ``rng``; the keypoints stay the garment's (a
keypoint the change covers moves to the outline vertex nearest it):

- ``short_sleeves``: cap sleeves that barely leave the body (3-8 cm long);
- ``collar``: a shirt collar lying flat, a band standing 2-5 cm above the neck line;
- ``hood``: a hood lying flat above the neck, 26-36 cm wide and 22-32 cm high;
- ``waistband``: a band 4-7 cm deep, 1-3 cm wider than the waist on each side;
- ``belt``: a waistband with a belt through it whose free end (10-25 cm) hangs out on one
  side;
- ``sleeve_swing`` (sleeved tops), ``leg_swing`` (trousers, shorts): asymmetric drape, one
  sleeve turned about its root by -30 to +25 degrees (down along the body or up), or one
  leg turned about the crotch by 4-10 degrees, the other lying as it was.

The union of the garment and an added part (or a turned limb) is taken with shapely, so the
outline stays one simple polygon whatever overlaps.
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError

from ..randomness import as_generator
from .shape import GarmentShape
from .tops import top_outline

__all__ = ["SHAPE_STATES", "SHAPE_STATE_CATEGORIES", "apply_shape_state"]

_SLEEVED = ("short-sleeve-top", "long-sleeve-top", "long-sleeve-outwear", "short-sleeve-dress")
_WAISTED = ("trousers", "shorts", "skirt")
#: Which categories each shape state applies to.
SHAPE_STATE_CATEGORIES: dict[str, tuple[str, ...]] = {
    "short_sleeves": ("short-sleeve-top", "short-sleeve-dress"),
    "collar": ("short-sleeve-top", "long-sleeve-top", "short-sleeve-dress"),
    "hood": ("short-sleeve-top", "long-sleeve-top", "long-sleeve-outwear"),
    "waistband": _WAISTED,
    "belt": _WAISTED,
    "sleeve_swing": _SLEEVED,
    "leg_swing": ("trousers", "shorts"),
}
#: The shape states, in a fixed order.
SHAPE_STATES: tuple[str, ...] = tuple(SHAPE_STATE_CATEGORIES)


def _shoelace(outline: np.ndarray) -> float:
    x, y = outline[:, 0], outline[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _index(outline: np.ndarray, xy: np.ndarray) -> int:
    return int(np.argmin(np.sum((outline - xy) ** 2, axis=1)))


def _reshaped(
    shape: GarmentShape, outline: np.ndarray, keypoints: dict[str, np.ndarray]
) -> GarmentShape:
    """The shape with a new outline (orientation as the old one's, bounding box centred) and
    each keypoint at the new outline's vertex nearest it."""
    if np.sign(_shoelace(outline)) != np.sign(_shoelace(shape.outline)):
        outline = outline[::-1].copy()
    centre = 0.5 * (outline.min(axis=0) + outline.max(axis=0))
    outline = outline - centre
    moved = {name: outline[_index(outline, xy - centre)].copy() for name, xy in keypoints.items()}
    return GarmentShape(shape.category, outline, moved, shape.params)


def _union(shape: GarmentShape, *parts: np.ndarray, without: np.ndarray | None = None):
    """Outline (N, 2) of the garment (less the polygon ``without``) joined with ``parts``."""
    import shapely
    from shapely import Polygon

    garment = shapely.make_valid(Polygon(shape.outline)).buffer(0)
    if without is not None:
        garment = garment.difference(shapely.make_valid(Polygon(without)).buffer(0))
    for part in parts:
        # A hair of overlap so that parts that only touch join into one polygon.
        garment = garment.union(shapely.make_valid(Polygon(part)).buffer(1e-4))
    garment = garment.buffer(0)
    largest = max(getattr(garment, "geoms", [garment]), key=lambda g: g.area)
    return np.asarray(largest.exterior.coords, np.float64)[:-1]


def _band(left: np.ndarray, right: np.ndarray, height: float, n: int = 9) -> np.ndarray:
    """A closed polygon standing ``height`` above (y down: at smaller y than) the segment from
    ``left`` to ``right``: its top a shallow arc, its sides slanting in by a quarter of the
    height, closed along the segment."""
    t = np.linspace(0.0, 1.0, n)
    inset = 0.25 * height
    top_left = left + [inset, -height]
    top_right = right + [-inset, -height]
    top = top_left + t[:, None] * (top_right - top_left)
    top[:, 1] -= 0.15 * height * np.sin(np.pi * t)
    return np.vstack([left[None], top, right[None]])


def _short_sleeves(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    params = dict(shape.params)
    params["sleeve_length"] = float(rng.uniform(0.03, 0.08))
    built = top_outline(shape.category, params)
    return _reshaped(
        GarmentShape(shape.category, built.points, {}, params), built.points, built.keypoints
    )


def _neck(shape: GarmentShape) -> tuple[np.ndarray, np.ndarray]:
    return shape.keypoints["neck_left"], shape.keypoints["neck_right"]


def _collar(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    left, right = _neck(shape)
    # The collar's back stands above the neck line and reaches a little over the shoulders;
    # its front points meet in a V that covers the neck's dip.
    spread = np.array([float(rng.uniform(0.01, 0.03)), 0.01])
    band = _band(left + spread * [-1, 1], right + spread, float(rng.uniform(0.02, 0.05)))
    neck_y = 0.5 * (left[1] + right[1])
    tip = np.array([0.5 * (left[0] + right[0]), neck_y + 0.6 * shape.params["neck_depth"] + 0.01])
    return _reshaped(shape, _union(shape, np.vstack([band, tip[None]])), shape.keypoints)


def _hood(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    from shapely import MultiPoint

    left, right = _neck(shape)
    width = float(rng.uniform(0.26, 0.36))
    height = float(rng.uniform(0.22, 0.32))
    # A hood lying flat: an egg shape above the neck, joined to the garment along the whole
    # neck line (the hull of the neck points and the egg's lower half).
    t = np.linspace(0.0, 2.0 * np.pi, 40, endpoint=False)
    egg = np.column_stack(
        [0.5 * width * np.sin(t) * (1.0 - 0.15 * np.cos(t)), -0.5 * height * (1.0 - np.cos(t))]
    )
    bottom = 0.5 * (left + right) + [float(rng.uniform(-0.02, 0.02)), 0.02]
    egg = egg + bottom
    lower = egg[egg[:, 1] > bottom[1] - 0.4 * height]
    join = MultiPoint(np.vstack([lower, left[None], right[None]])).convex_hull
    joint = np.asarray(join.exterior.coords, np.float64)[:-1]
    return _reshaped(shape, _union(shape, egg, joint), shape.keypoints)


def _waist_parts(
    shape: GarmentShape, rng: np.random.Generator, *, belt: bool
) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
    """The waistband (and the belt's free end) as polygons in the shape's frame, and the
    keypoints with the waist corners at the band's top corners."""
    left, right = shape.keypoints["waist_left"], shape.keypoints["waist_right"]
    depth = float(rng.uniform(0.04, 0.07))
    extra = float(rng.uniform(0.01, 0.03))
    top = min(left[1], right[1]) - 0.01
    x0, x1 = left[0] - extra, right[0] + extra
    parts = [np.array([[x0, top], [x1, top], [x1, top + depth], [x0, top + depth]])]
    keypoints = dict(shape.keypoints)
    keypoints["waist_left"], keypoints["waist_right"] = parts[0][0], parts[0][1]
    if belt:
        side = 1.0 if rng.random() < 0.5 else -1.0
        width = float(rng.uniform(0.025, 0.04))
        length = float(rng.uniform(0.10, 0.25))
        droop = np.deg2rad(rng.uniform(10.0, 70.0))
        # The free end leaves the band at its side and hangs out and down, 10-70 degrees
        # below the horizontal; it starts 2 cm inside the band so that the two join.
        start = np.array([x1 if side > 0 else x0, top + 0.5 * depth]) - [side * 0.02, 0.0]
        along = np.array([side * np.cos(droop), np.sin(droop)])
        across = 0.5 * width * np.array([-along[1], along[0]])
        end = start + (length + 0.02) * along
        parts.append(np.array([start + across, end + across, end - across, start - across]))
    return parts, keypoints


def _waistband(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    parts, keypoints = _waist_parts(shape, rng, belt=False)
    return _reshaped(shape, _union(shape, *parts), keypoints)


def _belt(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    parts, keypoints = _waist_parts(shape, rng, belt=True)
    return _reshaped(shape, _union(shape, *parts), keypoints)


def _limb(shape: GarmentShape, start: str, end: str, stop: str) -> np.ndarray:
    """The outline's run of vertices from keypoint ``start`` to ``stop`` that passes ``end``."""
    outline = shape.outline
    n = len(outline)
    a, e, b = (_index(outline, shape.keypoints[name]) for name in (start, end, stop))
    forward = (np.arange(n) - a) % n
    run = forward <= (b - a) % n
    if not run[e]:
        run = forward >= (b - a) % n
    order = np.roll(np.arange(n), -a)
    return outline[[i for i in order if run[i]]]


def _turned(points: np.ndarray, pivot: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return pivot + (points - pivot) @ np.array([[c, s], [-s, c]])


def _sleeve_swing(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    side = ("left", "right")[int(rng.integers(2))]
    sleeve = _limb(shape, f"shoulder_{side}", f"sleeve_end_{side}", f"armpit_{side}")
    root = 0.5 * (shape.keypoints[f"shoulder_{side}"] + shape.keypoints[f"armpit_{side}"])
    # Positive degrees turn the sleeve down (towards the body) on the right side, up on the
    # left: the sign follows the side so that the range means the same on both.
    degrees = float(rng.uniform(-25.0, 30.0)) * (1.0 if side == "right" else -1.0)
    angle = np.deg2rad(degrees)
    keypoints = dict(shape.keypoints)
    keypoints[f"sleeve_end_{side}"] = _turned(
        shape.keypoints[f"sleeve_end_{side}"][None], root, angle
    )[0]
    # The root turns about its middle: one end goes into the body, the other leaves a
    # wedge, which the cloth fills.
    wedges = [np.array([root, end, _turned(end[None], root, angle)[0]]) for end in sleeve[[0, -1]]]
    turned = _turned(sleeve, root, angle)
    return _reshaped(shape, _union(shape, turned, *wedges, without=sleeve), keypoints)


def _leg_swing(shape: GarmentShape, rng: np.random.Generator) -> GarmentShape:
    from shapely import Polygon, box

    side = ("left", "right")[int(rng.integers(2))]
    crotch = shape.keypoints["crotch"]
    # The leg: the garment below the crotch on one side of it.
    far = 10.0 * float(np.max(np.ptp(shape.outline, axis=0)))
    x0, x1 = (crotch[0], far) if side == "right" else (-far, crotch[0])
    piece = Polygon(shape.outline).buffer(0).intersection(box(x0, crotch[1], x1, far))
    piece = max(getattr(piece, "geoms", [piece]), key=lambda g: g.area)
    leg = np.asarray(piece.exterior.coords, np.float64)[:-1]
    angle = np.deg2rad(float(rng.uniform(4.0, 10.0)) * (1.0 if rng.random() < 0.5 else -1.0))
    keypoints = dict(shape.keypoints)
    for name in ("leg_end", "leg_outer", "leg_inner"):
        key = f"{name}_{side}"
        keypoints[key] = _turned(shape.keypoints[key][None], crotch, angle)[0]
    turned = _turned(leg, crotch, angle)
    # The leg's top edge turns about the crotch: turned outwards it leaves a wedge below the
    # hip, which the cloth fills.
    level = leg[np.abs(leg[:, 1] - crotch[1]) < 1e-9]
    hip = level[int(np.argmax(np.abs(level[:, 0] - crotch[0])))]
    wedge = np.array([crotch, hip, _turned(hip[None], crotch, angle)[0]])
    return _reshaped(shape, _union(shape, turned, wedge, without=leg), keypoints)


_BUILDERS = {
    "short_sleeves": _short_sleeves,
    "collar": _collar,
    "hood": _hood,
    "waistband": _waistband,
    "belt": _belt,
    "sleeve_swing": _sleeve_swing,
    "leg_swing": _leg_swing,
}


def apply_shape_state(
    shape: GarmentShape, state: str, rng: int | np.random.Generator
) -> GarmentShape:
    """The canonical ``shape`` in a shape state, drawn from ``rng``.

    Parameters
    ----------
    shape : GarmentShape
        Canonical shape (metres, upright, front up), as :func:`sample_shape` gives it.
    state : str
        One of :data:`SHAPE_STATES` that applies to the shape's category
        (:data:`SHAPE_STATE_CATEGORIES`).
    rng : int or numpy.random.Generator

    Returns
    -------
    GarmentShape
        New outline (same orientation, bounding box centred), the same keypoint names, each
        an outline vertex, and the same parameters (``short_sleeves``: its sleeve length).

    Raises
    ------
    robots.checks.ArgumentValueError
        Unknown state, or one the shape's category cannot take.
    """
    if state not in SHAPE_STATE_CATEGORIES:
        raise ArgumentValueError(f"unknown shape state {state!r}; valid: {', '.join(SHAPE_STATES)}")
    if shape.category not in SHAPE_STATE_CATEGORIES[state]:
        raise ArgumentValueError(
            f"{shape.category} has no {state} state; it applies to:"
            f" {', '.join(SHAPE_STATE_CATEGORIES[state])}"
        )
    return _BUILDERS[state](shape, as_generator(rng, name="apply_shape_state"))
