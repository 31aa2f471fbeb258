"""Garments as users photograph them: at any rotation, back side up (mirrored), and in the
states real garments lie in (a corner or sleeve folded under, a sleeve folded over, a ragged
segmented outline with small holes, and the shapes of :mod:`graphcloth.garments.real_states`).

Every sample is seeded and keeps its keypoints (named as worn: a mirrored garment's
``sleeve_end_left`` is still its left sleeve, now on the other side of the image; a keypoint
folded under moves to the middle of the fold's edge).

A fold under is a flap of the garment's area (the part beyond the fold line that holds the
corner, or the sleeve's part beyond it) reflected across the fold line: what shows is the
union of the rest and the flap lying under it, so the outline is that union's, not the
shape's vertex for vertex.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from robots.checks import ArgumentValueError

from .categories import CATEGORIES
from .deform import sample_deformation
from .garment import Garment
from .pose import apply_pose, sample_pose
from .real_states import SHAPE_STATE_CATEGORIES, SHAPE_STATES, apply_shape_state
from .render import check_image_size, render_garment
from .shape import GarmentShape, as_generator, sample_shape
from .towel import TOWEL, sample_towel_shape

__all__ = [
    "LYING_CATEGORIES",
    "STATES",
    "LyingGarment",
    "sample_lying_garment",
    "state_applies",
]

#: Categories :func:`sample_lying_garment` draws: the garment categories and the towel.
LYING_CATEGORIES: tuple[str, ...] = (*CATEGORIES, TOWEL)
#: States a garment can lie in; "flat" is the plain generator's. The first five are how it
#: lies, the rest (:mod:`graphcloth.garments.real_states`) change its shape too.
STATES: tuple[str, ...] = (
    "flat",
    "corner_under",
    "sleeve_under",
    "drape",
    "ragged_outline",
    "sleeve_over",
    *SHAPE_STATES,
)
# Categories with sleeves, the only ones that can lie with a sleeve folded under or over.
_SLEEVED = ("short-sleeve-top", "long-sleeve-top", "long-sleeve-outwear", "short-sleeve-dress")
_STATE_CATEGORIES = {"sleeve_under": _SLEEVED, "sleeve_over": _SLEEVED, **SHAPE_STATE_CATEGORIES}


def state_applies(category: str, state: str) -> bool:
    """Whether a garment of ``category`` can lie in ``state`` (a towel has no sleeve)."""
    return category in _STATE_CATEGORIES.get(state, LYING_CATEGORIES)


@dataclass(frozen=True, eq=False)
class LyingGarment:
    """A garment lying at its own rotation, perhaps back side up.

    Attributes
    ----------
    garment : Garment
        Outline, keypoints (as worn), mask and rendering; ``garment.mask`` is the mask of the
        state (a folded-under corner is not in it, holes are). A folded state's outline is
        the visible one (see the module docstring), with its own vertices.
    up : (2,) float64
        Unit vector in image coordinates (y down) from the garment's bottom to its top.
    mirrored : bool
        Lying back side up: the garment's left is on the image's left when it is upright.
    state : str
        One of :data:`STATES`.
    """

    garment: Garment
    up: np.ndarray
    mirrored: bool
    state: str


def sample_lying_garment(
    category: str,
    *,
    rng: int | np.random.Generator,
    image_size: tuple[int, int] = (160, 160),
    mirrored: bool | None = None,
    state: str = "flat",
    fill: float = 0.75,
) -> LyingGarment:
    """Sample a garment of ``category`` at a uniformly random rotation in [0, 360) degrees.

    Parameters
    ----------
    category : str
        One of :data:`LYING_CATEGORIES`.
    rng : int or numpy.random.Generator
    image_size : (width, height), pixels
    mirrored : bool, optional
        Back side up; ``None`` draws it with probability 1/2.
    state : str
        ``"flat"``; ``"corner_under"``: one hem, towel or leg-opening corner folded under,
        8-20 % of the garment's size (square root of its area) deep; ``"sleeve_under"`` (sleeved
        categories only): one sleeve folded under the body 30-80 % of the way from its end to
        its root (a barely visible sleeve at 80 %); ``"drape"``: an asymmetric drape, the
        smooth deformation at up to 25 % strain instead of 12 %; ``"ragged_outline"``: the mask as a
        segmentation gives it, its boundary moved in and out by up to 1.5-3.5 % of the
        garment's size (jagged), corners rounded, with up to three small holes; the image
        stays the rendering; ``"sleeve_over"`` (sleeved categories): the sleeve folded as
        for ``"sleeve_under"`` but over the body (the same outline and keypoints; the flap
        drawn darker, with its crease); and the shape states of
        :mod:`graphcloth.garments.real_states` (cap sleeves, collar, hood, waistband, belt,
        one sleeve or leg swung), each for the categories that have the part (see
        :func:`state_applies`).
    fill : float in (0, 1]

    Returns
    -------
    LyingGarment

    Raises
    ------
    robots.checks.ArgumentValueError
        Unknown category or state, or a state the category cannot lie in (a towel has no
        sleeve).
    """
    if category not in LYING_CATEGORIES:
        raise ArgumentValueError(
            f"unknown category {category!r}; valid: {', '.join(LYING_CATEGORIES)}"
        )
    if state not in STATES:
        raise ArgumentValueError(f"unknown state {state!r}; valid: {', '.join(STATES)}")
    if not state_applies(category, state):
        what = "no sleeve to fold" if state.startswith("sleeve") else f"no {state} state"
        raise ArgumentValueError(
            f"{category} has {what}; {state} applies to: {', '.join(_STATE_CATEGORIES[state])}"
        )
    image_size = check_image_size(image_size)
    rng = as_generator(rng)
    shape = sample_towel_shape(rng=rng) if category == TOWEL else sample_shape(category, rng=rng)
    if mirrored is None:
        mirrored = bool(rng.random() < 0.5)
    if state in SHAPE_STATES:
        shape = apply_shape_state(shape, state, rng)
    if mirrored:
        shape = _mirrored(shape)
    outline_m = shape.outline
    extent = float(np.max(np.ptp(outline_m, axis=0)))
    strain = 0.25 if state == "drape" else 0.12
    outline_m = sample_deformation(extent, rng=rng, max_strain=strain)(outline_m)
    keypoints_m = {name: outline_m[_index(shape, name)] for name in shape.keypoints}
    folded = None
    if state in ("corner_under", "sleeve_under", "sleeve_over"):
        folded = (_corner_under if state == "corner_under" else _sleeve_under)(
            outline_m, shape, rng
        )
        outline_m = folded.outline
        keypoints_m = {name: folded.keypoint(xy) for name, xy in keypoints_m.items()}
    pose = sample_pose(outline_m, image_size, rng=rng, fill=fill, max_rotation_deg=180.0)
    outline = apply_pose(outline_m, pose)
    keypoints = {name: apply_pose(xy[None], pose)[0] for name, xy in keypoints_m.items()}
    rendering = render_garment(outline, image_size, rng=rng)
    image, mask = rendering.image, rendering.mask
    if state == "sleeve_over":
        image = _crease(image, apply_pose(folded.reflected, pose))
    if state == "ragged_outline":
        mask = _ragged(mask, rng)
    up = pose[:2, :2] @ np.array([0.0, -1.0])
    garment = Garment(
        category=category,
        shape=shape,
        outline=outline,
        keypoints=keypoints,
        mask=mask,
        image=image,
        image_size=image_size,
        pixels_per_metre=float(np.sqrt(abs(np.linalg.det(pose[:2, :2])))),
        pose=pose,
    )
    return LyingGarment(garment, up / np.linalg.norm(up), bool(mirrored), state)


def _mirrored(shape: GarmentShape) -> GarmentShape:
    """The shape seen from its back: x negated, vertex order reversed (positive area kept)."""
    flip = np.array([-1.0, 1.0])
    outline = (shape.outline * flip)[::-1].copy()
    keypoints = {name: xy * flip for name, xy in shape.keypoints.items()}
    return GarmentShape(shape.category, outline, keypoints, shape.params)


def _index(shape: GarmentShape, name: str) -> int:
    """The outline vertex of keypoint ``name``."""
    return int(np.argmin(np.sum((shape.outline - shape.keypoints[name]) ** 2, axis=1)))


def _shoelace(outline: np.ndarray) -> float:
    x, y = outline[:, 0], outline[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _nearest(deformed: np.ndarray, xy: np.ndarray, canonical: np.ndarray) -> np.ndarray:
    """The deformed outline vertex of the canonical vertex nearest ``xy``."""
    return deformed[int(np.argmin(np.sum((canonical - xy) ** 2, axis=1)))]


@dataclass(frozen=True, eq=False)
class _Folded:
    """An outline with a flap folded under: the visible ``outline`` and the middle of the
    fold's edge, where the keypoints on the flap now are (``flap`` tells which)."""

    outline: np.ndarray
    fold_middle: np.ndarray
    flap: object  # shapely Polygon: the part folded under, before folding
    reflected: np.ndarray  # (M, 2): the folded flap's outline, where it lies now

    def keypoint(self, xy: np.ndarray) -> np.ndarray:
        """Where the outline point ``xy`` lies now: on the fold's edge if it was folded."""
        from shapely import Point

        return self.fold_middle.copy() if self.flap.distance(Point(xy)) < 1e-9 else xy


