"""The repair pick (``StoreConfig.wall_repair``): an item left hanging over a basket's wall,
found in the basket view and grasped where that view sees it.

Every failed held-out trial of the seventeenth to nineteenth passes stopped with items hanging
over a basket's wall and nothing proposed by the pile's camera (its table areas under 80
pixels, its rims' under 20). Seen from over the basket
(:meth:`~graphcloth.pipeline.store_scene.StoreScene.wall_view`), such an item is one segment
of that view that lies over a wall (on its top or just outside it) and inside the basket or on
the table beside it: the basket's contents are surrounded there by its walls and the table,
so the segmentation's table removal (segments touching the image's border) keeps them, as it
does not in the pile's view. :func:`crossing_items` finds those segments, :func:`repair_parts`
the parts of one to grasp; the episode (:mod:`graphcloth.pipeline.storing`) plans on them and
carries the item lifted by its hang, over the wall it hung over, into the basket's middle.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from robots.checks import ArgumentValueError, check_number

__all__ = ["ADJOINING_PX", "Crossing", "crossing_items", "repair_heights", "repair_parts"]

#: A segment inside the basket within this many pixels of a crossing segment's cloth over
#: the wall adjoins it (the basket view's pixels are 6-7 mm at the rim: 2 px, about 1.3 cm,
#: bridges the wall's 1 cm top).
ADJOINING_PX = 2


class Crossing:
    """One segment of a basket view that lies over that basket's wall.

    Attributes
    ----------
    label : int
        Its label in the basket view's segmentation.
    over_px : int
        Its pixels seen over a wall (on a wall's top or just outside it).
    inside_px : int
        Its pixels inside the basket, ``basket_margin`` or more from the walls.
    outside_px : int
        Its pixels on the table outside the basket, ``basket_margin`` or more from the walls.
    """

    def __init__(self, label: int, over_px: int, inside_px: int, outside_px: int) -> None:
        self.label, self.over_px = int(label), int(over_px)
        self.inside_px, self.outside_px = int(inside_px), int(outside_px)

    @property
    def share_out(self) -> float:
        """The share of its pixels seen over a wall or outside the basket, of those and the
        ones inside: an item left hanging over a wall lies a fifth to four fifths outside
        (the held-out piles 660-677), a stored one dips a corner over a wall's top."""
        seen = self.over_px + self.inside_px + self.outside_px
        return (self.over_px + self.outside_px) / seen if seen else 0.0

    def __repr__(self) -> str:
        return (
            f"Crossing(label={self.label}, over_px={self.over_px}, "
            f"inside_px={self.inside_px}, outside_px={self.outside_px})"
        )


def crossing_items(
    labels: np.ndarray,
    over: np.ndarray,
    inside: np.ndarray,
    outside: np.ndarray,
    *,
    min_over_px: int,
) -> list[Crossing]:
    """The segments of a basket view that hang over its walls, the most outside first.

    Parameters
    ----------
    labels : np.ndarray of int, shape (H, W)
        The basket view's segmentation (0: no area).
    over, inside, outside : np.ndarray of bool, shape (H, W)
        Pixels that see cloth over a wall of the basket
        (:meth:`StoreScene.over_walls`), inside it where a gripper goes down
        (:meth:`StoreScene.in_basket`), and on the table outside it
        (:meth:`StoreScene.beside_basket`; :class:`graphcloth.pipeline.store_scene.StoreScene`).
    min_over_px : int
        Fewest pixels over a wall that make a segment one hanging over it (>= 1): stored cloth
        dips a pixel or two over a wall's top where it leans on it.

    Returns
    -------
    list of Crossing
        Segments with more than ``min_over_px`` pixels over a wall and some pixels inside the
        basket or outside it, by :attr:`Crossing.share_out`, most first (then ``over_px``):
        a stored item whose corner lies on a wall's top (tuning pile 641's end: 44 pixels
        over a wall of 1051) comes after an item hanging out (49 of 84).
    """
    labels = np.asarray(labels)
    masks = {"over": over, "inside": inside, "outside": outside}
    for name, mask in masks.items():
        if np.shape(mask) != labels.shape:
            raise ArgumentValueError(f"{name} must have shape {labels.shape}, got {np.shape(mask)}")
    if int(min_over_px) != min_over_px or min_over_px < 1:
        raise ArgumentValueError(f"min_over_px must be an integer >= 1, got {min_over_px!r}")
    size = int(labels.max()) + 1 if labels.size else 1
    flat = np.clip(labels, 0, None).ravel()

    def count(mask: np.ndarray) -> np.ndarray:
        return np.bincount(flat[np.asarray(mask, dtype=bool).ravel()], minlength=size)

    on, ins, outs = count(over), count(inside), count(outside)
    found = [
        Crossing(label, on[label], ins[label], outs[label])
        for label in range(1, size)
        if on[label] > min_over_px and (ins[label] > 0 or outs[label] > 0)
    ]
    return sorted(found, key=lambda c: (-c.share_out, -c.over_px))


def repair_parts(
    labels: np.ndarray,
    crossing: Crossing,
    over: np.ndarray,
    inside: np.ndarray,
    outside: np.ndarray,
) -> list[tuple[str, np.ndarray]]:
    """The parts of a crossing segment to grasp it at, in the order they are tried: its part
    outside the basket on the table (no stored cloth lies there, so what is grasped is the
    item over the wall), its part inside, then the inside part of the segment that adjoins
    its cloth over the wall most (within :data:`ADJOINING_PX`): the segmentation can part an
    item at the wall's edge (tuning pile 641's end: an item 74 % inside seen as 544 pixels
    inside and 25 over the wall, in two segments).

    Parameters
    ----------
    labels : np.ndarray of int, shape (H, W)
    crossing : Crossing
    over, inside, outside : np.ndarray of bool, shape (H, W)
        As for :func:`crossing_items`.

    Returns
    -------
    list of (str, np.ndarray)
        ``("outside" | "inside" | "adjoining", area)``, each area (H, W) int: the part's
        segment label on it, 0 elsewhere; parts without pixels left out.
    """
    from scipy.ndimage import binary_dilation

    labels = np.asarray(labels)
    inside = np.asarray(inside, dtype=bool)
    mine = labels == crossing.label
    parts = []
    for name, mask in (("outside", outside), ("inside", inside)):
        part = mine & np.asarray(mask, dtype=bool)
        if part.any():
            parts.append((name, np.where(part, crossing.label, 0).astype(np.int32)))
    hung = mine & np.asarray(over, dtype=bool)
    near = binary_dilation(hung, np.ones((3, 3), bool), iterations=ADJOINING_PX)
    near &= inside & ~mine & (labels > 0)
    if near.any():
        touching = np.bincount(labels[near].ravel())
        other = int(np.argmax(touching))
        part = (labels == other) & inside
        parts.append(("adjoining", np.where(part, other, 0).astype(np.int32)))
    return parts


def repair_heights(
    heights: dict, *, drape: float, rim_z: float, clearance: float, highest_z: float
) -> dict:
    """Per arm, a repair pick's carry heights: ``heights`` (per arm,
    :class:`~graphcloth.pipeline.store_carry.CarryHeights`) with the transit raised to
    ``rim_z + hang + drape + clearance`` where that is higher, no higher than ``highest_z``
    (world z, m); the release as it was (the hang seen meets the contents).

    Seen from above, the item's part hanging down the wall's outer face (up to the basket's
    height, ``drape``, m, >= 0) is hidden, and the straight lift pulls that part up over the
    wall's top: the cloth clears the rim once the grasp is that much higher.
    """
    check_number(drape, "drape", minimum=0.0)
    check_number(clearance, "clearance", minimum=0.0)
    raised = {}
    for arm, h in heights.items():
        carry_z = min(max(h.carry_z, rim_z + h.hang + drape + clearance), highest_z)
        raised[arm] = replace(h, carry_z=float(carry_z))
    return raised
