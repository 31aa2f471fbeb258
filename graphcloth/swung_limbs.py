"""Limbs swung out of their mirror image's place, told from parts folded under.

:func:`graphcloth.framed_fold.with_mirrored_leaves` adds a leaf at the garment's edge where
a leaf's mirror image falls off the garment (a part folded under). A sleeve or leg swung
about its root moves its end off its mirror's place too, with nothing folded:
:func:`swung_limbs` finds those leaves, so that no leaf (and no doubt) is added for them.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from planners.task import leaf_parent

__all__ = ["swung_limbs"]

# Two missing leaves on opposite sides whose branches are at least this long (share of the
# square root of the area) and this near each other's length end limbs swung, not folded.
_LIMB = 0.15
_LIMB_RATIO = 0.6
_SWING_REACH = 0.8


def _branch_length(skeleton: nx.Graph, leaf: int) -> float:
    """Length (pixels) along the skeleton from ``leaf`` to the junction its branch grows from."""
    parent = leaf_parent(skeleton, leaf)
    return float(nx.shortest_path_length(skeleton, leaf, parent, weight="length"))


def swung_limbs(
    skeleton: nx.Graph, off: dict[int, tuple[np.ndarray, np.ndarray, float]], size: float
) -> set[int]:
    """The leaves of ``off`` (leaf -> (mirror image, edge pixel, side of the centre line),
    pixels) that end a limb swung out of its mirror's place rather than one folded under.

    A limb swung about its root (a sleeve turned along the body or up, a leg turned in)
    moves its end off its mirror's place, and the other limb's end then mirrors off the
    garment too: both ends' mirror images miss, on opposite sides, both branches are
    limb-long, and each end lies near the other's mirror image (turned about the root by at
    most a third of a turn: about half a limb away). A part folded under leaves a stub whose
    mirror image lies on the other limb, so only the whole limb's end misses. Pairs of
    missing leaves on opposite sides whose branches are both at least ``_LIMB`` sqrt(area)
    long and within ``_LIMB_RATIO`` of each other's length, each within ``_SWING_REACH``
    branch lengths of the other's mirror image, are such limbs: no leaf is added for them.
    """
    lengths = {leaf: _branch_length(skeleton, leaf) for leaf in off}
    position = {leaf: np.asarray(skeleton.nodes[leaf]["pos"], np.float64) for leaf in off}
    swung: set[int] = set()
    for a, (image_a, _, side_a) in off.items():
        for b, (image_b, _, side_b) in off.items():
            la, lb = lengths[a], lengths[b]
            reach = _SWING_REACH * max(la, lb)
            if (
                side_a * side_b < 0
                and min(la, lb) >= _LIMB * size
                and min(la, lb) >= _LIMB_RATIO * max(la, lb)
                and np.linalg.norm(image_a - position[b]) <= reach
                and np.linalg.norm(image_b - position[a]) <= reach
            ):
                swung.update((a, b))
    return swung
