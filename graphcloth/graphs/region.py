"""The one rule for which masks hold one garment: no garment, several garments, too small.

Every graph builder (and anything else that needs "the garment" of a mask) calls
:func:`single_garment`, so that a mask refused by one entry point is refused by all, with the
same message:

- *no garment*: no pixel is set (:class:`graphcloth.masks.MaskError`, from
  :func:`graphcloth.masks.validate_mask`, which also refuses wrong types and a "garment" that
  touches all four image borders);
- *several garments*: more than one 8-connected region of at least :data:`SPECK_SHARE` of the
  largest region's area (:class:`GraphError`); smaller regions are specks of segmentation
  noise and are dropped;
- *too small*: the garment is narrower than :data:`MIN_WIDTH` pixels everywhere, i.e. no
  ``MIN_WIDTH`` x ``MIN_WIDTH`` block of pixels lies inside it (:class:`GraphError`): a single
  pixel or a 1-2 px line has neither a medial axis nor an outline with an inside.
"""

from __future__ import annotations

import cv2
import numpy as np

from graphcloth.graphs.attributes import GraphError
from graphcloth.masks import component_areas, validate_mask

__all__ = ["MIN_WIDTH", "SPECK_SHARE", "garment_in_box", "single_garment"]

#: A garment is at least this wide (pixels) somewhere.
MIN_WIDTH = 3
#: Regions smaller than this share of the largest region's area are noise, not garments.
SPECK_SHARE = 0.01


def single_garment(mask: np.ndarray) -> np.ndarray:
    """The garment of a one-garment mask, as a ``bool`` ``(H, W)`` mask without specks.

    Parameters
    ----------
    mask
        ``bool`` ``(H, W)`` mask (or ``uint8`` 0/1 or 0/255), see
        :func:`graphcloth.masks.validate_mask`.

    Returns
    -------
    np.ndarray
        ``bool`` ``(H, W)``: the garment's region (8-connected), holes kept, specks dropped.

    Raises
    ------
    graphcloth.masks.MaskError
        Not a usable mask, or no garment pixel.
    GraphError
        Several garments, or a garment that is too small (see the module docstring).
    """
    return garment_in_box(mask)[0]


def garment_in_box(mask: np.ndarray) -> tuple[np.ndarray, tuple[int, int, int, int], int]:
    """:func:`single_garment` of ``mask``, with what it finds on the way.

    Returns
    -------
    tuple
        ``(garment, box, area)``: the garment (``bool`` ``(H, W)``), its bounding box
        ``(x, y, w, h)`` in pixels (what ``cv2.boundingRect`` gives for it) and its area in
        pixels. Raises as :func:`single_garment` does.
    """
    mask = validate_mask(mask)
    # Regions lie within the mask's bounding box: label only that (a garment fills a share of
    # a photograph), and paste the garment back.
    x, y, w, h = cv2.boundingRect(mask.view(np.uint8))
    box = (slice(y, y + h), slice(x, x + w))
    pixels = np.ascontiguousarray(mask[box]).view(np.uint8)
    # Most masks are one region already: the outer borders of its 8-connected regions (the
    # top level of OpenCV's two-level contour hierarchy, islands in holes included) say so
    # in about a third of a labelling's time.
    _, hierarchy = cv2.findContours(pixels, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
    if int(np.count_nonzero(hierarchy[0, :, 3] < 0)) == 1:
        garment = mask.copy()
        area = int(np.count_nonzero(pixels))
    else:
        _, labels, areas = component_areas(pixels, 8)
        areas = areas[1:]
        parts = np.flatnonzero(areas >= SPECK_SHARE * areas.max())
        if len(parts) > 1:
            raise GraphError(
                f"mask has {len(parts)} separate regions of"
                f" {sorted(areas[parts].tolist())[::-1]} px; expected one garment"
            )
        garment = np.zeros_like(mask)
        garment[box] = labels == parts[0] + 1
        area = int(areas[parts[0]])
        # Specks dropped: the garment's own box lies within the mask's.
        gx, gy, w, h = cv2.boundingRect(garment[box].view(np.uint8))
        x, y = x + gx, y + gy
        box = (slice(y, y + h), slice(x, x + w))
    kernel = np.ones((MIN_WIDTH, MIN_WIDTH), np.uint8)
    if not cv2.erode(
        garment[box].view(np.uint8), kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0
    ).any():
        raise GraphError(
            f"garment is too small: {area} px, narrower than {MIN_WIDTH} px everywhere"
        )
    return garment, (x, y, w, h), area
