"""The *planar* measures: a hanging item's row widths in its own plane, from two views at once.

Why: a single sheet hanging from one point hangs close to a vertical plane, turned at some
angle phi to the front camera. The front camera sees each of its rows foreshortened to
``|cos phi|`` of the row's width in the sheet, the side camera (90 deg away, photographing the
same rest, :func:`robots.hanging.capture_hanging_views`) to ``|sin phi|``. Every one-view width
(the profile's widths, its middle widening and its inscribed width,
:mod:`graphcloth.sorting.profile`) therefore changes as the item turns: a narrow underwear seen
obliquely is as narrow as a sock, and the profile can only guess from item percentiles which
views were face-on. Row by row, ``hypot(front, side)`` is the row's width in the sheet's own
plane whatever phi: exact for a flat sheet in a vertical plane, and between ``1 / sqrt(2)``
of it and all of it where the row's parts turn differently. The two views' rows are matched
by their height below the item's top (the grasped point is the top of both).

Two measures of each grasp (:func:`planar_measures`):

- the **planar width**, the 75th percentile (:data:`ROW_PERCENTILE`) of the planar row
  widths: a sock is a strip 80-110 mm wide, so only rows cutting across both of its arms, or
  its heel, are wider; an underwear's body is wider over most of its height;
- the **planar middle widening**, the mean planar row width over the profile's middle band
  (:data:`graphcloth.sorting.profile.MIDDLE_BAND`) over the median planar row width: the
  profile's middle widening (underwear spreads halfway down its hanging length, a sock keeps
  its width), measured in the sheet's plane rather than in one view.
"""

from __future__ import annotations

import numpy as np

from robots.checks import ArgumentValueError

__all__ = [
    "PLANAR_BAND",
    "ROW_PERCENTILE",
    "grasp_planar_measures",
    "planar_measures",
    "planar_row_widths",
    "row_counts",
]

#: Percentile of a grasp's planar row widths taken as its planar width.
ROW_PERCENTILE = 75.0

#: The planar middle widening's band, shares of the rows from the top (the profile's
#: :data:`graphcloth.sorting.profile.MIDDLE_BAND`).
PLANAR_BAND: tuple[float, float] = (0.4, 0.6)


def row_counts(mask: np.ndarray, pixel_size: float) -> np.ndarray:
    """Each image row's pixel count of a hanging item's silhouette, shape (H,), after checking
    that the mask is a non-empty 2-D bool array and ``pixel_size`` positive (the check every
    silhouette measure shares; raises ``ValueError`` otherwise)."""
    mask = np.asarray(mask)
    if mask.ndim != 2 or mask.dtype != bool:
        raise ArgumentValueError(f"mask must be a 2-D bool array, got {mask.dtype} {mask.shape}")
    if not mask.any():
        raise ArgumentValueError("mask is empty: a silhouette needs at least one pixel")
    if not pixel_size > 0:
        raise ArgumentValueError(f"pixel_size must be positive, got {pixel_size}")
    return mask.sum(axis=1)


def _heights_and_widths(mask: np.ndarray, pixel_size: float) -> tuple[np.ndarray, np.ndarray]:
    """Height of each row below the mask's top row and that row's pixel count, in the unit of
    ``pixel_size``, from the top row to the bottom one."""
    widths = row_counts(mask, pixel_size).astype(np.float64)
    rows = np.flatnonzero(widths)
    widths = widths[rows[0] : rows[-1] + 1] * pixel_size
    return np.arange(len(widths)) * pixel_size, widths


def planar_row_widths(
    front: np.ndarray, side: np.ndarray, front_pixel: float = 1.0, side_pixel: float = 1.0
) -> np.ndarray:
    """The sheet's width at each height below its top, from the front and side views of one
    rest.

    Parameters
    ----------
    front, side : np.ndarray of bool, shape (H, W)
        The item's pixels seen by the two cameras (90 deg apart), hanging downwards.
    front_pixel, side_pixel : float
        Side of one pixel of each view (> 0), e.g. mm.

    Returns
    -------
    np.ndarray of float64, shape (R,)
        ``hypot`` of the two views' row widths (pixel counts times pixel size) at heights
        ``0, s, 2 s, ...`` below the top, ``s`` the smaller pixel size, down to the lower
        view's bottom (the shorter view counts 0 below its own bottom), in the pixel sizes'
        unit.

    Raises
    ------
    ValueError
        If a mask is not 2-D boolean or is empty, or a pixel size is not positive.
    """
    z_front, w_front = _heights_and_widths(front, front_pixel)
    z_side, w_side = _heights_and_widths(side, side_pixel)
    step = min(float(front_pixel), float(side_pixel))
    grid = np.arange(0.0, max(z_front[-1], z_side[-1]) + 0.5 * step, step)
    along_front = np.interp(grid, z_front, w_front, right=0.0)
    along_side = np.interp(grid, z_side, w_side, right=0.0)
    return np.hypot(along_front, along_side)


def planar_measures(
    front: np.ndarray, side: np.ndarray, front_pixel: float = 1.0, side_pixel: float = 1.0
) -> tuple[float, float]:
    """One grasp's planar width and planar middle widening (the module docstring).

    Parameters
    ----------
    front, side, front_pixel, side_pixel
        As :func:`planar_row_widths`.

    Returns
    -------
    width : float
        :data:`ROW_PERCENTILE` of the planar row widths, in the pixel sizes' unit.
    middle_widening : float
        Mean planar row width over :data:`PLANAR_BAND` of the rows over their median
        (unitless).

    Raises
    ------
    ValueError
        As :func:`planar_row_widths`.
    """
    rows = planar_row_widths(front, side, front_pixel, side_pixel)
    last_row = len(rows) - 1
    first = int(np.ceil(PLANAR_BAND[0] * last_row))
    last = max(first, int(np.floor(PLANAR_BAND[1] * last_row)))
    middle = float(rows[first : last + 1].mean()) / float(np.median(rows))
    return float(np.percentile(rows, ROW_PERCENTILE)), middle


def grasp_planar_measures(masks: np.ndarray, pixel_sizes: np.ndarray) -> np.ndarray:
    """:func:`planar_measures` of every grasp, given to both of its views.

    Parameters
    ----------
    masks : np.ndarray of bool, shape (N, S, S)
        Views in grasp order, each grasp's front view then its side view (as
        :func:`graphcloth.sorting.capture.capture_silhouettes` stores them); N even.
    pixel_sizes : np.ndarray of float, shape (N,)
        Each view's pixel side, in the unit wanted.

    Returns
    -------
    np.ndarray of float64, shape (N, 2)
        Views ``2 k`` and ``2 k + 1`` both carry grasp ``k``'s planar width and planar middle
        widening.

    Raises
    ------
    ValueError
        If N is odd or the pixel sizes do not match the masks.
    """
    masks = np.asarray(masks)
    sizes = np.asarray(pixel_sizes, dtype=np.float64)
    if len(masks) % 2:
        raise ArgumentValueError(
            f"views come in (front, side) pairs of one grasp: got an odd count, {len(masks)}"
        )
    if sizes.shape != (len(masks),):
        raise ArgumentValueError(f"need {len(masks)} pixel sizes, got {sizes.shape}")
    grasps = [
        planar_measures(masks[k], masks[k + 1], float(sizes[k]), float(sizes[k + 1]))
        for k in range(0, len(masks), 2)
    ]
    return np.repeat(np.asarray(grasps, dtype=np.float64).reshape(-1, 2), 2, axis=0)
