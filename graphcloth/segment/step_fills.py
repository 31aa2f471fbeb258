"""A depth step's two sides given to the areas of their own layers.

Both sides of a depth step are step pixels (:func:`~graphcloth.segment.refine.depth_steps`) and
no fragment (:func:`~graphcloth.segment.regions.cloth_fragments`): the nearer side is the upper
item's occluding edge, the farther side the lower item's pixels beside it.
:func:`fill_upper_edges` gives the nearer side its own layer's area; :func:`fill_lower_edges`
the farther side, where its colour is that layer's and not the item's on top.
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError, check_number


def fill_upper_edges(
    labels: np.ndarray, depth: np.ndarray, fillable: np.ndarray, *, step_m: float
) -> np.ndarray:
    """Unlabelled ``fillable`` pixels on a step's nearer side take their own layer's label.

    Both sides of a depth step are step pixels (:func:`~graphcloth.segment.refine.depth_steps`).
    The nearer side is the upper item's occluding edge: on the tuning scenes 83 % of those
    pixels are the item of their own depth. Each such pixel — one with no 4-neighbour nearer
    the camera by more than ``step_m`` — takes the label of the labelled 4-neighbour whose
    depth is closest to its own, if within ``step_m`` (its own layer). The farther side stays
    0: 20 % of its pixels are not the item of their own depth (one item's folds, or the item
    on top, whose rendered outline can run a pixel beyond the depth's step), and where the
    item on top has no area of its own, filling them made a
    neighbour's area touch it by a few pixels, which the one-to-one matching scores as that
    item's area at FDR ~0.99 (tuning scenes, ours' model: 1.86 % mFDR against 0.35 % with the
    farther side left at 0). One pass.

    Parameters
    ----------
    labels : (H, W) int >= 0, 0 = unlabelled
    depth : (H, W) float, metres
    fillable : (H, W) bool (e.g. the depth-step pixels on the cloth)
    step_m : float > 0, metres

    Returns
    -------
    (H, W) int
    """
    labels, fillable = np.asarray(labels), np.asarray(fillable, dtype=bool)
    depth = np.asarray(depth, dtype=np.float64)
    if labels.shape != fillable.shape or labels.shape != depth.shape or labels.ndim != 2:
        raise ArgumentValueError(
            f"labels {labels.shape}, depth {depth.shape} and fillable {fillable.shape} must be "
            "equal 2-D shapes"
        )
    check_number(step_m, "step_m", minimum=0.0, low_open=True)
    best = np.full(labels.shape, np.inf)
    taken = np.zeros_like(labels)
    lower = np.zeros(labels.shape, dtype=bool)
    padded_labels = np.pad(labels, 1)
    padded_depth = np.pad(depth, 1, constant_values=np.inf)
    height, width = labels.shape
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        other = padded_labels[1 + dy : 1 + dy + height, 1 + dx : 1 + dx + width]
        nearer = depth - padded_depth[1 + dy : 1 + dy + height, 1 + dx : 1 + dx + width]
        gap = np.abs(nearer)
        closer = (other > 0) & (gap <= step_m) & (gap < best)
        best = np.where(closer, gap, best)
        taken = np.where(closer, other, taken)
        lower |= nearer > step_m
    return np.where((labels == 0) & fillable & (taken > 0) & ~lower, taken, labels)


def fill_lower_edges(
    labels: np.ndarray,
    depth: np.ndarray,
    lab: np.ndarray,
    fillable: np.ndarray,
    *,
    step_m: float,
    delta_e: float,
) -> np.ndarray:
    """Unlabelled ``fillable`` pixels on a step's farther side take their own layer's label
    where their colour says they are that layer's: a farther-side pixel (with a 4-neighbour
    nearer the camera by more than ``step_m``) takes the label of its own layer's labelled
    4-neighbour (depth within ``step_m``, the closest depth) when its colour is within
    ``delta_e`` of that neighbour's *and* closer to it than to every nearer neighbour's. Without
    the colour test a fifth of these pixels are the item on top, whose rendered outline runs a
    pixel beyond the depth's step (tuning scenes, ours' model: 0.43 % mFDR against 0.34 %); with
    it, coverage 60.4 % against 58.9 % at the same 0.34 % (:func:`fill_upper_edges` fills the
    nearer side first). One pass.

    Parameters
    ----------
    labels : (H, W) int >= 0, 0 = unlabelled
    depth : (H, W) float, metres
    lab : (H, W, 3) float, the view in CIE Lab (L in 0..100)
    fillable : (H, W) bool (e.g. the depth-step pixels on the cloth)
    step_m : float > 0, metres; delta_e : float > 0, CIE76 colour difference

    Returns
    -------
    (H, W) int
    """
    labels, fillable = np.asarray(labels), np.asarray(fillable, dtype=bool)
    depth, lab = np.asarray(depth, dtype=np.float64), np.asarray(lab, dtype=np.float64)
    if labels.ndim != 2 or not labels.shape == fillable.shape == depth.shape == lab.shape[:2]:
        raise ArgumentValueError(
            f"labels {labels.shape}, depth {depth.shape}, lab {lab.shape} and fillable "
            f"{fillable.shape} must share one 2-D shape"
        )
    if lab.ndim != 3 or lab.shape[2] != 3:
        raise ArgumentValueError(f"lab must be (H, W, 3), got {lab.shape}")
    check_number(step_m, "step_m", minimum=0.0, low_open=True)
    check_number(delta_e, "delta_e", minimum=0.0, low_open=True)
    # only the unlabelled fillable pixels can change: the neighbours are looked up at those
    rows, cols = np.nonzero((labels == 0) & fillable)
    padded_labels, padded_depth = np.pad(labels, 1), np.pad(depth, 1, constant_values=np.inf)
    padded_lab = np.pad(lab, ((1, 1), (1, 1), (0, 0)))
    here, colour_here = depth[rows, cols], lab[rows, cols]
    best, own_colour = np.full(len(rows), np.inf), np.full(len(rows), np.inf)
    upper_colour = np.full(len(rows), np.inf)
    taken = np.zeros(len(rows), dtype=labels.dtype)
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        r, c = rows + 1 + dy, cols + 1 + dx
        other, nearer = padded_labels[r, c], here - padded_depth[r, c]
        colour = np.sqrt(((colour_here - padded_lab[r, c]) ** 2).sum(axis=1))
        closer = (other > 0) & (np.abs(nearer) <= step_m) & (np.abs(nearer) < best)
        best = np.where(closer, np.abs(nearer), best)
        taken, own_colour = np.where(closer, other, taken), np.where(closer, colour, own_colour)
        upper_colour = np.where(nearer > step_m, np.minimum(upper_colour, colour), upper_colour)
    lower = np.isfinite(upper_colour)
    fill = (taken > 0) & lower & (own_colour <= delta_e) & (own_colour < upper_colour)
    out = labels.copy()
    out[rows[fill], cols[fill]] = taken[fill]
    return out