def _fold_under(
    outline: np.ndarray,
    point: np.ndarray,
    direction: np.ndarray,
    anchor: np.ndarray,
    region: np.ndarray | None = None,
) -> _Folded:
    """Fold the flap beyond the line through ``point`` normal to the unit ``direction`` under
    the garment: the part of the outline's area (within the polygon ``region``, the whole
    garment by default) beyond the line that holds ``anchor`` is reflected across the line.
    What is visible is the union of the rest and the reflected flap (it lies under the
    garment, and shows where it sticks out); its outline keeps the input's orientation.
    """
    import shapely
    from shapely import Point, Polygon
    from shapely.affinity import affine_transform

    garment = shapely.make_valid(Polygon(outline)).buffer(0)
    extent = 10.0 * float(np.max(np.ptp(outline, axis=0)))
    across = np.array([-direction[1], direction[0]])
    beyond = Polygon(
        [
            point + extent * across,
            point + extent * (across + direction),
            point + extent * (direction - across),
            point - extent * across,
        ]
    )
    flap = garment.intersection(beyond)
    if region is not None:
        flap = flap.intersection(shapely.make_valid(Polygon(region)).buffer(0))
    pieces = [g for g in getattr(flap, "geoms", [flap]) if g.geom_type == "Polygon"]
    flap = min(pieces, key=lambda g: g.distance(Point(anchor)))
    # Reflection across the line: x -> x - 2 ((x - point) . d) d.
    d = np.asarray(direction, np.float64)
    m = np.eye(2) - 2.0 * np.outer(d, d)
    t = 2.0 * (point @ d) * d
    folded = affine_transform(flap, [m[0, 0], m[0, 1], m[1, 0], m[1, 1], t[0], t[1]])
    visible = shapely.union(garment.difference(flap), folded).buffer(0)
    largest = max(getattr(visible, "geoms", [visible]), key=lambda g: g.area)
    result = np.asarray(largest.exterior.coords, np.float64)[:-1]
    if np.sign(_shoelace(result)) != np.sign(_shoelace(outline)):
        result = result[::-1].copy()
    # The fold's edge: the flap's vertices on the line, from one end to the other.
    corners = np.asarray(flap.exterior.coords, np.float64)
    on_line = corners[np.abs((corners - point) @ d) < 1e-9 * extent]
    spread = on_line @ across
    middle = 0.5 * (on_line[np.argmin(spread)] + on_line[np.argmax(spread)])
    reflected = np.asarray(folded.exterior.coords, np.float64)[:-1]
    return _Folded(result, middle, flap, reflected)


