"""The descent of a bin-picking pinch, chosen from the depth image.

A parallel gripper closing in a cart holds every layer that reaches above its fingertips
between its pads (:mod:`robots.pile_grasp`, ``depth=None``), and the cart's cloth does not
stop the fingers: how deep they go is the planner's choice. :class:`PinchDescent` makes it
from the overhead depth image, for a grasp pixel of one item (its box's pixels, ``own``):

- what the pads sweep: the disc of world points within :data:`FOOTPRINT_RADIUS` of the grasp
  point in (x, y), the half diagonal of the pads grown by the cloth's radius (the gripper's yaw
  about the vertical is left to inverse kinematics, so any yaw); what lies between them at
  every yaw: the disc of :data:`INNER_RADIUS`, half the pads' width;
- the fingertips must stay below the item's highest seen point in the inner disc ``U`` (or
  they hold nothing of it), above every other seen point in the footprint (other items, and
  cloth no box covers: each would be held), and above ``the item's highest seen point in
  the footprint - layer_spacing`` (a layer hidden under the item lies at least the spacing
  below the item's seen top, so that bounds every hidden layer): the window ``(L, U)``;
- they go to the window's middle. On a flat item with nothing else near, ``L = U - spacing``
  and the fingertips are half the spacing into it (:func:`robots.pile_grasp.fingertip_depth`,
  3 mm for the simulated cloth). Where the window is empty no descent pinches the item alone
  and the point is dropped (the filter chain's ``pinch``);
- the grasp frame may not go below the arm's lowest reach; the fingertips then stop higher,
  and the point is dropped where that leaves the window;
- with a ``step``, the item is only the part of its box that the grasp pixel reaches in the
  footprint without crossing a height step (a pixel whose 3 x 3 neighbourhood spans more than
  ``step`` in height is a step, and belongs to no part): a box that holds two touching garments
  (the segmentation joins them where their colours meet) gives the lower one's cloth to the
  others, whose top then bounds the window from below. Between two stacked layers the seen
  height steps by the layer spacing; inside one garment 1.5-7 % of neighbouring pixels step
  by 3 mm (folds), across two garments' border 91-99 % (tuning cart 2000, 12-24 garments).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from robots.checks import ArgumentValueError
from robots.pile_grasp import BAXTER_GRIPPER

__all__ = ["FOOTPRINT_RADIUS", "INNER_RADIUS", "PinchDescent"]

#: Radius of what the pads sweep at any yaw: the half diagonal of the box between them
#: (0.042 m by 0.0607 m open) grown by the cloth's 3 mm radius on every side (a layer is
#: reached before its mesh, :func:`robots.pile_grasp.fingers_volume`'s margin), m.
FOOTPRINT_RADIUS = 0.5 * float(
    np.hypot(BAXTER_GRIPPER.pad_width + 0.006, BAXTER_GRIPPER.opening + 0.006)
)
#: Radius of what lies between the open pads at every yaw: half their width, m.
INNER_RADIUS = 0.5 * BAXTER_GRIPPER.pad_width


@dataclass(frozen=True, eq=False)
class PinchDescent:
    """The fingertip height of a one-item pinch at each pixel of an overhead view.

    Attributes
    ----------
    world : np.ndarray, shape (H, W, 3)
        World point of each pixel, m (NaN where the depth is invalid).
    focal : float
        The camera's focal length, pixels (sizes the pixel window of the footprint).
    depth : np.ndarray, shape (H, W)
        Depth along the optical axis, m.
    spacing : float
        Smallest vertical distance between two stacked layers' tops, m (> 0).
    lowest_tip : float
        Lowest world height the fingertips can reach, m.
    footprint : float
        Radius of what the pads sweep, m (> 0); default :data:`FOOTPRINT_RADIUS`.
    inner : float
        Radius of what lies between the pads at every yaw, m (> 0, at most ``footprint``);
        default :data:`INNER_RADIUS`.
    step : float or None
        Height step that parts the item's pixels in the footprint, m (> 0; None: the whole of
        ``own`` is the item's).
    """

    world: np.ndarray
    focal: float
    depth: np.ndarray
    spacing: float
    lowest_tip: float
    footprint: float = FOOTPRINT_RADIUS
    inner: float = INNER_RADIUS
    step: float | None = None

    def __post_init__(self) -> None:
        world = np.asarray(self.world, dtype=float)
        if world.ndim != 3 or world.shape[2] != 3:
            raise ArgumentValueError(f"world must have shape (H, W, 3), got {world.shape}")
        if np.shape(self.depth) != world.shape[:2]:
            raise ArgumentValueError(
                f"depth must have shape {world.shape[:2]}, got {np.shape(self.depth)}"
            )
        for name in ("focal", "spacing", "footprint", "inner"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ArgumentValueError(f"{name} must be positive, got {value}")
        if self.inner > self.footprint:
            raise ArgumentValueError(
                f"inner radius {self.inner} m exceeds the footprint {self.footprint} m"
            )
        if not np.isfinite(self.lowest_tip):
            raise ArgumentValueError(f"lowest_tip must be finite, got {self.lowest_tip}")
        if self.step is not None and not (np.isfinite(self.step) and self.step > 0.0):
            raise ArgumentValueError(f"step must be positive or None, got {self.step}")
        object.__setattr__(self, "world", world)
        edges = None
        if self.step is not None:
            z = world[..., 2]
            finite = np.isfinite(z)
            span = ndimage.maximum_filter(np.where(finite, z, -np.inf), 3) - ndimage.minimum_filter(
                np.where(finite, z, np.inf), 3
            )
            edges = ~finite | (span > self.step)
        object.__setattr__(self, "_edges", edges)

    def tips(self, xy: np.ndarray, own: np.ndarray) -> np.ndarray:
        """Fingertip height of a pinch that holds only ``own``'s item, per grasp pixel.

        Parameters
        ----------
        xy : np.ndarray, shape (N, 2)
            Grasp pixels (x, y) with valid depth.
        own : np.ndarray of bool, shape (H, W)
            The item's pixels.

        Returns
        -------
        np.ndarray, shape (N,)
            World z of the fingertips, m; NaN where no descent holds the item alone.
        """
        points = np.asarray(xy, dtype=float).reshape(-1, 2)
        own = np.asarray(own, dtype=bool)
        if own.shape != self.world.shape[:2]:
            raise ArgumentValueError(f"own must have shape {self.world.shape[:2]}")
        height, width = own.shape
        z = self.world[..., 2]
        tips = np.full(len(points), np.nan)
        for n, (x, y) in enumerate(points):
            col, row = int(round(x)), int(round(y))
            centre = self.world[row, col]
            if not np.all(np.isfinite(centre)):
                raise ArgumentValueError(f"grasp pixel {(col, row)} has no valid depth")
            # the footprint's pixel window at this depth, a pixel of slack
            half = int(np.ceil(self.footprint * self.focal / float(self.depth[row, col]))) + 1
            rows = slice(max(row - half, 0), min(row + half + 1, height))
            cols = slice(max(col - half, 0), min(col + half + 1, width))
            window = self.world[rows, cols]
            heights = z[rows, cols]
            distance = np.hypot(*(window[..., :2] - centre[:2]).transpose(2, 0, 1))
            with np.errstate(invalid="ignore"):
                swept, between = distance <= self.footprint, distance <= self.inner
            mine = own[rows, cols] & np.isfinite(heights)
            theirs = swept & ~own[rows, cols] & np.isfinite(heights)
            if self._edges is not None:
                mine, theirs = self._part(
                    mine, theirs, swept, (row - rows.start, col - cols.start), (rows, cols)
                )
                if mine is None:  # the grasp pixel is on a step: no part is the item's
                    continue
            upper = float(heights[between & mine].max()) if (between & mine).any() else -np.inf
            lower = float(heights[swept & mine].max()) - self.spacing
            if theirs.any():
                lower = max(lower, float(heights[theirs].max()))
            tip = max(0.5 * (lower + upper), self.lowest_tip)
            if lower < tip < upper:
                tips[n] = tip
        return tips

    def _part(self, mine, theirs, swept, centre, window):
        """The part of ``mine`` (a window's pixels) the window pixel ``centre`` (row, col)
        reaches without crossing a step, and ``theirs`` with ``mine``'s other parts in the
        footprint ``swept`` added ((None, None) when the pixel is a step)."""
        edges = self._edges[window]
        parts, _ = ndimage.label(mine & ~edges, structure=np.ones((3, 3), dtype=bool))
        label = parts[centre]
        if label == 0:
            return None, None
        part = parts == label
        return part, theirs | (swept & mine & ~edges & ~part)
