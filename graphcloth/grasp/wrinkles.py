"""Wrinkle grasp points: the depth window most like a Gaussian wrinkle cross-section.

The reference study models a wrinkle's cross-section as a Gaussian ``f(p)`` with mean 0 and
standard deviation ``sigma``, sampled at ``p_j = (j - 8) D`` for a 17-sample window (step ``D``).
Along a sampled curve each point has a normal; its *neighbourhood similarity*
``s_i = cos(n_i, n_{i-1}) + cos(n_i, n_{i+1})`` is large on straight stretches and drops where the
curve bends. The model's sequence ``F(sigma, D) = (s_1, ..., s_15)`` is compared (cosine
similarity) with the same sequence of every 17-pixel window of the area's height profile; the
centre of the most similar window is the grasp point. The study slid horizontal windows only;
``orientations_deg`` adds others (a ridge running across the image has no horizontal bump).

How a depth window becomes a curve (the study leaves it open; chosen here so that the match is
on shape, not size): heights are ``-depth``, min-max normalised to [0, 1] within the window, and
the model's samples likewise; both curves use the abscissa step ``D``. A window whose depth
range is under ``min_relief`` metres is flat cloth or noise and is not a candidate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import map_coordinates

from graphcloth.grasp.base import (
    GraspError,
    GraspPoints,
    area_pixels,
    check_area_depth,
    rank_points,
    valid_depth,
)

__all__ = [
    "REFERENCE_SIGMA",
    "REFERENCE_STEP",
    "WINDOW",
    "WrinkleFit",
    "WrinkleScores",
    "fit_wrinkle_model",
    "gaussian_profile",
    "grasp_wrinkles",
    "neighbourhood_similarity",
    "wrinkle_feature",
    "wrinkle_scores",
]

#: Window length in pixels (and samples of the model curve), as in the reference study.
WINDOW = 17
#: The study's best (sigma, D) from its grid search.
REFERENCE_SIGMA = 0.25
REFERENCE_STEP = 0.1


def gaussian_profile(sigma: float, step: float, *, length: int = WINDOW) -> np.ndarray:
    """Samples of the Gaussian cross-section ``f(p) = exp(-p^2 / 2 sigma^2) / (sigma sqrt(2 pi))``.

    Parameters
    ----------
    sigma : float
        Standard deviation (> 0), in the model's abscissa units.
    step : float
        Sampling step ``D`` (> 0), same units; samples at ``p_j = (j - (length - 1) / 2) D``.
    length : int
        Number of samples (odd, >= 3; default 17).

    Returns
    -------
    np.ndarray, shape (length,)
    """
    if sigma <= 0 or step <= 0:
        raise GraspError(f"sigma and step must be > 0, got sigma={sigma}, step={step}")
    if length < 3 or length % 2 == 0:
        raise GraspError(f"length must be odd and >= 3, got {length}")
    p = (np.arange(length) - (length - 1) / 2) * step
    return np.exp(-(p**2) / (2 * sigma**2)) / (sigma * np.sqrt(2 * np.pi))


def neighbourhood_similarity(heights: np.ndarray, step: float) -> np.ndarray:
    """Neighbourhood cosine similarities ``s_i`` of curves ``(j * step, heights[..., j])``.

    Parameters
    ----------
    heights : np.ndarray, shape (..., L)
        Curve heights, L >= 3 samples along the last axis.
    step : float
        Abscissa step between samples (> 0).

    Returns
    -------
    np.ndarray, shape (..., L - 2)
        ``s_i = cos(n_i, n_{i-1}) + cos(n_i, n_{i+1})`` for the inner samples, in [-2, 2].
    """
    heights = np.asarray(heights)
    # float32 windows stay float32 (the bulk of the work); anything else is computed in float64.
    slope = np.gradient(
        heights if heights.dtype == np.float32 else heights.astype(float), step, axis=-1
    )
    # Normal of (1, g) is (-g, 1) / sqrt(1 + g^2): cos between neighbours in closed form.
    norm = np.sqrt(1.0 + slope**2)
    cos_next = (slope[..., :-1] * slope[..., 1:] + 1.0) / (norm[..., :-1] * norm[..., 1:])
    return cos_next[..., :-1] + cos_next[..., 1:]


def _normalise(heights: np.ndarray) -> np.ndarray:
    low = heights.min(axis=-1, keepdims=True)
    span = heights.max(axis=-1, keepdims=True) - low
    return (heights - low) / np.where(span > 0, span, 1.0)


def wrinkle_feature(sigma: float, step: float, *, length: int = WINDOW) -> np.ndarray:
    """The model sequence ``F(sigma, D)``: shape ``(length - 2,)``."""
    return neighbourhood_similarity(_normalise(gaussian_profile(sigma, step, length=length)), step)


def _similarity(sequences: np.ndarray, feature: np.ndarray, centred: bool) -> np.ndarray:
    if centred:
        sequences = sequences - sequences.mean(axis=-1, keepdims=True)
        feature = feature - feature.mean()
    dot = sequences @ feature
    norms = np.linalg.norm(sequences, axis=-1) * np.linalg.norm(feature)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norms > 0, dot / norms, -np.inf)


def _window_heights(
    masked: np.ndarray, xy: np.ndarray, angle_deg: float, min_relief: float, length: int
) -> tuple[np.ndarray, np.ndarray]:
    """Normalised heights ``(M, length)`` of the candidate windows centred at ``xy`` ``(N, 2)``,
    and which of the N windows they are (bool ``(N,)``).

    ``masked`` is the depth with NaN outside the area and at invalid pixels, so that a window
    is a candidate only if all its samples (and, off the axes, their bilinear neighbours) lie in
    the area.
    """
    offsets = np.arange(length) - (length - 1) / 2
    angle = np.radians(angle_deg)
    dx, dy = offsets * np.cos(angle), offsets * np.sin(angle)
    if np.allclose(dx, np.round(dx)) and np.allclose(dy, np.round(dy)):
        # Along the image axes the samples are pixels: index them, no interpolation.
        pad = (length - 1) // 2
        padded = np.pad(masked, pad, constant_values=np.nan)
        cols = xy[:, :1].astype(int) + pad + np.round(dx).astype(int)
        rows = xy[:, 1:].astype(int) + pad + np.round(dy).astype(int)
        samples = padded[rows, cols]
    else:
        cols, rows = xy[:, :1] + dx, xy[:, 1:] + dy
        coords = np.stack([rows.ravel(), cols.ravel()])
        samples = map_coordinates(masked, coords, order=1, mode="constant", cval=np.nan)
        samples = samples.reshape(rows.shape)
    ok = np.isfinite(samples).all(axis=1)
    samples = samples[ok]
    relief = samples.max(axis=1) - samples.min(axis=1)
    ok[ok] = relief >= min_relief
    return _normalise(-samples[relief >= min_relief]), ok


def _masked_depth(area: np.ndarray, depth: np.ndarray) -> np.ndarray:
    return np.where(area & valid_depth(depth), depth, np.nan).astype(np.float32)


@dataclass(frozen=True)
class WrinkleScores:
    """Per-pixel wrinkle similarity of an area.

    Attributes
    ----------
    score : np.ndarray of float64, shape (H, W)
        Best similarity over the orientations of the window centred at each pixel; ``-inf``
        where no window is a candidate (outside the area, invalid depth, flat, or cut by the
        area's edge).
    orientation_deg : np.ndarray of float64, shape (H, W)
        Orientation of the best window, degrees (NaN where ``score`` is ``-inf``).
    """

    score: np.ndarray
    orientation_deg: np.ndarray


def wrinkle_scores(
    area: np.ndarray,
    depth: np.ndarray,
    *,
    sigma: float = REFERENCE_SIGMA,
    step: float = REFERENCE_STEP,
    orientations_deg: Sequence[float] = (0.0,),
    min_relief: float = 0.003,
    centred: bool = False,
) -> WrinkleScores:
    """Similarity to ``F(sigma, D)`` of the window centred at every pixel of the area.

    Parameters
    ----------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float, shape (H, W)
        Metres.
    sigma, step : float
        The model's Gaussian standard deviation and sampling step ``D`` (study: 0.25, 0.1).
    orientations_deg : sequence of float
        Window directions, degrees from the image x axis towards +y (rows grow downwards);
        ``(0,)`` (horizontal only) is the study's.
    min_relief : float
        Metres; windows whose depth range is smaller are not candidates (default 3 mm).
    centred : bool
        Subtract each sequence's mean before the cosine (a Pearson correlation). The study's
        plain cosine (default ``False``) is close to 1 for any window, since every ``s_i`` is
        near 2; centring spreads the scores.

    Returns
    -------
    WrinkleScores
    """
    area, depth = check_area_depth(area, depth)
    if not orientations_deg:
        raise GraspError("orientations_deg must name at least one window direction")
    if min_relief < 0:
        raise GraspError(f"min_relief must be >= 0 m, got {min_relief}")
    xy = area_pixels(area, depth)
    masked = _masked_depth(area, depth)
    feature = wrinkle_feature(sigma, step)
    similarity = np.full((len(xy), len(orientations_deg)), -np.inf)
    for k, angle in enumerate(orientations_deg):
        heights, ok = _window_heights(masked, xy, angle, min_relief, WINDOW)
        sequences = neighbourhood_similarity(heights, step)
        similarity[ok, k] = _similarity(sequences, feature, centred)
    best = similarity.argmax(axis=1)
    rows, cols = xy[:, 1].astype(int), xy[:, 0].astype(int)
    score = np.full(depth.shape, -np.inf)
    orientation = np.full(depth.shape, np.nan)
    best_score = similarity[np.arange(len(best)), best]
    score[rows, cols] = best_score
    angles = np.asarray(orientations_deg, dtype=np.float64)[best]
    orientation[rows, cols] = np.where(np.isfinite(best_score), angles, np.nan)
    return WrinkleScores(score=score, orientation_deg=orientation)


def grasp_wrinkles(
    area: np.ndarray,
    depth: np.ndarray,
    *,
    sigma: float = REFERENCE_SIGMA,
    step: float = REFERENCE_STEP,
    orientations_deg: Sequence[float] = (0.0,),
    min_relief: float = 0.003,
    centred: bool = False,
    count: int = 5,
    separation: float = 5.0,
) -> GraspPoints:
    """Grasp at the centres of the windows most similar to the wrinkle model.

    Parameters are those of :func:`wrinkle_scores`, and

    count : int
        At most this many candidates (default 5).
    separation : float
        Minimum distance between ranked candidates, pixels (default 5).

    Returns
    -------
    GraspPoints
        Score = the window's similarity to ``F(sigma, D)``.

    Raises
    ------
    GraspError
        No window of the area is a candidate (all flat, or the area is narrower than the window).
    """
    scores = wrinkle_scores(
        area,
        depth,
        sigma=sigma,
        step=step,
        orientations_deg=orientations_deg,
        min_relief=min_relief,
        centred=centred,
    )
    rows, cols = np.nonzero(np.isfinite(scores.score))
    if rows.size == 0:
        raise GraspError(
            f"no {WINDOW}-pixel window lies inside the area with a depth relief >= {min_relief} m"
        )
    xy = np.stack([cols, rows], axis=1).astype(np.float64)
    _, depth = check_area_depth(area, depth)
    return rank_points(
        xy, scores.score[rows, cols], depth, "wrinkles", count=count, separation=separation
    )


@dataclass(frozen=True)
class WrinkleFit:
    """Result of :func:`fit_wrinkle_model`.

    Attributes
    ----------
    sigma, step : float
        The (sigma, D) of the highest mean similarity.
    sigmas, steps : np.ndarray
        The grid searched.
    mean_similarity : np.ndarray, shape (len(sigmas), len(steps))
        Mean over the areas used of each area's best window similarity.
    areas_used : int
        Areas with at least one candidate window (the others cannot score any model).
    """

    sigma: float
    step: float
    sigmas: np.ndarray
    steps: np.ndarray
    mean_similarity: np.ndarray
    areas_used: int


def fit_wrinkle_model(
    depths: Sequence[np.ndarray],
    areas: Sequence[np.ndarray],
    *,
    sigmas: Sequence[float] = (0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5),
    steps: Sequence[float] = (0.025, 0.05, 0.1, 0.15, 0.2),
    orientations_deg: Sequence[float] = (0.0,),
    min_relief: float = 0.003,
    centred: bool = False,
) -> WrinkleFit:
    """Grid search over (sigma, D) maximising the mean best-window similarity, as the study did.

    Parameters
    ----------
    depths : sequence of np.ndarray, each shape (H, W)
        Depth images, metres (one per area; the same image may be passed for several areas).
    areas : sequence of np.ndarray of bool, each shape (H, W)
        The training areas, paired with ``depths``.
    sigmas, steps : sequence of float
        The grid (model units).
    orientations_deg, min_relief, centred
        As in :func:`wrinkle_scores`.

    Returns
    -------
    WrinkleFit

    Raises
    ------
    GraspError
        No area, lengths differ, or no area has a candidate window.

    Notes
    -----
    With the plain cosine (``centred=False``) this objective grows as the model flattens: a
    wide Gaussian's sequence tends to the constant 2 that nearly flat windows also give, and
    every area has some such window. On rendered piles it peaks at the grid's largest sigma (it
    went on rising to sigma = 4, D = 0.4); the centred cosine has an optimum inside the grid.
    """
    if len(depths) != len(areas):
        raise GraspError(f"{len(depths)} depth images for {len(areas)} areas")
    if not areas:
        raise GraspError("no training area given")
    sigmas_arr = np.asarray(sigmas, dtype=np.float64)
    steps_arr = np.asarray(steps, dtype=np.float64)
    best = np.full((len(areas), len(sigmas_arr), len(steps_arr)), np.nan)
    for a, (depth, area) in enumerate(zip(depths, areas, strict=True)):
        area, depth = check_area_depth(area, depth)
        xy, masked = area_pixels(area, depth), _masked_depth(area, depth)
        heights = np.concatenate(  # (M, WINDOW): every candidate window, all orientations
            [
                _window_heights(masked, xy, angle, min_relief, WINDOW)[0]
                for angle in orientations_deg
            ]
        )
        if heights.shape[0] == 0:
            continue
        for j, step in enumerate(steps_arr):
            sequences = neighbourhood_similarity(heights, step)
            for i, sigma in enumerate(sigmas_arr):
                feature = wrinkle_feature(sigma, step)
                best[a, i, j] = _similarity(sequences, feature, centred).max()
    used = ~np.isnan(best[:, 0, 0])
    if not used.any():
        raise GraspError(f"no training area has a window with relief >= {min_relief} m")
    mean = best[used].mean(axis=0)
    i, j = np.unravel_index(np.argmax(mean), mean.shape)
    return WrinkleFit(
        sigma=float(sigmas_arr[i]),
        step=float(steps_arr[j]),
        sigmas=sigmas_arr,
        steps=steps_arr,
        mean_similarity=mean,
        areas_used=int(used.sum()),
    )