def _corner_under(outline: np.ndarray, shape: GarmentShape, rng: np.random.Generator) -> _Folded:
    """Fold one bottom corner (a hem or towel corner, a leg opening's outer corner) under:
    the garment's part beyond a line 8-20 % of its size (the square root of its area) from
    the corner, perpendicular to the corner's direction from the centre, that holds the
    corner is reflected back across the line, under the garment."""
    names = [n for n in shape.keypoints if "bottom" in n or n.startswith(("hem", "leg_outer"))]
    name = names[int(rng.integers(len(names)))] if names else next(iter(shape.keypoints))
    corner = _nearest(outline, shape.keypoints[name], shape.outline)
    centre = outline.mean(axis=0)
    towards = (corner - centre) / np.linalg.norm(corner - centre)
    depth = rng.uniform(0.08, 0.2) * np.sqrt(abs(_shoelace(outline)))
    return _fold_under(outline, corner - depth * towards, towards, corner)


def _sleeve_under(outline: np.ndarray, shape: GarmentShape, rng: np.random.Generator) -> _Folded:
    """Fold one sleeve under, 30-80 % of the way from its end to its root (the middle of its
    shoulder and armpit); only the sleeve (its outline from shoulder to armpit, closed across
    its root) folds."""
    side = ("left", "right")[int(rng.integers(2))]
    shoulder, end, armpit = (
        _index(shape, f"{name}_{side}") for name in ("shoulder", "sleeve_end", "armpit")
    )
    n = len(outline)
    # The run of vertices from the shoulder to the armpit that passes the sleeve's end.
    forward = (np.arange(n) - shoulder) % n
    run = forward <= (armpit - shoulder) % n
    if not run[end]:
        run = forward >= (armpit - shoulder) % n
    order = np.roll(np.arange(n), -shoulder)
    sleeve = outline[[i for i in order if run[i]]]
    root = 0.5 * (outline[shoulder] + outline[armpit])
    along = outline[end] - root
    length = float(np.linalg.norm(along))
    point = outline[end] - rng.uniform(0.3, 0.8) * along
    return _fold_under(outline, point, along / max(length, 1e-12), outline[end], sleeve)


