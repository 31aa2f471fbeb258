"""Area growth that keeps false discoveries low: fragment votes bounded by colour and depth edges.

The decoder's class map is right inside items but soft at their edges: its last stage works at
a quarter of the resolution, so its class changes fall a few pixels off the items' true
outlines, and every such pixel is a false discovery of the area that claims it. The image
itself knows the outlines better: where one item ends, the colour changes (a different fabric)
or the depth jumps (one item lies on another). So the cloth is cut into *fragments* — the
connected parts (4-connectivity) of the cloth left once colour edges (:func:`colour_edges`)
and depth steps (:func:`~graphcloth.segment.refine.depth_steps`) are taken out — and each
fragment takes, at all its pixels, the class most of its confident pixels vote for, if that
vote is clear (:func:`vote_fragments`); a fragment whose vote is split or thin stays 0 ("not
sure"). A patterned fabric (checks, stripes) falls into several fragments, which all vote for
its one look; the one-pixel colour edges between fragments of one class are then given that
class, while edges between two classes and depth steps stay 0.
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.checks import ArgumentValueError, check_integer, check_number

from .edge_fills import fill_between
from .joining import (
    fill_near,
    fragment_feature_sums,
    fragment_pairs,
    join_fragments,
    link_confidence,
)
from .mixtures import colour_moments, fragment_colours
from .period_joins import period_joins
from .refine import depth_steps
from .settings import SegmenterConfig
from .step_fills import fill_lower_edges, fill_upper_edges


def colour_edges(rgb: np.ndarray, *, delta_e: float, blur_px: int = 1) -> np.ndarray:
    """Pixels whose colour differs from a 4-neighbour's by more than ``delta_e`` (CIE Lab).

    Parameters
    ----------
    rgb : (H, W, 3) uint8
    delta_e : float > 0, CIE76 colour difference (L in 0..100)
    blur_px : int >= 0, radius of the Gaussian that smooths the image first, pixels (melange
        fabrics' pixel noise is no edge; 0 = none)

    Returns
    -------
    (H, W) bool, True on both sides of every edge
    """
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ArgumentValueError(f"rgb must be (H, W, 3) uint8, got {rgb.dtype} {rgb.shape}")
    check_number(delta_e, "delta_e", minimum=0.0, low_open=True)
    check_integer(blur_px, "blur_px", minimum=0)
    if blur_px:
        rgb = cv2.GaussianBlur(rgb, (2 * blur_px + 1,) * 2, 0)
    lab = cielab(rgb)
    limit = np.float32(delta_e) ** 2
    across = np.sum(np.diff(lab, axis=1) ** 2, axis=2) > limit
    down = np.sum(np.diff(lab, axis=0) ** 2, axis=2) > limit
    edges = np.zeros(rgb.shape[:2], dtype=bool)
    edges[:, 1:] |= across
    edges[:, :-1] |= across
    edges[1:] |= down
    edges[:-1] |= down
    return edges


def cielab(rgb: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 RGB -> (H, W, 3) float32 CIE Lab, L in 0..100 (OpenCV's conversion)."""
    lab = cv2.cvtColor(np.asarray(rgb), cv2.COLOR_RGB2LAB).astype(np.float32)
    lab[..., 0] *= 100.0 / 255.0
    return lab


def edge_density(
    rgb: np.ndarray, on_cloth: np.ndarray, *, delta_e: float, blur_px: int = 0, radius_px: int = 5
) -> np.ndarray:
    """Share of the pixels within ``radius_px`` (a square) that are colour edges on the cloth.

    A checked or striped fabric is dense with colour edges (both sides of every check's edge,
    :func:`colour_edges`), a plain one only at its outline and shading: on the tuning scenes
    joins between groups where this is at least 0.4 (within 5 px) found the checks' fragments.

    Returns
    -------
    (H, W) float32 in [0, 1]
    """
    check_integer(radius_px, "radius_px", minimum=1)
    edges = colour_edges(rgb, delta_e=delta_e, blur_px=blur_px) & np.asarray(on_cloth, dtype=bool)
    side = 2 * radius_px + 1
    return cv2.boxFilter(edges.astype(np.float32), -1, (side, side))


def local_colours(lab: np.ndarray, on_cloth: np.ndarray, *, radius_px: int) -> np.ndarray:
    """Each pixel's mean colour over the cloth pixels within ``radius_px`` (a square).

    On a checked or striped fabric whose period is about the square's side, this is the mix
    of its two colours at every pixel of either, where the pixel's own colour is one of them.

    Parameters
    ----------
    lab : (H, W, 3) float, CIE Lab (:func:`cielab`)
    on_cloth : (H, W) bool, the pixels averaged over
    radius_px : int >= 1, pixels

    Returns
    -------
    (H, W, 3) float32, CIE Lab (0 where no cloth pixel is within reach)
    """
    lab, on_cloth = np.asarray(lab, dtype=np.float32), np.asarray(on_cloth, dtype=bool)
    if lab.shape != (*on_cloth.shape, 3):
        raise ArgumentValueError(f"lab {lab.shape} must be (H, W, 3) of on_cloth {on_cloth.shape}")
    check_integer(radius_px, "radius_px", minimum=1)
    side = (2 * radius_px + 1,) * 2
    weight = on_cloth.astype(np.float32)
    total = cv2.boxFilter(weight, -1, side, normalize=False)
    sums = cv2.boxFilter(lab * weight[..., None], -1, side, normalize=False)
    return sums / np.maximum(total, 1.0)[..., None]


def cloth_fragments(
    rgb: np.ndarray,
    depth: np.ndarray,
    on_cloth: np.ndarray,
    *,
    step_m: float,
    delta_e: float,
    blur_px: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Fragments of the cloth between colour edges and depth steps.

    Parameters
    ----------
    rgb : (H, W, 3) uint8
    depth : (H, W) float, metres
    on_cloth : (H, W) bool, where cloth can be (e.g. :func:`~graphcloth.segment.refine.above_table`)
    step_m : float > 0, metres (:func:`~graphcloth.segment.refine.depth_steps`)
    delta_e, blur_px : see :func:`colour_edges`

    Returns
    -------
    fragments : (H, W) int32, 0 = on an edge, a step or off the cloth; 1..F = fragments
    steps : (H, W) bool, the depth steps (never filled later)
    """
    on_cloth = np.asarray(on_cloth, dtype=bool)
    if on_cloth.shape != np.shape(depth) or on_cloth.shape != np.shape(rgb)[:2]:
        raise ArgumentValueError(
            f"rgb {np.shape(rgb)}, depth {np.shape(depth)} and on_cloth {on_cloth.shape} must match"
        )
    steps = depth_steps(depth, step_m=step_m)
    free = on_cloth & ~steps & ~colour_edges(rgb, delta_e=delta_e, blur_px=blur_px)
    _, fragments = cv2.connectedComponents(free.astype(np.uint8), connectivity=4)
    return fragments.astype(np.int32), steps


def vote_fragments(
    classes: np.ndarray,
    fragments: np.ndarray,
    *,
    purity: float,
    support: float,
    min_px: int = 1,
) -> np.ndarray:
    """Each fragment takes the class most of its claimed pixels hold, if the vote is clear.

    Parameters
    ----------
    classes : (H, W) int >= 0, 0 = unclaimed (background or below the decoder's threshold)
    fragments : (H, W) int >= 0, 0 = no fragment (never claimed)
    purity : float in (0, 1], least share of a fragment's claimed pixels the winning class holds
    support : float in [0, 1], least share of a fragment's pixels that are claimed
    min_px : int >= 1, fragments smaller than this stay 0, pixels

    Returns
    -------
    (H, W) int, the winning class on every fragment that has one, 0 elsewhere
    """
    classes, fragments = np.asarray(classes), np.asarray(fragments)
    if classes.shape != fragments.shape or classes.ndim != 2:
        raise ArgumentValueError(
            f"classes {classes.shape} and fragments {fragments.shape} must be equal 2-D shapes"
        )
    if classes.min(initial=0) < 0 or fragments.min(initial=0) < 0:
        raise ArgumentValueError("classes and fragments must be >= 0")
    check_number(purity, "purity", minimum=0.0, maximum=1.0, low_open=True)
    check_number(support, "support", minimum=0.0, maximum=1.0)
    check_integer(min_px, "min_px", minimum=1)
    n_classes = int(classes.max(initial=0)) + 1
    n_fragments = int(fragments.max(initial=0)) + 1
    counts = np.bincount(
        (fragments.astype(np.int64) * n_classes + classes).ravel(),
        minlength=n_fragments * n_classes,
    ).reshape(n_fragments, n_classes)
    size = counts.sum(axis=1)
    claimed = counts[:, 1:].sum(axis=1)
    best = np.zeros(n_fragments, dtype=np.int64)
    top = np.zeros(n_fragments, dtype=np.int64)
    if n_classes > 1:
        best = counts[:, 1:].argmax(axis=1) + 1
        top = counts[np.arange(n_fragments), best]
    keep = (
        (claimed > 0)
        & (claimed >= support * size)
        & (top >= purity * np.maximum(claimed, 1))
        & (size >= min_px)
    )
    keep[0] = False
    return np.where(keep, best, 0)[fragments]


def close_edges(classes: np.ndarray, fillable: np.ndarray) -> np.ndarray:
    """Give an unclaimed ``fillable`` pixel the class of its 3x3 neighbours when they all agree.

    Pixels with no claimed neighbour, or neighbours of two classes, stay 0; so do pixels that
    are not ``fillable`` (depth steps, the table). One pass: edges one or two pixels wide close.

    Parameters
    ----------
    classes : (H, W) int >= 0
    fillable : (H, W) bool

    Returns
    -------
    (H, W) int
    """
    classes = np.asarray(classes)
    fillable = np.asarray(fillable, dtype=bool)
    if classes.shape != fillable.shape or classes.ndim != 2:
        raise ArgumentValueError(
            f"classes {classes.shape} and fillable {fillable.shape} must be equal 2-D shapes"
        )
    kernel = np.ones((3, 3), np.uint8)
    as_float = classes.astype(np.float32)
    high = cv2.dilate(as_float, kernel)
    # unclaimed pixels count as the largest value in the minimum, so they never win it
    low = cv2.erode(np.where(classes > 0, as_float, np.float32(np.inf)), kernel)
    fill = (classes == 0) & fillable & (high > 0) & (high == low)
    return np.where(fill, high.astype(classes.dtype), classes)


def vote_areas(
    classes: np.ndarray,
    rgb: np.ndarray,
    depth: np.ndarray,
    on_cloth: np.ndarray,
    config: SegmenterConfig,
    *,
    features: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Fragment votes on a class map (:func:`vote_fragments`), with its settings.

    With ``fragment_areas``, the kept fragments (voted cloth, or with ``cloth_from_depth``
    every fragment above the table) are areas; with ``fragment_join`` they are joined by
    ``features`` (:mod:`graphcloth.segment.joining`), ``fragment_fill_px`` gives the edge
    pixels next to an area its label, and ``fragment_between_px`` those with one area on both
    sides (:func:`~graphcloth.segment.edge_fills.fill_between`).

    Parameters
    ----------
    classes : (H, W) int, 0 = unclaimed, c + 1 = class c claimed
    rgb : (H, W, 3) uint8, depth : (H, W) float metres, on_cloth : (H, W) bool
    features : (D, h, w) patch features of the view (needed by ``fragment_join``)

    Returns
    -------
    areas : (H, W) int, the voted class map, one-pixel colour edges inside one class closed
    links : (H, W) float in [0.5, 1], at each pixel of a joined area the confidence in that
        area's weakest link (:func:`~graphcloth.segment.joining.link_confidence`); 1 elsewhere
    """
    # without depth steps the fragments are bounded by colour alone (depth_step_m = 0)
    step = config.depth_step_m if config.depth_step_m > 0 else float(np.ptp(depth)) + 1.0
    fragments, steps = cloth_fragments(
        rgb,
        depth,
        on_cloth,
        step_m=step,
        delta_e=float(config.fragment_delta_e),
        blur_px=config.fragment_blur_px,
    )
    if config.fragment_areas:
        # one class per fragment: the vote keeps the fragments that are cloth (or, from depth,
        # every fragment: the decoder's certainty is then only the areas' confidence)
        cloth = on_cloth if config.cloth_from_depth else classes > 0
        classes = np.where(cloth & (fragments > 0), fragments, 0)
    voted = vote_fragments(
        np.where(on_cloth, classes, 0),
        fragments,
        purity=config.fragment_purity,
        support=config.fragment_support,
        min_px=config.fragment_min_px,
    )
    if config.fragment_areas:
        if config.fragment_join is not None:
            if features is None:
                raise ArgumentValueError("fragment_join needs the view's patch features")
            pairs, share, counts, gaps = fragment_pairs(
                fragments, depth, step_m=step, reach_px=config.fragment_join_reach_px
            )
            kept = np.zeros(int(fragments.max(initial=0)) + 1, dtype=bool)
            kept[np.unique(voted[voted > 0])] = True
            textured = mixtures = None
            n, flat = len(kept), fragments.ravel()
            if config.fragment_texture_join is not None or config.fragment_texture_delta_e:
                density = edge_density(
                    rgb, on_cloth, delta_e=float(config.fragment_delta_e),
                    blur_px=config.fragment_blur_px,
                )  # fmt: skip
                textured = np.stack([
                    np.bincount(flat, weights=density.ravel(), minlength=n),
                    np.bincount(flat, minlength=n).astype(np.float64),
                ], axis=1)  # fmt: skip
            if config.fragment_texture_delta_e is not None:
                mix = local_colours(
                    cielab(rgb), on_cloth, radius_px=config.fragment_texture_radius_px
                )
                mixtures = fragment_colours(fragments, mix, n)[:, :3]
            moments = None
            if config.fragment_piece_px is not None:
                moments = colour_moments(fragments, cielab(rgb), n)
            group, weakest = join_fragments(
                pairs, share, counts, fragment_feature_sums(fragments, features), kept,
                min_similarity=config.fragment_join, max_step_share=config.fragment_join_step_share,
                gaps=gaps, fold_similarity=config.fragment_fold_join,
                fold_gap_m=config.fragment_fold_gap_m, textured=textured,
                texture_similarity=config.fragment_texture_join, mixtures=mixtures,
                mixture_delta_e=config.fragment_texture_delta_e,
                texture_density=config.fragment_texture_density,
                mixture_steps=config.fragment_texture_steps, colours=moments,
                piece_px=config.fragment_piece_px, piece_delta_e=config.fragment_piece_delta_e,
            )  # fmt: skip
            if config.fragment_period_delta_e is not None:
                own = moments[:, :4] if moments is not None else None
                if own is None:
                    own = fragment_colours(fragments, cielab(rgb), n)
                group, took = period_joins(
                    group, pairs, share, counts, own, kept, delta_e=config.fragment_period_delta_e,
                    contrast_delta_e=float(config.fragment_delta_e or 0.0),
                    min_share=config.fragment_period_share,
                    max_step_share=config.fragment_join_step_share,
                )  # fmt: skip
                # such a join counts as made at the joining's similarity, as a texture join
                weakest = np.where(took, np.minimum(weakest, config.fragment_join), weakest)
            voted = group[voted]
            sure = link_confidence(weakest, config.fragment_join)
        else:
            sure = np.ones(int(fragments.max(initial=0)) + 1)
        filled = fill_near(voted, on_cloth & ~steps, reach_px=config.fragment_fill_px)
        if config.fragment_between_px:
            filled = fill_between(filled, on_cloth & ~steps, reach_px=config.fragment_between_px)
        if config.fragment_step_fill:
            filled = fill_upper_edges(filled, depth, on_cloth & steps, step_m=step)
        if config.fragment_far_fill:
            filled = fill_lower_edges(
                filled, depth, cielab(rgb), on_cloth & steps, step_m=step,
                delta_e=float(config.fragment_delta_e),
            )  # fmt: skip
        return filled, sure[filled]
    closed = close_edges(voted, on_cloth if config.fragment_join_steps else on_cloth & ~steps)
    return closed, np.ones(closed.shape)
