"""A fold checked in the view after it settled: where its flap's far end lies (the closed loop).

A fold lays its flap on the garment as a new layer: seen from above, the surface there rises by
about one layer (two collision radii of the cloth, 6 mm) over the view the step was planned
on, where that view saw the garment too. The fold turns its part over about the fold line,
so the picked node, the part's point farthest from that line, ends as the new layer's far
end along the fold's direction (where it lies flat; a node left at the top of the crease's
arch lies short of it). Where that far end lies farther than ``FoldConfig.correct_radius``
from the place target, and nearer than :data:`NOT_THE_NODE_M`, the fold episode grasps the
flap's top layer there and drags it onto the target once more
(:mod:`graphcloth.pipeline.folding`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from graphcloth.pipeline.perception import Observation
from robots.checks import ArgumentValueError

__all__ = ["CORRIDOR_M", "LAYER_RISE_M", "NOT_THE_NODE_M", "OPENING_PX", "FlapEnd", "flap_end"]

#: A garment pixel whose surface rose at least this much since the step's view lies under a
#: new layer, metres: half a layer (a layer is two of the cloth's 3 mm collision radii), so
#: that the cloth's own wrinkles (under 2 mm seen on a settled garment) do not count.
LAYER_RISE_M = 0.003

#: The new layer is opened by this many 3 x 3 erosions and dilations, pixels: a pixel at the
#: garment's edge, garment in both masks but table in one depth, rises a whole layer alone.
OPENING_PX = 1

#: A far end seen this far from its place target, metres, is taken for another part than the
#: node and left alone: the reference episode's (short sleeve top, tuning seed 0) hem folds
#: saw theirs 8.5 and 13 cm off, with the node 1.7 and 8.2 cm off; its sleeve fold that
#: overshot by 5.7 cm saw the node's own place (0.1 cm from it). The spring-back misses of
#: the tuning seeds 0-9 end 3.1-16 cm off, 17 of 22 within 6 cm.
NOT_THE_NODE_M = 0.07

#: Only the new layer within this horizontal distance of the line from the pick through the
#: place counts, metres: the flap of this fold, not a garment corner it pulled along.
CORRIDOR_M = 0.06


@dataclass(frozen=True)
class FlapEnd:
    """Where the view after a fold sees its flap's far end.

    Attributes
    ----------
    point : np.ndarray, shape (3,)
        World point of the far end's surface, metres.
    pixel : (float, float)
        Its pixel (column, row) in the view after the fold.
    """

    point: np.ndarray
    pixel: tuple[float, float]


def flap_end(
    before: Observation, after: Observation, pick: np.ndarray, place: np.ndarray
) -> FlapEnd | None:
    """The far end, along the fold, of the layer a fold laid down (None: no new layer seen).

    Parameters
    ----------
    before, after : Observation
        The views the fold was planned on and after it settled (same camera).
    pick, place : array_like, shape (3,)
        The fold's pick and place targets, world metres.

    Returns
    -------
    FlapEnd or None
        The pixel of the garment in both views whose surface rose at least
        :data:`LAYER_RISE_M` (a garment that slid onto bare table rises as much at its edge;
        specks removed, :data:`OPENING_PX`), within :data:`CORRIDOR_M` of the line from
        ``pick`` through ``place``, beyond ``pick`` and farthest along it.
    """
    if before.depth.shape != after.depth.shape:
        raise ArgumentValueError(
            f"the views differ in size: {before.depth.shape} and {after.depth.shape}"
        )
    pick, place = np.asarray(pick, float), np.asarray(place, float)
    direction = place[:2] - pick[:2]
    length = float(np.hypot(*direction))
    if length == 0.0:
        raise ArgumentValueError("the pick and the place coincide: a fold has no direction")
    direction /= length
    seen = after.camera.depth_to_points(after.depth)
    rise = seen[..., 2] - before.camera.depth_to_points(before.depth)[..., 2]
    offset = seen[..., :2] - pick[:2]
    along = offset @ direction
    across = np.abs(offset @ np.array([-direction[1], direction[0]]))
    with np.errstate(invalid="ignore"):
        new = before.mask & after.mask & (rise >= LAYER_RISE_M)
        new &= (across <= CORRIDOR_M) & (along > 0.0)
    new = ndimage.binary_opening(new, np.ones((3, 3), bool), iterations=OPENING_PX)
    if not new.any():
        return None
    rows, cols = np.nonzero(new)
    k = int(np.argmax(along[rows, cols]))
    row, col = int(rows[k]), int(cols[k])
    return FlapEnd(seen[row, col].copy(), (float(col), float(row)))
