"""Grasp points for every area of a segmentation's label image, with one named strategy."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from graphcloth.grasp.base import GraspError, GraspPoints
from graphcloth.grasp.chamfer import grasp_chamfer
from graphcloth.grasp.filter_chain import grasp_filter_chain
from graphcloth.grasp.simple import grasp_centroid, grasp_highest
from graphcloth.grasp.wrinkles import grasp_wrinkles

__all__ = ["STRATEGIES", "grasp_areas"]

#: Every strategy by name; each is ``f(area, depth, *, count, separation, **options)``.
STRATEGIES: dict[str, Callable[..., GraspPoints]] = {
    "wrinkles": grasp_wrinkles,
    "chamfer": grasp_chamfer,
    "filter_chain": grasp_filter_chain,
    "centroid": grasp_centroid,
    "highest": grasp_highest,
}


def grasp_areas(
    labels: np.ndarray,
    depth: np.ndarray,
    *,
    strategy: str = "wrinkles",
    min_pixels: int = 1,
    failed: Sequence[tuple[float, float]] = (),
    **options: object,
) -> dict[int, GraspPoints]:
    """Ranked grasp points of each area (label 1..K) of a label image.

    Parameters
    ----------
    labels : np.ndarray of int, shape (H, W)
        0 = not cloth (or not sure), 1..K = cloth areas, as :mod:`graphcloth.segment` gives.
    depth : np.ndarray of float, shape (H, W)
        Metres.
    strategy : str
        A key of :data:`STRATEGIES` (default ``"wrinkles"``, the reference).
    min_pixels : int
        Areas with fewer pixels are left out of the result (default 1: none left out).
    failed : sequence of (x, y)
        Recently failed grasp pixels; passed to the filter chain (ignored by the others).
    **options
        Keyword options of the strategy. For ``"filter_chain"``, ``others`` defaults to the
        union of the other areas.

    Returns
    -------
    dict of int to GraspPoints
        By area label, ascending.

    Raises
    ------
    GraspError
        Unknown strategy, labels not integer or not of depth's shape, no area at all, or an
        area the strategy finds no point in (the message names the area).
    """
    if strategy not in STRATEGIES:
        raise GraspError(f"unknown grasp strategy {strategy!r}; choose from {sorted(STRATEGIES)}")
    labels = np.asarray(labels)
    if not np.issubdtype(labels.dtype, np.integer):
        raise GraspError(f"labels must be an integer image, got dtype {labels.dtype}")
    if labels.shape != np.shape(depth):
        raise GraspError(f"labels shape {labels.shape} differs from depth shape {np.shape(depth)}")
    ids = [int(k) for k in np.unique(labels) if k > 0]
    if not ids:
        raise GraspError("the label image has no area (no label > 0)")
    function = STRATEGIES[strategy]
    result: dict[int, GraspPoints] = {}
    for k in ids:
        area = labels == k
        if area.sum() < min_pixels:
            continue
        extra: dict[str, object] = {}
        if strategy == "filter_chain":
            extra = {"others": (labels > 0) & ~area, "failed": failed}
        try:
            result[k] = function(area, depth, **{**extra, **options})
        except GraspError as error:
            raise GraspError(f"area {k}: {error}") from error
    return result
