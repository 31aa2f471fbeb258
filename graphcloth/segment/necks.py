"""Fragments cut where two items meet through a narrow neck.

A fragment (:func:`~graphcloth.segment.regions.cloth_fragments`) is a connected part of the
cloth between colour edges and depth steps. Two items of close colours (the scenes give a
third of the items a colour near another's) are kept apart by the depth step where one lies
on the other and by the colour edge where they meet, but where both fade for a pixel or two
the two items become one fragment, and every pixel of the smaller is a false discovery of the
area the fragment ends in. On the twentieth pass's tuning scenes such fragments held 0.88 of
the summed item FDR of 2.16 (the largest stage); in the three largest the two items touched
through 6 to 23 pixel pairs of a boundary hundreds of pixels long. :func:`cut_necks` erodes
each fragment by ``neck_px`` pixels, and a fragment whose eroded pixels fall into several
large parts is cut into those parts: each pixel takes the part nearest to it. The joins then
decide again, across the whole boundary, whether the parts are one item.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

from robots.checks import ArgumentValueError, check_integer


def cut_necks(fragments: np.ndarray, *, neck_px: int, min_part_px: int = 128) -> np.ndarray:
    """Cut each fragment at its necks no wider than ``2 * neck_px`` pixels.

    Each fragment is eroded by a disc of radius ``neck_px``; its eroded pixels' connected
    parts (4-connectivity) of at least ``min_part_px`` pixels are its *cores*. A fragment with
    two or more cores is cut: each of its pixels takes the nearest core (Euclidean) where that
    core is the fragment's own, else the fragment's largest core. A fragment with one core or
    none keeps all its pixels.

    Parameters
    ----------
    fragments : (H, W) int >= 0, 0 = no fragment (an edge, a step, off the cloth)
    neck_px : int >= 1, erosion radius, pixels (a neck of up to ``2 * neck_px`` pixels is cut)
    min_part_px : int >= 1, least eroded pixels of a part that is kept apart, pixels (a
        smaller bulge stays with its fragment: on the tuning scenes, with ``neck_px`` 1, 32
        gave 0.26 point less coverage than 128 at the same mFDR, from an item's own bulges
        cut off and never joined again)

    Returns
    -------
    (H, W) int32, the fragments relabelled 1..F': those not cut first, in their order, then
    the parts of those cut (0 stays 0)
    """
    fragments = np.asarray(fragments)
    if fragments.ndim != 2 or not np.issubdtype(fragments.dtype, np.integer):
        raise ArgumentValueError(
            f"fragments must be a 2-D integer image, got {fragments.dtype} {fragments.shape}"
        )
    if fragments.min(initial=0) < 0:
        raise ArgumentValueError("fragments must be >= 0")
    check_integer(neck_px, "neck_px", minimum=1)
    check_integer(min_part_px, "min_part_px", minimum=1)
    fragments = fragments.astype(np.int64)
    n = int(fragments.max(initial=0)) + 1
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * neck_px + 1,) * 2)
    # a pixel is a core pixel where the whole disc around it lies in its own fragment: the
    # fragment's label equals the least and the greatest label under the disc
    low = ndimage.grey_erosion(fragments, footprint=disc, mode="constant", cval=0)
    high = ndimage.grey_dilation(fragments, footprint=disc, mode="constant", cval=0)
    core = (fragments > 0) & (low == fragments) & (high == fragments)
    parts, n_parts = ndimage.label(core)
    size = np.bincount(parts.ravel(), minlength=n_parts + 1)
    owner = np.zeros(n_parts + 1, dtype=np.int64)
    owner[parts.ravel()] = fragments.ravel()
    large = size >= min_part_px
    large[0] = False
    cores_per_fragment = np.bincount(owner[large], minlength=n)
    cut = cores_per_fragment >= 2
    if not cut.any():
        return fragments.astype(np.int32)
    kept = np.where(large[parts] & cut[fragments], parts, 0)
    _, (rows, cols) = ndimage.distance_transform_edt(kept == 0, return_indices=True)
    nearest = kept[rows, cols]
    # the largest core of each cut fragment, for pixels whose nearest core is another's
    largest = np.zeros(n, dtype=np.int64)
    order = np.flatnonzero(large)[np.argsort(size[large], kind="stable")]
    largest[owner[order]] = order  # the last written (the largest) wins
    inside = cut[fragments] & (fragments > 0)
    own = owner[nearest] == fragments
    part = np.where(own, nearest, largest[fragments])
    # new labels: the fragments not cut keep one label each, each core of a cut one its own
    key = np.where(inside, n + part, fragments)
    _, relabelled = np.unique(key, return_inverse=True)
    relabelled = relabelled.reshape(fragments.shape)
    if (fragments == 0).any():
        return relabelled.astype(np.int32)  # 0 sorts first and stays 0
    return (relabelled + 1).astype(np.int32)
