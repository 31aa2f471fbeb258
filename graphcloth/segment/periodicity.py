"""Where the colour edges repeat at one spacing: a striped or checked fabric, whatever its period.

The dense joins of :func:`~graphcloth.segment.joining.join_fragments` take a patterned fabric
by its colour-edge density (:func:`~graphcloth.segment.regions.edge_density`: at least 0.4 of
the pixels within 5 px are edges). A stripe 15 px wide has its two edges 15 px apart, and the
density over it stays under that (on the tuning scenes striped items were 35 % covered against
74 % for plain ones). :func:`periodic_edges` tests the period instead of the density: along a
pixel's row or column, within ``radius_px``, the edges start (rising transitions) at least
``least`` times, spread over the window like a comb, at gaps of one length (their coefficient
of variation at most ``max_gap_cv``): the dominant frequency of the colour profile across the
piece. A plain item's outline, a seam or a few bunched wrinkles do not pass.
"""

from __future__ import annotations

import cv2
import numpy as np

from robots.checks import ArgumentValueError, check_integer, check_number

#: the test's settings, chosen on the tuning scenes (README, segmentation): windows of 49 px,
#: at least three edges, spread over at least half a uniform comb's variance, gaps within 30 %
RADIUS_PX, LEAST_EDGES, SPREAD, MAX_GAP_CV = 24, 3, 0.5, 0.3


def periodic_edges(
    edges: np.ndarray,
    *,
    radius_px: int = RADIUS_PX,
    least: int = LEAST_EDGES,
    spread: float = SPREAD,
    max_gap_cv: float = MAX_GAP_CV,
) -> np.ndarray:
    """1 where the colour edges along the pixel's row or column repeat at one spacing.

    Parameters
    ----------
    edges : (H, W) bool, colour edges (:func:`~graphcloth.segment.regions.colour_edges`, on
        the cloth)
    radius_px : int >= 1, half the window along the row or column, pixels
    least : int >= 2, least edges starting in the window
    spread : float in [0, 1], least variance of their positions, as a share of a uniform
        spread's over the window (``(2 radius + 1)^2 / 12``)
    max_gap_cv : float >= 0, most coefficient of variation of the gaps between consecutive
        edge starts in the window

    Returns
    -------
    (H, W) float32, 1 or 0
    """
    edges = np.asarray(edges, dtype=bool)
    if edges.ndim != 2:
        raise ArgumentValueError(f"edges must be (H, W), got {edges.shape}")
    check_integer(radius_px, "radius_px", minimum=1)
    check_integer(least, "least", minimum=2)
    check_number(spread, "spread", minimum=0.0, maximum=1.0)
    check_number(max_gap_cv, "max_gap_cv", minimum=0.0)
    side = 2 * radius_px + 1
    uniform = side**2 / 12.0
    box = {"ddepth": -1, "ksize": (side, 1), "normalize": False, "borderType": cv2.BORDER_CONSTANT}
    found = np.zeros(edges.shape, np.float32)
    for transposed in (False, True):
        line = np.ascontiguousarray(edges.T if transposed else edges)
        height, width = line.shape
        start = line & ~np.pad(line, ((0, 0), (1, 0)))[:, :-1]
        position = np.broadcast_to(np.arange(width, dtype=np.float32), (height, width))
        # each start's gap to the next start on its line (the last start has none)
        starts_at = np.where(start, position, np.inf)
        after = np.minimum.accumulate(starts_at[:, ::-1], axis=1)[:, ::-1]
        following = np.concatenate([after[:, 1:], np.full((height, 1), np.inf)], axis=1)
        has_gap = start & np.isfinite(following)
        gap = np.where(has_gap, following - position, 0.0).astype(np.float32)
        weight = start.astype(np.float32)
        count = cv2.boxFilter(weight, **box)
        mean = cv2.boxFilter(weight * position, **box) / np.maximum(count, 1.0)
        variance = cv2.boxFilter(weight * position**2, **box) / np.maximum(count, 1.0) - mean**2
        gaps = cv2.boxFilter(has_gap.astype(np.float32), **box)
        gap_mean = cv2.boxFilter(gap, **box) / np.maximum(gaps, 1.0)
        gap_square = cv2.boxFilter(gap**2, **box) / np.maximum(gaps, 1.0)
        gap_cv = np.sqrt(np.maximum(gap_square - gap_mean**2, 0.0)) / np.maximum(gap_mean, 1e-6)
        regular = (
            (count >= least)
            & (variance >= spread * uniform)
            & (gaps >= least - 1)
            & (gap_cv <= max_gap_cv)
        )
        regular = regular.astype(np.float32)
        found = np.maximum(found, regular.T if transposed else regular)
    return found
