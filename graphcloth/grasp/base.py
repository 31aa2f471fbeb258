"""The one interface of every grasp strategy: an area and a depth image in, ranked points out.

A strategy is a function ``strategy(area, depth, *, count=..., **options) -> GraspPoints``:

- ``area`` — bool ``(H, W)``, the pixels of one cloth area (one label of a segmentation);
- ``depth`` — float ``(H, W)``, metres along the camera's optical axis (smaller is nearer the
  camera, i.e. higher on a pile seen from above); NaN, inf and values <= 0 are invalid;
- the result — the area's grasp candidates, best first, each a pixel (x, y) of the area with a
  valid depth, its depth and its score (higher is better; its meaning is the strategy's).

Strategies work in pixel space and know no camera: the pick plan turns the chosen pixel and its
depth into a world point (:func:`planners.task.pick.pick_plan`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "GraspCandidate",
    "GraspError",
    "GraspPoints",
    "area_pixels",
    "check_area_depth",
    "rank_points",
    "valid_depth",
]


class GraspError(ValueError):
    """An area or depth image that gives no grasp point (empty, no valid depth, wrong shape)."""


@dataclass(frozen=True)
class GraspCandidate:
    """One grasp point.

    Attributes
    ----------
    xy : tuple of float
        Pixel (x, y) = (column, row).
    depth : float
        Depth at the pixel, metres.
    score : float
        The strategy's score, higher is better.
    strategy : str
        Name of the strategy that proposed it.
    """

    xy: tuple[float, float]
    depth: float
    score: float
    strategy: str


@dataclass(frozen=True)
class GraspPoints:
    """Ranked grasp candidates of one area, best first.

    Attributes
    ----------
    candidates : tuple of GraspCandidate
        At least one candidate, in decreasing score.
    strategy : str
        Name of the strategy.
    """

    candidates: tuple[GraspCandidate, ...]
    strategy: str

    def __post_init__(self) -> None:
        if not self.candidates:
            raise GraspError(f"strategy {self.strategy!r} gave no grasp candidate")

    @property
    def best(self) -> GraspCandidate:
        """The top-ranked candidate."""
        return self.candidates[0]

    def __len__(self) -> int:
        return len(self.candidates)


def valid_depth(depth: np.ndarray) -> np.ndarray:
    """Bool ``(H, W)``: depth finite and positive."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth) & (depth > 0.0)


def check_area_depth(area: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Validate an area and a depth image; return them as bool and float32 arrays.

    Parameters
    ----------
    area : array_like of bool, shape (H, W)
    depth : array_like of float, shape (H, W)
        Metres.

    Returns
    -------
    area : np.ndarray of bool, shape (H, W)
    depth : np.ndarray of float32, shape (H, W)

    Raises
    ------
    GraspError
        Not 2-D, shapes differ, area not boolean, area empty, or no valid depth in the area.
    """
    area = np.asarray(area)
    depth = np.asarray(depth)
    if area.ndim != 2 or depth.ndim != 2:
        raise GraspError(
            f"area and depth must be 2-D (H, W), got shapes {area.shape} and {depth.shape}"
        )
    if area.shape != depth.shape:
        raise GraspError(f"area shape {area.shape} differs from depth shape {depth.shape}")
    if area.dtype != bool:
        raise GraspError(f"area must be a bool mask, got dtype {area.dtype}")
    if not np.issubdtype(depth.dtype, np.floating):
        raise GraspError(f"depth must be float metres, got dtype {depth.dtype}")
    if not area.any():
        raise GraspError("the area is empty")
    depth = depth.astype(np.float32, copy=False)
    if not valid_depth(depth)[area].any():
        raise GraspError("no pixel of the area has a valid depth (finite and > 0 m)")
    return area, depth


def rank_points(
    xy: np.ndarray,
    scores: np.ndarray,
    depth: np.ndarray,
    strategy: str,
    *,
    count: int,
    separation: float,
) -> GraspPoints:
    """The ``count`` best-scoring points, each at least ``separation`` px from those before it.

    Parameters
    ----------
    xy : np.ndarray, shape (N, 2)
        Candidate pixels (x, y).
    scores : np.ndarray, shape (N,)
        Higher is better; non-finite scores are not candidates.
    depth : np.ndarray, shape (H, W)
        Depth image, metres, read at the chosen pixels.
    strategy : str
        Name stored on each candidate.
    count : int
        At most this many candidates (>= 1).
    separation : float
        Pixels; greedy non-maximum suppression so that the ranking is not one blob.

    Returns
    -------
    GraspPoints
    """
    if count < 1:
        raise GraspError(f"count must be >= 1, got {count}")
    if separation < 0:
        raise GraspError(f"separation must be >= 0 px, got {separation}")
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    scores = np.asarray(scores, dtype=np.float64).reshape(-1)
    finite = np.isfinite(scores)
    xy, scores = xy[finite], scores[finite]
    # Stable sort on (-score, y, x): ties broken by position, so the result is deterministic.
    order = np.lexsort((xy[:, 0], xy[:, 1], -scores))
    chosen: list[int] = []
    for index in order:
        if len(chosen) == count:
            break
        if chosen and np.min(np.linalg.norm(xy[chosen] - xy[index], axis=1)) < separation:
            continue
        chosen.append(int(index))
    candidates = tuple(
        GraspCandidate(
            xy=(float(xy[i, 0]), float(xy[i, 1])),
            depth=float(depth[int(round(xy[i, 1])), int(round(xy[i, 0]))]),
            score=float(scores[i]),
            strategy=strategy,
        )
        for i in chosen
    )
    return GraspPoints(candidates=candidates, strategy=strategy)


def area_pixels(area: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """``(N, 2)`` float pixels (x, y) of the area with a valid depth, in row-major order."""
    rows, cols = np.nonzero(area & valid_depth(depth))
    return np.stack([cols, rows], axis=1).astype(np.float64)
