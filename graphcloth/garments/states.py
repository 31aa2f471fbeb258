"""Garments as users photograph them: at any rotation, back side up (mirrored), and in the
states real garments lie in (a corner folded under, a ragged segmented outline, small holes).

Every sample is seeded and keeps its keypoints (named as worn: a mirrored garment's
``sleeve_end_left`` is still its left sleeve, now on the other side of the image; a keypoint
folded under moves to the middle of the fold's edge).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .categories import CATEGORIES
from .deform import sample_deformation
from .garment import Garment
from .pose import apply_pose, sample_pose
from .render import check_image_size, render_garment
from .shape import GarmentShape, as_generator, sample_shape
from .towel import TOWEL, sample_towel_shape

__all__ = ["LYING_CATEGORIES", "STATES", "LyingGarment", "sample_lying_garment"]

#: Categories :func:`sample_lying_garment` draws: the garment categories and the towel.
LYING_CATEGORIES: tuple[str, ...] = (*CATEGORIES, TOWEL)
#: States a garment can lie in; "flat" is the plain generator's.
STATES: tuple[str, ...] = ("flat", "corner_under", "sleeve_under", "drape", "ragged_outline")
# Categories with sleeves, the only ones that can lie with a sleeve folded under.
_SLEEVED = ("short-sleeve-top", "long-sleeve-top", "long-sleeve-outwear", "short-sleeve-dress")


@dataclass(frozen=True, eq=False)
class LyingGarment:
    """A garment lying at its own rotation, perhaps back side up.

    Attributes
    ----------
    garment : Garment
        Outline, keypoints (as worn), mask and rendering; ``garment.mask`` is the mask of the
        state (a folded-under corner is not in it, holes are).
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
        stays the rendering.
    fill : float in (0, 1]

    Returns
    -------
    LyingGarment

    Raises
    ------
    ValueError
        Unknown category or state.
    """
    if category not in LYING_CATEGORIES:
        raise ValueError(f"unknown category {category!r}; valid: {', '.join(LYING_CATEGORIES)}")
    if state not in STATES:
        raise ValueError(f"unknown state {state!r}; valid: {', '.join(STATES)}")
    if state == "sleeve_under" and category not in _SLEEVED:
        raise ValueError(f"{category} has no sleeve to fold under; sleeved: {', '.join(_SLEEVED)}")
    image_size = check_image_size(image_size)
    rng = as_generator(rng)
    shape = sample_towel_shape(rng=rng) if category == TOWEL else sample_shape(category, rng=rng)
    if mirrored is None:
        mirrored = bool(rng.random() < 0.5)
    if mirrored:
        shape = _mirrored(shape)
    outline_m = shape.outline
    extent = float(np.max(np.ptp(outline_m, axis=0)))
    strain = 0.25 if state == "drape" else 0.12
    outline_m = sample_deformation(extent, rng=rng, max_strain=strain)(outline_m)
    unfolded = outline_m
    if state == "corner_under":
        outline_m = _corner_under(outline_m, shape, rng)
    if state == "sleeve_under":
        outline_m = _sleeve_under(outline_m, shape, rng)
    pose = sample_pose(outline_m, image_size, rng=rng, fill=fill, max_rotation_deg=180.0)
    outline = apply_pose(outline_m, pose)
    keypoints = {
        name: apply_pose(_visible(outline_m, unfolded, _index(shape, name)), pose)
        for name in shape.keypoints
    }
    rendering = render_garment(outline, image_size, rng=rng)
    image, mask = rendering.image, rendering.mask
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


def _visible(outline: np.ndarray, unfolded: np.ndarray, index: int) -> np.ndarray:
    """Vertex ``index`` of the outline, or, if it was folded under, the middle of the fold's
    edge (between the visible vertices either side of the folded run): the folded corner or
    sleeve's new end, as a cuff's middle is a sleeve's end."""
    moved = np.any(outline != unfolded, axis=1)
    if not moved[index] or moved.all():
        return outline[index]
    n = len(outline)
    before, after = index, index
    while moved[before % n]:
        before -= 1
    while moved[after % n]:
        after += 1
    return 0.5 * (outline[before % n] + outline[after % n])


def _nearest(deformed: np.ndarray, xy: np.ndarray, canonical: np.ndarray) -> np.ndarray:
    """The deformed outline vertex of the canonical vertex nearest ``xy``."""
    return deformed[int(np.argmin(np.sum((canonical - xy) ** 2, axis=1)))]


def _corner_under(outline: np.ndarray, shape: GarmentShape, rng: np.random.Generator) -> np.ndarray:
    """Fold one bottom corner (a hem or towel corner, a leg opening's outer corner) under:
    the outline's vertices beyond a line 8-20 % of the garment's size (the square root of its
    area) from the corner are reflected back across it, under the garment."""
    names = [n for n in shape.keypoints if "bottom" in n or n.startswith(("hem", "leg_outer"))]
    name = names[int(rng.integers(len(names)))] if names else next(iter(shape.keypoints))
    corner = _nearest(outline, shape.keypoints[name], shape.outline)
    centre = outline.mean(axis=0)
    towards = (corner - centre) / np.linalg.norm(corner - centre)
    x, y = outline[:, 0], outline[:, 1]
    size = np.sqrt(abs(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))
    depth = rng.uniform(0.08, 0.2) * size
    # The fold line is perpendicular to the corner's direction from the centre.
    return _fold_under(outline, corner - depth * towards, towards)


def _fold_under(
    outline: np.ndarray,
    point: np.ndarray,
    direction: np.ndarray,
    movable: np.ndarray | None = None,
) -> np.ndarray:
    """Reflect the outline's vertices beyond the line through ``point`` normal to the unit
    ``direction`` (of those ``movable``, a bool mask; all by default) back across it: that
    part now lies folded under the garment."""
    beyond = (outline - point) @ direction
    folded = outline.copy()
    cut = beyond > 0
    if movable is not None:
        cut &= movable
    folded[cut] -= 2.0 * beyond[cut, None] * direction
    return folded


def _sleeve_under(outline: np.ndarray, shape: GarmentShape, rng: np.random.Generator) -> np.ndarray:
    """Fold one sleeve under, 30-80 % of the way from its end to its root (the middle of its
    shoulder and armpit); only the sleeve's own outline (shoulder to armpit) moves."""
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
    root = 0.5 * (outline[shoulder] + outline[armpit])
    along = outline[end] - root
    length = float(np.linalg.norm(along))
    point = outline[end] - rng.uniform(0.3, 0.8) * along
    return _fold_under(outline, point, along / max(length, 1e-12), run)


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