def _crease(image: np.ndarray, flap_px: np.ndarray) -> np.ndarray:
    """The image with a flap folded over the garment drawn on it: the flap's cloth a little
    darker (it is the garment's inside, in its own shade) and its edge a dark crease line."""
    height, width = image.shape[:2]
    area = np.zeros((height, width), np.uint8)
    polygon = np.round(flap_px).astype(np.int32)[:, None]
    cv2.fillPoly(area, [polygon], 1)
    shaded = image.astype(np.float32)
    shaded[area.astype(bool)] *= 0.9
    edge = np.zeros_like(area)
    cv2.polylines(edge, [polygon], True, 1, thickness=1)
    shaded[edge.astype(bool)] *= 0.7
    return np.clip(shaded, 0, 255).astype(np.uint8)


def _ragged(mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A segmentation's version of the mask: the boundary moved in and out by up to 1.5-3.5 %
    of the garment's size, corners rounded, the largest region kept, a few small holes."""
    height, width = mask.shape
    size = np.sqrt(mask.sum())
    amplitude = rng.uniform(1.5, 3.5) * 0.01 * size
    grid = max(int(size / 4), 4)
    noise = cv2.resize(
        rng.uniform(-1, 1, (grid, grid)).astype(np.float32), (width, height), cv2.INTER_CUBIC
    )
    inside = cv2.distanceTransform(mask.view(np.uint8), cv2.DIST_L2, 3)
    outside = cv2.distanceTransform((~mask).view(np.uint8), cv2.DIST_L2, 3)
    ragged = ((inside - outside + amplitude * noise) > 0).astype(np.uint8)
    radius = max(1, int(round(0.015 * size)))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1,) * 2)
    ragged = cv2.morphologyEx(ragged, cv2.MORPH_OPEN, disc)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(ragged, connectivity=4)
    ragged = labels == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    ys, xs = np.nonzero(cv2.distanceTransform(ragged.view(np.uint8), cv2.DIST_L2, 3) > 0.1 * size)
    for _ in range(int(rng.integers(0, 4))):
        if len(xs) == 0:
            break
        i = int(rng.integers(len(xs)))
        hole = max(1, int(rng.uniform(0.01, 0.025) * size))
        cv2.circle(ragged.view(np.uint8), (int(xs[i]), int(ys[i])), hole, 0, -1)
    return ragged
