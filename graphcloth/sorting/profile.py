"""The *hanging profile*: item-level features added to the study's four.

Why: every mistake left by the study's features on the zoomed captures was socks against
underwear or long-sleeve tops against trousers. One view of either pair is rarely told apart
(a sock and an underwear hang at about the same area, 0.016 and 0.019 m²), but over an item's
20 views these measures are, most of the time (seeds 1 and 2, the tuning captures):

- the **width**: the silhouette's horizontal extent, mm. Underwear hangs wider than a sock of
  the same area and length (item medians 115-142 mm against 104-116 mm, 1 of 100 sock-underwear
  pairs the wrong way round);
- the **median width**: the median, over the silhouette's rows, of the mask's width in that
  row, mm (the same, measured through the body rather than at its widest);
- the **lower fill**: the share of the mask's area in the lowest 30 % of its height. Trousers'
  two legs fill the bottom, a top's sleeves and hem hang thinner (item medians 0.27-0.31
  against 0.16-0.21);
- the **aspect**: the silhouette's height over its width (bounding extents). A sock hangs
  long for its width, an underwear squat, also where a narrow underwear is as wide as a sock
  (seeds 2 and 5: item medians 2.2-2.65 for socks, 1.86-2.36 for underwear). Added in the
  eleventh pass, chosen on seeds 2 and 5 ("Combo B + profile + aspect"); held out on seed 3
  it lost (90.00 against 93.33 % leave-one-item-out), so only its own row uses it;
- the **middle widening**: the mean row width over the band from 40 % to 60 % of the
  silhouette's height (top row 0), over its median row width. Unitless, so it holds where a
  narrow underwear is as wide as a sock. Hanging from one point, underwear spreads into a
  wide band halfway down and narrows again at its leg notches and gusset; a sock, a tube,
  keeps its width down its length (tuning captures, seeds 1, 2 and the socks and underwear
  of 7 and 8: item medians 1.02-1.21 for socks, 1.15-1.43 for underwear, one underwear
  below three socks; the 40-80 % band split seeds 1 and 2 as well but not seed 7's
  narrowest underwear).
  Added in the twelfth pass ("Combo B + profile + middle");
- the **inscribed width**: the diameter of the largest circle inside the silhouette, mm. A
  single sheet hanging from one point shows at most its own width across any part of it
  where it hangs face-on (more only where layers overlap), and a sock is a strip 80-110 mm
  wide while underwear's body is 200-300 mm across, so the circle stays small for a sock
  whose two arms splay into a wide, widened-in-the-middle silhouette (the failure the middle
  widening cannot see), and a trousers' leg keeps it leg-wide where a top's body is wider.
  Its item statistic is the 75th percentile of the views, not the median
  (:data:`ITEM_PERCENTILES`): each grasp gives a front and a side view, about one of them
  edge-on, so the item's face-on views are its wider half (tuning captures, seeds 1, 2, 7
  and 8: socks 86-108 mm, underwear 100-159 mm, 4 of 324 sock-underwear pairs the wrong way
  round; the median 19, the middle widening's median 5). Added in the thirteenth pass
  ("Combo B + profile + middle + inscribed");
- the **planar width** and **planar middle widening**: each grasp's row widths in the sheet's
  own plane, from its front and side views together (:mod:`graphcloth.sorting.planar`:
  ``hypot`` of the two views' widths of each row, which does not change as the item turns
  edge-on); their 75th percentile, mm, its item value the 90th percentile of the grasps (the
  least folded ones); and the mean over the middle band over the median, item median. Where
  the one-view widths, middle widening and inscribed width see a turned sheet, these see the
  sheet (tuning captures, seeds 1, 2 and the socks and underwear of 7, 8, 12 and 13: 28 socks
  and 28 underwear). Added in the fourteenth pass ("Combo B + profile + planar": the middle
  widening and the inscribed width replaced by the two).

A single view's measure is noisy (each view is a different grasp), so the features compare
items: each view carries its item's median over all its views (the inscribed width: its 75th
percentile), and between a query view and a database view f5..f11 are the absolute
differences of their items' statistics. They are then
scaled like the others (their 95th percentile over the database pairs) and weighted by a
combination (:data:`PROFILE_COMBINATIONS`; the earlier combinations give the later features
weight 0, so their rows are unchanged). The query item's medians use its own views only,
as a sorting line would after its last photograph. So a profile row's "single view" figure
is not one view's: every view carries its item's medians.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graphcloth.sorting.planar import grasp_planar_measures, row_counts
from robots.checks import ArgumentValueError

__all__ = [
    "LOWER_SHARE",
    "MIDDLE_BAND",
    "PAIR_WEIGHTS",
    "PROFILE_COMBINATIONS",
    "PROFILE_NAMES",
    "ITEM_PERCENTILES",
    "item_medians",
    "profile_features",
    "view_profile",
    "view_profiles",
]

#: The profile's features, in the order they follow the study's four.
PROFILE_NAMES: tuple[str, ...] = (
    "width",
    "median_width",
    "lower_fill",
    "aspect",
    "middle_widening",
    "inscribed",
    "planar_width",
    "planar_middle_widening",
)

#: Percentile of an item's views taken as its value, per measure of :data:`PROFILE_NAMES`
#: (50: the median; the inscribed width's 75, its face-on views; the planar width's 90, its
#: least folded grasps; see the module docstring).
ITEM_PERCENTILES: tuple[float, ...] = (50.0, 50.0, 50.0, 50.0, 50.0, 75.0, 90.0, 50.0)

#: The lower fill's band: this share of the silhouette's height, from its lowest row up.
LOWER_SHARE = 0.3

#: The middle widening's band: from this share of the silhouette's height to this one (top
#: row 0, bottom row 1).
MIDDLE_BAND: tuple[float, float] = (0.4, 0.6)

#: Weight vectors over the study's four features and the profile's eight. Chosen twice:
#: "Combo D + row width, fill" (no weight on the width) on seed 1 alone, then held out on
#: seed 2; after that, "Combo B + profile" on seeds 1 and 2, held out on seed 3. Both with the
#: rescaled rule (:func:`graphcloth.sorting.rescaled.rescaled_items`). Then (eleventh pass)
#: "Combo B + profile + aspect" on seeds 2 and 5, which lost on seed 3 (held out). Then
#: (twelfth pass) "Combo B + profile + middle" on seeds 1 and 2 and the socks and underwear of
#: seeds 7 and 8, held out on seed 6. Then (thirteenth pass) "Combo B + profile + middle +
#: inscribed" on the same tuning captures, held out on seed 9. Then (fourteenth pass) "Combo B
#: + profile + planar" on those and the socks and underwear of seeds 12 and 13, held out on
#: seeds 10 and 11. Then (seventeenth pass) "Combo B + profile + middle + inscribed + pair":
#: the thirteenth pass's weights, with :data:`PAIR_WEIGHTS` in its socks / underwear decision,
#: held out on seeds 14 and 15. Earlier combinations give the later features weight 0, so
#: their rows are unchanged.
# fmt: off
PROFILE_COMBINATIONS: dict[str, tuple[float, ...]] = {
    "Profile": (0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "Binary edges + profile": (0.0, 0.0, 1.0, 0.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0),
    "Combo B + profile": (1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0),
    "Combo D + profile": (1.0, 0.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0),
    "Combo D + row width, fill": (1.0, 0.0, 0.0, 1.0, 0.0, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0),
    "Combo B + profile + aspect": (1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0, 0.0),
    "Combo B + profile + middle": (1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.1, 0.0, 0.0, 0.0),
    "Combo B + profile + middle + inscribed":
        (1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.1, 0.1, 0.0, 0.0),
    "Combo B + profile + planar": (1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0, 0.2, 0.2),
    "Combo B + profile + middle + inscribed + pair":
        (1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.1, 0.1, 0.0, 0.0),
}
# fmt: on

#: Per combination, the weights of the rescaled rule's decision between one pair of
#: categories (:func:`graphcloth.sorting.rescaled.rescaled_items`' ``pair_weights``). The
#: seventeenth pass: between socks and underwear only the middle widening (4 of 225
#: sock-underwear item pairs the wrong way round over the tuning socks and underwear of
#: seeds 5, 6 and 11) and the planar middle widening (8) separate the two; the width, median
#: width and lower fill (54, 32, 158) and the study's four features, which the rule weighs
#: as much, do not. So "+ pair" is the rule with the middle widening at 0.25 in that decision
#: (chosen on those captures: 3 of their 30 items wrong by the rule, 1 from 0.2 to 0.3),
#: every other decision the rule's.
PAIR_WEIGHTS: dict[str, dict[frozenset[str], tuple[float, ...]]] = {
    "Combo B + profile + middle + inscribed + pair": {
        frozenset({"socks", "underwear"}): (
            1.0, 1.0, 0.0, 1.0, 0.1, 0.1, 0.1, 0.0, 0.25, 0.1, 0.0, 0.0,
        ),
    },
}  # fmt: skip


def view_profile(
    mask: np.ndarray, pixel_size: float = 1.0
) -> tuple[float, float, float, float, float, float]:
    """Width, median width, lower fill, aspect, middle widening and inscribed width of one
    silhouette.

    Parameters
    ----------
    mask : np.ndarray of bool, shape (H, W)
        The hanging item's pixels, hanging downwards (image rows grow down).
    pixel_size : float
        Side of one pixel (> 0), e.g. mm: the widths are in this unit.

    Returns
    -------
    width : float
        Columns from the mask's leftmost to its rightmost pixel, times ``pixel_size``.
    median_width : float
        Median over the rows holding any mask pixel of that row's pixel count, times
        ``pixel_size``.
    lower_fill : float in (0, 1]
        Share of the mask's pixels in its rows from ``1 - LOWER_SHARE`` of its height (top
        row 0, bottom row 1) down.
    aspect : float
        Rows from the mask's top to its bottom pixel over ``width``'s columns (unitless).
    middle_widening : float
        Mean pixel count of the rows from ``MIDDLE_BAND[0]`` to ``MIDDLE_BAND[1]`` of its
        height (empty rows count 0) over ``median_width``'s (unitless).
    inscribed : float
        Diameter of the largest disc inside the mask (pixels outside the image count as
        outside it), times ``pixel_size``.

    Raises
    ------
    ValueError
        If the mask is not 2-D boolean or is empty, or the pixel size is not positive.
    """
    widths = row_counts(mask, pixel_size)
    mask = np.asarray(mask)
    rows = np.flatnonzero(widths)
    columns = np.flatnonzero(mask.any(axis=0))
    top, bottom = int(rows[0]), int(rows[-1])
    start = top + int((1.0 - LOWER_SHARE) * (bottom - top))
    lower = float(widths[start:].sum()) / float(widths.sum())
    extent = float(columns[-1] - columns[0] + 1)
    aspect = float(bottom - top + 1) / extent
    median = float(np.median(widths[rows]))
    # rows whose height share (top 0, bottom 1) is in the band; a mask a few rows tall may
    # have none strictly inside, then the first row past the band's start stands for it
    first = top + int(np.ceil(MIDDLE_BAND[0] * (bottom - top)))
    last = max(first, top + int(np.floor(MIDDLE_BAND[1] * (bottom - top))))
    middle = float(widths[first : last + 1].mean()) / median
    inscribed = 2.0 * _largest_inside_distance(mask)
    return (
        extent * float(pixel_size),
        median * float(pixel_size),
        lower,
        aspect,
        middle,
        inscribed * float(pixel_size),
    )


def _largest_inside_distance(mask: np.ndarray) -> float:
    """Largest Euclidean distance, pixels, from a mask pixel to the nearest pixel outside.

    The mask is padded by one empty pixel so that the image border counts as outside; OpenCV's
    5 x 5 distance mask (within about 2 % of the exact distance).
    """
    import cv2

    padded = np.pad(mask, 1).astype(np.uint8)
    return float(cv2.distanceTransform(padded, cv2.DIST_L2, 5).max())


def item_medians(
    profiles: np.ndarray,
    items: Sequence[object],
    percentiles: Sequence[float] | None = None,
) -> np.ndarray:
    """Each view's row replaced by its item's median (or percentile) over the item's views.

    Parameters
    ----------
    profiles : np.ndarray, shape (N, P)
        One row of measures per view (:func:`view_profile`).
    items : sequence, length N
        Item of each view.
    percentiles : sequence of float in [0, 100], length P, optional
        Each column's percentile (:data:`ITEM_PERCENTILES` for a profile); None: the median
        of every column.

    Returns
    -------
    np.ndarray of float64, shape (N, P)

    Raises
    ------
    ValueError
        If the lengths differ or a percentile is out of [0, 100].
    """
    profiles = np.asarray(profiles, dtype=np.float64)
    items = np.asarray(items, dtype=object).astype(str)
    if profiles.ndim != 2 or items.shape != (len(profiles),):
        raise ArgumentValueError(
            f"need (N, P) profiles and N items, got {profiles.shape} and {items.shape}"
        )
    q = np.full(profiles.shape[1], 50.0) if percentiles is None else np.asarray(percentiles, float)
    if q.shape != (profiles.shape[1],) or not np.all((q >= 0.0) & (q <= 100.0)):
        raise ArgumentValueError(
            f"need {profiles.shape[1]} percentiles in [0, 100], got {np.asarray(percentiles)}"
        )
    out = np.empty_like(profiles)
    for item in np.unique(items):
        rows = items == item
        out[rows] = [np.percentile(profiles[rows, j], q[j]) for j in range(len(q))]
    return out


def profile_features(
    queries: np.ndarray,
    query_items: Sequence[object],
    database: np.ndarray,
    database_items: Sequence[object],
) -> np.ndarray:
    """f5..f11: absolute differences of the query's and the database view's item statistics.

    Parameters
    ----------
    queries, database : np.ndarray, shape (Nq, P) and (Nd, P)
        :func:`view_profile` of every view.
    query_items, database_items : sequences of length Nq and Nd
        Item of each view (statistics are taken within each set, by
        :data:`ITEM_PERCENTILES`).

    Returns
    -------
    np.ndarray of float64, shape (Nq, Nd, P)
        In the order of :data:`PROFILE_NAMES` (the widths in the views' unit, the fill, the
        aspect and the middle widening unitless).
    """
    queries, database = np.asarray(queries), np.asarray(database)
    if queries.shape[1:] != (len(PROFILE_NAMES),) or database.shape[1:] != (len(PROFILE_NAMES),):
        raise ArgumentValueError(
            f"profiles must have {len(PROFILE_NAMES)} columns, got {queries.shape} and "
            f"{database.shape}"
        )
    q = item_medians(queries, query_items, ITEM_PERCENTILES)
    d = item_medians(database, database_items, ITEM_PERCENTILES)
    return np.abs(q[:, None, :] - d[None, :, :])


def view_profiles(masks: np.ndarray, pixel_sizes: np.ndarray | None) -> np.ndarray:
    """:func:`view_profile` of every view and its grasp's planar width and planar middle
    widening, widths in mm where pixel sizes are known.

    Parameters
    ----------
    masks : np.ndarray of bool, shape (N, S, S)
        Views in grasp order, each grasp's front view then its side view (as captured); N
        even.
    pixel_sizes : np.ndarray of float, shape (N,), optional
        Side of each view's pixel, m (:attr:`graphcloth.sorting.experiment.SilhouetteSet.
        pixel_sizes`); None: widths in pixels.

    Returns
    -------
    np.ndarray of float64, shape (N, P)
        P = ``len(PROFILE_NAMES)``: :func:`view_profile`'s six, then
        :func:`graphcloth.sorting.planar.grasp_planar_measures`' two.

    Raises
    ------
    ValueError
        If the pixel sizes do not match the masks, or N is odd.
    """
    sizes = np.ones(len(masks)) if pixel_sizes is None else 1e3 * np.asarray(pixel_sizes)
    if sizes.shape != (len(masks),):
        raise ArgumentValueError(f"need {len(masks)} pixel sizes, got {sizes.shape}")
    views = np.array([view_profile(m, float(s)) for m, s in zip(masks, sizes, strict=True)])
    return np.column_stack([views, grasp_planar_measures(masks, sizes)])
