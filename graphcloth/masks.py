"""Binary garment masks: from an RGB image of one garment, from a mask image, and checks.

A mask is a ``bool`` array of shape ``(H, W)``, ``True`` on the garment. Every function that
takes a mask calls :func:`validate_mask`, so that a wrong dtype, an empty mask or a mask that
fills the whole image fails early with a message naming the problem.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
from numba import njit

from graphcloth.io import read_grey
from graphcloth.mask_doubts import MaskEstimate

__all__ = [
    "DoubtfulMaskError",
    "MaskError",
    "component_areas",
    "fill_holes",
    "framed",
    "garment_mask",
    "largest_region",
    "MIN_LIGHTNESS_AGREEMENT",
    "load_mask",
    "plain_mask_estimate",
    "validate_image",
    "validate_mask",
]


class MaskError(ValueError):
    """An image or mask that cannot give one garment mask."""


class DoubtfulMaskError(MaskError):
    """A garment mask was found but is doubtful (the message lists why): refused rather than
    returned, since a plan on it may be wrong without a word."""


def component_areas(binary: np.ndarray, connectivity: int) -> tuple[int, np.ndarray, np.ndarray]:
    """Label the connected regions of a ``uint8`` ``(H, W)`` image (non-zero is foreground).

    Returns the number of labels (the background, 0, included), the ``int32`` ``(H, W)``
    labels and each label's area in pixels (``(count,)``, the background's first): the labels
    and areas of ``cv2.connectedComponentsWithStats``, several times faster: OpenCV's
    statistics pass costs several labellings, and only the areas are used.
    """
    count, labels = cv2.connectedComponents(binary, connectivity=connectivity)
    if count == 2:  # one region (the usual case): its area is the labels' non-zero count
        region = np.count_nonzero(labels)
        return count, labels, np.array([labels.size - region, region], np.int64)
    return count, labels, _label_areas(labels, count)


@njit(cache=True)
def _label_areas(labels: np.ndarray, count: int) -> np.ndarray:
    """How many pixels of the int32 ``labels`` (H, W) hold each label ``0..count-1``: the
    counts ``np.bincount`` gives, without its conversion of the labels to int64."""
    # Four tallies, one per column modulo 4: neighbouring pixels mostly share a label, and
    # one tally would make each increment wait for the one before.
    tallies = np.zeros((4, count), np.int64)
    for i in range(labels.shape[0]):
        for j in range(labels.shape[1]):
            tallies[j & 3, labels[i, j]] += 1
    return tallies.sum(axis=0)


def validate_image(image: np.ndarray) -> np.ndarray:
    """Check that ``image`` is an RGB image: ``uint8`` of shape ``(H, W, 3)``, not constant.

    Returns the image unchanged. Raises :class:`MaskError` otherwise.
    """
    if not isinstance(image, np.ndarray):
        raise MaskError(f"image must be a numpy array, got {type(image).__name__}")
    if image.ndim != 3 or image.shape[2] != 3:
        raise MaskError(f"image must have shape (H, W, 3) (RGB), got {image.shape}")
    if image.dtype != np.uint8:
        raise MaskError(f"image must be uint8, got {image.dtype}")
    if min(image.shape[:2]) < 8:
        raise MaskError(f"image is too small to hold a garment: {image.shape[1]}x{image.shape[0]}")
    if image.min() == image.max():
        raise MaskError("image is constant (empty or blank): no garment can be found")
    return image


def validate_mask(mask: np.ndarray) -> np.ndarray:
    """Check that ``mask`` is a usable garment mask and return it as ``bool``.

    Accepts ``bool`` arrays, and ``uint8`` arrays holding only 0 and 1 or 0 and 255.

    Raises
    ------
    MaskError
        If the mask is not 2-D, has another dtype or other values, has no garment pixel, or
        touches all four image borders (the "garment" is then the background).
    """
    if not isinstance(mask, np.ndarray):
        raise MaskError(f"mask must be a numpy array, got {type(mask).__name__}")
    if mask.ndim != 2:
        raise MaskError(f"mask must be 2-D (H, W), got shape {mask.shape}")
    if mask.dtype == np.uint8:
        values = np.unique(mask)
        if not set(values.tolist()) <= {0, 1, 255}:
            raise MaskError(f"uint8 mask must hold only 0/1 or 0/255, found {values[:8].tolist()}")
        mask = mask > 0
    elif mask.dtype != bool:
        raise MaskError(f"mask must be bool (or uint8 0/255), got {mask.dtype}")
    if not mask.any():
        raise MaskError("mask has no garment pixel")
    if mask[0].any() and mask[-1].any() and mask[:, 0].any() and mask[:, -1].any():
        raise MaskError("mask touches all four image borders: it is background, not one garment")
    return mask


def load_mask(path: str | Path) -> np.ndarray:
    """Read a mask image (PNG etc.: non-zero pixels are garment) as a ``bool`` ``(H, W)`` array.

    The mask is taken as is; colour images are reduced to "any channel non-zero", and fully
    transparent pixels (alpha 0) are background whatever their colour.
    """
    try:
        raw = read_grey(path)
    except ValueError as error:
        raise MaskError(f"cannot read a mask image: {error}") from error
    return validate_mask(raw > 0)


#: The plain mask is doubtful when its agreement (IoU) with the mask found with lightness
#: at full weight is below this: a garment of the table's hue, darker or lighter (read as
#: shadow), or table-coloured patches of its texture reaching its outline, left out.
MIN_LIGHTNESS_AGREEMENT = 0.9


def garment_mask(
    image: np.ndarray,
    *,
    border: int = 4,
    threshold: float = 4.0,
    min_area_fraction: float = 0.01,
    second_component_ratio: float = 0.25,
    work_size: int = 320,
) -> np.ndarray:
    """Segment the single garment in an RGB image of a garment on a table or plain background.

    The fast, plain colour-distance mask that the simulated episodes perceive with (their
    rendered overhead views have no cast shadows, compression or exposure changes):
    :func:`plain_mask_estimate`'s mask. Where that is refused or doubtful, the photograph mask
    (:func:`graphcloth.photo_mask.estimate_garment_mask`, with the same options), which models
    the table's shadow and chromaticity, is taken instead, and refused in turn where it is
    doubtful: a wrong mask raises rather than being returned. For photographs use
    :func:`graphcloth.photo_mask.estimate_garment_mask` directly, which also handles cast
    shadows, JPEG blocks, noise and exposure, and says how far its mask can be trusted.

    Parameters
    ----------
    image, border, threshold, min_area_fraction, second_component_ratio, work_size
        As for :func:`plain_mask_estimate`.

    Returns
    -------
    numpy.ndarray
        ``bool`` mask of shape ``(H, W)``.

    Raises
    ------
    MaskError
        Neither mask found one garment (none, several large regions, a mask touching all
        borders); :class:`DoubtfulMaskError` where the photograph mask is doubtful too (the
        message lists every doubt).
    """
    # Bad input is refused here, not handed to the photograph mask as a refusal.
    image = validate_image(image)
    if threshold <= 0:
        raise MaskError(f"threshold must be positive, got {threshold}")
    options = dict(
        border=border,
        threshold=threshold,
        min_area_fraction=min_area_fraction,
        second_component_ratio=second_component_ratio,
        work_size=work_size,
    )
    try:
        plain = _plain_estimate(image, **options)
    except MaskError as error:
        reason = str(error)
    else:
        if not plain.doubtful:
            return plain.mask
        reason = "; ".join(plain.doubts)
    # Imported here: graphcloth.photo_mask imports this module.
    from graphcloth.photo_mask import estimate_garment_mask

    try:
        photo = estimate_garment_mask(image, **options)
    except MaskError as error:
        raise MaskError(f"no garment mask: plain: {reason}; photograph mask: {error}") from error
    if photo.doubtful:
        raise DoubtfulMaskError(
            f"the garment mask found is doubtful: plain: {reason}; photograph mask: "
            + "; ".join(photo.doubts)
        )
    return photo.mask


def plain_mask_estimate(
    image: np.ndarray,
    *,
    border: int = 4,
    threshold: float = 4.0,
    min_area_fraction: float = 0.01,
    second_component_ratio: float = 0.25,
    work_size: int = 320,
) -> MaskEstimate:
    """The plain mask of :func:`garment_mask`, with how far it can be trusted.

    The background colour is modelled from a frame of ``border`` pixels around the image (the
    garment must not cover the whole frame). Each pixel's distance to that model is measured in
    CIELAB, with lightness down-weighted, so that shadows (darker, same
    chroma) stay background, and in units of the background's own robust spread, so that a
    textured table does not become garment. Pixels farther than ``threshold`` spreads are
    garment; a morphological closing joins texture blotches close to the background colour,
    the largest region is kept and its holes are filled. The statistics and clean-up run on an
    image of at most ``work_size`` pixels a side; the boundary is then placed at full
    resolution on the bilinearly upsampled distance map.

    The doubt check: the same region found with lightness at full weight. Where the garment has
    the table's hue and differs from it in lightness only (a brown dress on a light-brown
    table, read as the table in shadow), or where table-coloured patches of its texture reach
    its outline, the down-weighted lightness leaves part of it out, and the two regions
    disagree: below :data:`MIN_LIGHTNESS_AGREEMENT` (IoU) the estimate lists a doubt. (The
    photograph mask's shape checks flagged no wrong mask this check missed on the tuning
    images, and would add a tenth to the plain mask's time: not applied.)

    Parameters
    ----------
    image
        ``uint8`` RGB image, shape ``(H, W, 3)``.
    border
        Width in pixels (full resolution) of the image frame used as background sample.
    threshold
        Distance to the background model, in robust standard deviations, above which a pixel
        is garment. Range: > 0; 4 keeps background pixels out with high probability.
    min_area_fraction
        Smallest garment area, as a fraction of the image area.
    second_component_ratio
        A second region larger than this fraction of the largest one means several garments
        (or a split one): an error rather than a guess.
    work_size
        Longer side in pixels at which the statistics and the clean-up are computed.

    Returns
    -------
    graphcloth.mask_doubts.MaskEstimate
        The ``bool`` ``(H, W)`` mask; its confidence, the agreement (IoU) of the region found
        with the one found with lightness at full weight; its doubts.

    Raises
    ------
    MaskError
        No garment found, several large regions, or a mask touching all borders.
    """
    image = validate_image(image)
    if threshold <= 0:
        raise MaskError(f"threshold must be positive, got {threshold}")
    return _plain_estimate(
        image,
        border=border,
        threshold=threshold,
        min_area_fraction=min_area_fraction,
        second_component_ratio=second_component_ratio,
        work_size=work_size,
    )


def _plain_estimate(
    image: np.ndarray,
    *,
    border: int,
    threshold: float,
    min_area_fraction: float,
    second_component_ratio: float,
    work_size: int,
) -> MaskEstimate:
    """:func:`plain_mask_estimate` on an image and threshold already checked (its full-image
    passes, ``validate_image``'s minimum and maximum, are not repeated)."""
    h, w = image.shape[:2]
    scale = min(1.0, work_size / max(h, w))
    small = (
        image
        if scale == 1.0
        else cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    )
    sh, sw = small.shape[:2]
    lab = cv2.cvtColor(small, cv2.COLOR_RGB2LAB)
    b = max(int(round(border * scale)), 1)
    frame = np.concatenate(
        [lab[:b].reshape(-1, 3), lab[-b:].reshape(-1, 3)]
        + [lab[:, :b].reshape(-1, 3), lab[:, -b:].reshape(-1, 3)]
    ).astype(np.float32)
    centre = np.median(frame, axis=0)
    spread = np.median(np.abs(frame - centre), axis=0) * 1.4826 + 1.0
    # Shadows change lightness far more than chroma: weight L by a third.
    weights = np.array([1.0 / 3.0, 1.0, 1.0]) / spread
    channels = [lab[..., k].astype(np.float32) for k in range(3)]
    scaled = [(channels[k] - np.float32(centre[k])) * np.float32(weights[k]) for k in range(3)]
    distance = cv2.magnitude(cv2.magnitude(scaled[0], scaled[1]), scaled[2])
    region = _plain_region(distance > threshold, min_area_fraction, second_component_ratio)
    # The boundary lies half-way between background and garment: boundary pixels mix both
    # colours, and the low threshold alone would take in that one-pixel halo.
    edge_level = max(threshold, 0.5 * float(np.median(distance[region][::7])))
    region = fill_holes(region)
    full = cv2.magnitude(cv2.magnitude(np.float32(3.0) * scaled[0], scaled[1]), scaled[2])
    agreement = _lightness_agreement(region, full, threshold)
    doubts = []
    if agreement < MIN_LIGHTNESS_AGREEMENT:
        doubts.append(
            f"low confidence {agreement:.2f}: with lightness counted in full the garment's"
            " region changes (a garment of the table's hue, darker or lighter, or"
            " table-coloured patches at its edge)"
        )
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    rim = region & ~cv2.erode(region.view(np.uint8), kernel).astype(bool)
    region &= ~(rim & (distance <= edge_level))
    if scale == 1.0:
        return MaskEstimate(validate_mask(region), agreement, tuple(doubts))
    # Full resolution: the boundary from the upsampled distance map, near the region found.
    full_distance = cv2.resize(distance, (w, h), interpolation=cv2.INTER_LINEAR)
    full_region = cv2.resize(region.view(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST)
    band = np.ones((2 * max(int(round(1.5 / scale)), 1) + 1,) * 2, np.uint8)
    near = cv2.dilate(full_region, band) > 0
    inside = cv2.erode(full_region, band) > 0
    mask = validate_mask(((full_distance > edge_level) & near) | inside)
    return MaskEstimate(mask, agreement, tuple(doubts))


def _plain_region(
    binary: np.ndarray, min_area_fraction: float, second_component_ratio: float
) -> np.ndarray:
    """The largest region of ``binary`` ((H, W) bool) after a 3 x 3 opening and closing;
    :class:`MaskError` when there is none, it is too small, or a second one is large."""
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    binary = cv2.morphologyEx(binary.view(np.uint8), cv2.MORPH_OPEN, kernel)
    binary = cv2.morphologyEx(binary, cv2.MORPH_CLOSE, kernel)
    return largest_region(binary.view(bool), min_area_fraction, second_component_ratio)


def largest_region(
    binary: np.ndarray, min_area_fraction: float, second_component_ratio: float
) -> np.ndarray:
    """The largest 8-connected region of ``binary`` ((H, W) bool), as (H, W) bool: the
    one-garment rule. :class:`MaskError` when there is none, it covers less than
    ``min_area_fraction`` of the image, or a second one exceeds ``second_component_ratio``
    of it."""
    sh, sw = binary.shape
    count, labels, areas = component_areas(np.ascontiguousarray(binary).view(np.uint8), 8)
    if count < 2:
        raise MaskError("no garment found in the image")
    areas = areas[1:]
    order = np.argsort(areas)[::-1]
    largest = int(areas[order[0]])
    if largest < min_area_fraction * sh * sw:
        raise MaskError(
            f"no garment found: the largest foreground region covers {largest / (sh * sw):.2%}"
            f" of the image, below {min_area_fraction:.0%}"
        )
    if len(order) > 1 and areas[order[1]] > second_component_ratio * largest:
        raise MaskError(
            f"several large regions found ({areas[order[1]] / largest:.0%} and 100% of the"
            " largest): expected one garment"
        )
    return labels == order[0] + 1


def _lightness_agreement(region: np.ndarray, full: np.ndarray, threshold: float) -> float:
    """IoU of the filled ``region`` with the filled largest region of ``full > threshold``
    ((H, W) float32: the distance with lightness at full weight), 3 x 3 opened and closed."""
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    binary = cv2.morphologyEx((full > threshold).view(np.uint8), cv2.MORPH_OPEN, kernel)
    binary = cv2.morphologyEx(binary, cv2.MORPH_CLOSE, kernel)
    count, labels, areas = component_areas(binary, 8)
    if count < 2:
        return 0.0
    other = fill_holes(labels == 1 + int(np.argmax(areas[1:])))
    return float(np.count_nonzero(region & other) / max(np.count_nonzero(region | other), 1))


def fill_holes(mask: np.ndarray, *, max_area: float | None = None) -> np.ndarray:
    """Fill the holes of a ``bool`` mask (background regions not connected to the border).

    ``max_area`` (pixels) limits filling to holes smaller than it; ``None`` fills all holes.
    """
    # Holes lie within the mask's bounding box: label only that, with a one-pixel frame of
    # background joining everything outside it.
    x, y, w, h = cv2.boundingRect(mask.view(np.uint8))
    if w == 0:
        return mask.copy()  # no garment, no hole
    box = (slice(y, y + h), slice(x, x + w))
    if max_area is None:
        # Every hole is filled: flood the background from the frame (4-connected, as the
        # labelling below) and take what it does not reach, about 4x faster than labelling.
        flooded = framed(mask[box], 0)
        cv2.floodFill(flooded, None, (0, 0), 2, flags=4)
        filled = mask.copy()
        filled[box] = flooded[1:-1, 1:-1] != 2
        return filled
    inverse = framed(~mask[box], 1)
    count, labels, areas = component_areas(inverse, 4)
    outside = labels[0, 0]
    holes = np.ones(count, bool)
    holes[0] = False  # label 0 is the garment itself in the inverse image
    holes[outside] = False
    holes &= areas < max_area
    filled = mask.copy()
    if holes.any():  # most masks have no hole to fill: no lookup over the box then
        filled[box] |= holes[labels[1:-1, 1:-1]]
    return filled


def framed(part: np.ndarray, value: int) -> np.ndarray:
    """``uint8`` 0/1 copy of the ``bool`` array ``part`` inside a one-pixel frame of ``value``
    (what ``np.pad(part, 1, constant_values=value).astype(np.uint8)`` gives, ~5x faster)."""
    pixels = np.ascontiguousarray(part).view(np.uint8)
    if pixels.size == 0:  # OpenCV refuses an empty image
        return np.pad(pixels, 1, constant_values=value)
    return cv2.copyMakeBorder(pixels, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=value)
