"""The garment mask of a photograph: cast shadows, JPEG blocks, noise and exposure handled, and
how far the mask can be trusted (:class:`graphcloth.mask_doubts.MaskEstimate`, imported here too).

:func:`graphcloth.masks.garment_mask` is the fast plain mask of rendered views; this module is
the one for real photographs, which :func:`graphcloth.planning.fold_plan_from_image` uses.
"""

from __future__ import annotations

import cv2
import numpy as np

from graphcloth.block_steps import step_sums
from graphcloth.disc_closing import close_by_disc
from graphcloth.mask_boundary import lit_table, replace_boundary, without_table_slits
from graphcloth.mask_doubts import MaskEstimate, shape_doubts
from graphcloth.masks import (
    MaskError,
    component_areas,
    fill_holes,
    largest_region,
    validate_image,
)
from graphcloth.table_distance import median, table_distances
from robots.checks import ArgumentTypeError, check_integer, check_number

__all__ = ["MaskEstimate", "estimate_garment_mask"]


def estimate_garment_mask(
    image: np.ndarray,
    *,
    border: int = 4,
    threshold: float = 4.0,
    min_area_fraction: float = 0.01,
    second_component_ratio: float = 0.25,
    work_size: int = 320,
    min_confidence: float = 0.9,
    refine: bool | None = None,
    learned: bool | None = None,
) -> MaskEstimate:
    """Segment the single garment in an RGB image of a garment on a table or plain background.

    The background colour is modelled from a frame of ``border`` pixels around the image (the
    garment must not cover the whole frame), on an image smoothed against sensor noise and
    JPEG blocks. Each pixel's distance to that model is measured in units of the background's
    own robust spread, so that a textured table does not become garment, and in two parts:
    chromaticity (colour with brightness divided out) and brightness. A cast shadow is darker
    table of the same chromaticity: pixels down to ``SHADOW_DARKEST`` of the table's
    brightness count as table when their chromaticity is the table's. (When that would leave
    less than half of what brightness finds, the garment itself is shadow-coloured, grey on
    grey, say: brightness is used and the estimate says so.) Pixels farther than ``threshold``
    spreads are garment; a morphological opening and closing clean them, the largest region is
    kept and its holes are filled, and the table that reaches into it from outside (a slit
    between legs that the smoothing filled) is cut out again
    (:func:`graphcloth.mask_boundary.without_table_slits`). The statistics and clean-up run
    on an image of at most ``work_size`` pixels a side; the boundary is then placed at full
    resolution on the bilinearly upsampled distance map, and each pixel of its rim and halo is
    re-decided by its own mix of the garment's and the table's colours next to it
    (:func:`graphcloth.mask_boundary.replace_boundary`; not under strong JPEG, whose blocks
    smear colour across the boundary).

    Parameters
    ----------
    image
        ``uint8`` RGB image, shape ``(H, W, 3)``.
    border, threshold, min_area_fraction, second_component_ratio, work_size
        As for :func:`graphcloth.masks.garment_mask` (pixels, robust standard deviations,
        fractions of the image and of the largest region, pixels).
    min_confidence
        Confidence (see :class:`MaskEstimate`) below which the estimate lists a doubt.
    refine
        Re-place the boundary with GrabCut (OpenCV; colour models of garment and table, about
        0.2 s at 160 x 160 pixels), seeded with the mask: garment well inside it, table well
        outside. It recovers boundaries smeared by JPEG's subsampled colour. ``None``: only
        when the confidence is below ``min_confidence``; before the learned mask joins it.
    learned
        Join the learned mask network's garment (:mod:`graphcloth.mask_model`, run on the image
        shrunk to at most 320 pixels a side: 26 ms at 160 x 160, 51 ms from 640 x 480, one thread)
        with the distance thresholds' mask: the learned region, with the thresholds' mask
        deciding its boundary band (one pixel at 160 pixels a side, four at 640). Where the
        two disagree (IoU below 0.5) the thresholds' mask is kept with a doubt, unless the
        learned region is sure of itself (mean probability at least 0.85) and the thresholds
        are not (confidence below 0.5); where the thresholds find no garment, the learned mask
        alone (unless it finds none, or two garments), with confidence 0 and a doubt. The
        confidence and its doubts stay the thresholds'. ``None``: under strong JPEG (the
        blockiness test), where the thresholds lose the boundary in the blocks' colour smear,
        and only where the thresholds' mask is doubtful (confidence below ``min_confidence``)
        or refused.

    Returns
    -------
    MaskEstimate
        The ``bool`` ``(H, W)`` mask, its confidence and its doubts.

    Raises
    ------
    MaskError
        No garment found (the message says when the frame itself may be garment), several
        large regions, or a mask touching all borders.
        Also when the mask found breaks the one-garment rule of
        :func:`graphcloth.graphs.region.single_garment` (several regions, too thin).
    robots.checks.ArgumentValueError, robots.checks.ArgumentTypeError
        An option outside its range: ``border`` in [1, min(H, W) / 4], ``threshold`` in (0, 1000],
        ``min_area_fraction`` in (0, 1], ``second_component_ratio`` and ``min_confidence`` in
        [0, 1], ``work_size`` in [16, 8192].
    """
    image = validate_image(image)
    h, w = image.shape[:2]
    check_integer(border, "border", minimum=1, maximum=max(1, min(h, w) // 4))
    check_number(threshold, "threshold", minimum=0, maximum=1000, low_open=True)
    check_number(min_area_fraction, "min_area_fraction", minimum=0, maximum=1, low_open=True)
    check_number(second_component_ratio, "second_component_ratio", minimum=0, maximum=1)
    check_integer(work_size, "work_size", minimum=16, maximum=8192)
    check_number(min_confidence, "min_confidence", minimum=0, maximum=1)
    for name, value in (("refine", refine), ("learned", learned)):
        if value is not None and not isinstance(value, bool):
            raise ArgumentTypeError(f"{name} must be True, False or None, got {value!r}")
    jpeg = min(h, w) >= 16 and _blockiness(image) > _JPEG_BLOCKINESS
    use_learned = jpeg if learned is None else learned
    options = (border, threshold, min_area_fraction, second_component_ratio, work_size)
    try:
        estimate, doubts = _by_thresholds(image, *options, min_confidence, refine, jpeg)
    except MaskError as error:
        if not use_learned:
            raise
        return _learned_alone(image, error, min_area_fraction, second_component_ratio)
    # The thresholds' confident masks are kept: there the join won nothing on tuning
    # (200-299, 5200-5299 at 160 x 160 and 640 x 480, JPEG and all corruptions) and lost
    # masks at 640 x 480 under all corruptions.
    if not use_learned or (learned is None and estimate.confidence >= min_confidence):
        return estimate
    return _with_learned(image, estimate, doubts)


def _by_thresholds(
    image: np.ndarray,
    border: int,
    threshold: float,
    min_area_fraction: float,
    second_component_ratio: float,
    work_size: int,
    min_confidence: float,
    refine: bool | None,
    jpeg: bool,
) -> tuple[MaskEstimate, list[str]]:
    """The distance thresholds' estimate (the options as :func:`estimate_garment_mask`'s;
    ``jpeg``: the image is strongly JPEG-compressed), and its doubts other than its shape's."""
    h, w = image.shape[:2]
    scale = min(1.0, work_size / max(h, w))
    small = (
        image
        if scale == 1.0
        else cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    )
    sh, sw = small.shape[:2]
    b = max(int(round(border * scale)), 1)
    chroma_floor = _JPEG_CHROMA_FLOOR if jpeg else _CHROMA_FLOOR
    (shadowless, plain), (sharp_shadowless, sharp_plain) = _distances(
        small, b, chroma_floor=chroma_floor, segments=_JPEG_TONE_SEGMENTS if jpeg else 0
    )
    doubts: list[str] = []
    # Table patches lifted above the threshold (JPEG blocks, blur) lie well below the garment.
    share = _JPEG_GARMENT_SHARE if jpeg else _GARMENT_SHARE
    stripe = _JPEG_STRIPE if jpeg else _STRIPE
    level = _level(shadowless, threshold)
    regions, errors = [], []
    levels = (level, _level(plain, threshold))
    for values, value_level in zip((shadowless, plain), levels, strict=True):
        try:
            found = _largest_region(values > value_level, min_area_fraction, second_component_ratio)
        except MaskError as error:
            found = np.zeros(values.shape, bool)
            errors.append(error)
        regions.append(found)
    if len(errors) == 2:
        raise errors[0]
    region, plain_region = regions
    plain_level = levels[1]
    distance, sharp = shadowless, sharp_shadowless
    if region.sum() < 0.5 * plain_region.sum():
        distance, region, level, sharp = plain, plain_region, plain_level, sharp_plain
        doubts.append("the garment is coloured like the table in shadow")
    region = _without_table_patches(region, distance, level, share=share, stripe=stripe)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    # The boundary lies half-way between background and garment: boundary pixels mix both
    # colours, and the low threshold alone would take in that one-pixel halo.
    edge_level = max(level, 0.5 * float(median(sharp[region][::7])))
    region = fill_holes(region)
    rim = region & ~cv2.erode(region.view(np.uint8), kernel).astype(bool)
    region &= ~(rim & (sharp <= edge_level))
    reach = max(1, int(round(_NOTCH * np.sqrt(region.sum()))))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1,) * 2)
    closed = cv2.morphologyEx(region.view(np.uint8), cv2.MORPH_CLOSE, disc).astype(bool)
    region |= closed & (plain > plain_level)
    # After the notch closing, which would fill a narrow slit back.
    region = without_table_slits(region, sharp <= level)
    confidence = _stability(distance, level, region)
    if confidence < min_confidence:
        doubts.append(f"low confidence {confidence:.2f}: the mask changes with the threshold")
    refined = refine if refine is not None else confidence < min_confidence
    if refined:
        region = _grab_cut(small, region)
    base_doubts = list(doubts)
    doubts.extend(shape_doubts(region))
    if refined and scale < 1.0:
        full = cv2.resize(region.astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR)
        mask = full > 0.5
    elif scale == 1.0:
        mask = region
    else:
        mask = _full_resolution(sharp, region, edge_level, (h, w), scale)
    if not jpeg:
        # Each rim and halo pixel by its own mix of garment and table colour: the distance
        # thresholds took dark garments' rims for shadow and bright ones' halos for garment.
        # Strong JPEG smears colour across the boundary's blocks: its boundary stays.
        # A rim pixel beside a cast shadow mixes the garment with the table as lit.
        mask = replace_boundary(image, mask, lit_table(image, border))
    return MaskEstimate(_one_garment(mask), confidence, tuple(doubts)), base_doubts


def _learned_probability(image: np.ndarray) -> np.ndarray:
    """Each pixel's garment probability by the learned mask network
    (:func:`graphcloth.mask_model.garment_probability`), found on the image shrunk to at most
    ``_LEARNED_SIZE`` pixels a side and upsampled bilinearly to the image's size: float32
    (H, W)."""
    from graphcloth.mask_model import garment_probability

    h, w = image.shape[:2]
    scale = min(1.0, _LEARNED_SIZE / max(h, w))
    if scale == 1.0:
        return garment_probability(image)
    small = cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    return cv2.resize(garment_probability(small), (w, h), interpolation=cv2.INTER_LINEAR)


def _learned_alone(
    image: np.ndarray, error: MaskError, min_area_fraction: float, second_component_ratio: float
) -> MaskEstimate:
    """The learned mask where the thresholds found none (``error``): confidence 0, and a doubt
    that says so. ``error`` is raised again where the network finds no garment either, or one
    under ``min_area_fraction`` of the image, or a second region above
    ``second_component_ratio`` of the largest (two garments: the one-garment rule holds)."""
    from graphcloth.mask_model import learned_region

    probability = _learned_probability(image)
    try:
        largest_region(probability > 0.5, min_area_fraction, second_component_ratio)
        mask = _one_garment(learned_region(probability))
    except MaskError:
        raise error from None
    doubt = f"the thresholds found no garment ({error}): the learned mask alone"
    return MaskEstimate(mask, 0.0, (doubt, *shape_doubts(mask)))


def _with_learned(image: np.ndarray, estimate: MaskEstimate, doubts: list[str]) -> MaskEstimate:
    """The thresholds' ``estimate`` (``doubts``: its doubts other than its shape's) joined with
    the learned mask: the learned region, whose boundary band (1/``_LEARNED_BAND`` of the
    image's longer side) the thresholds' mask decides. Where the two disagree (IoU
    below ``_LEARNED_AGREEMENT``) the learned region alone when it is sure of itself (mean
    probability at least ``_LEARNED_SURE``) and the thresholds are not (confidence below
    ``_THRESHOLDS_UNSURE``), else the thresholds' mask; either way with a doubt. The
    thresholds' mask with a doubt where the learned mask is refused."""
    from graphcloth.mask_model import learned_region

    thresholds = estimate.mask
    try:
        probability = _learned_probability(image)
        learned = learned_region(probability)
    except MaskError as error:
        return MaskEstimate(
            thresholds,
            estimate.confidence,
            (*estimate.doubts, f"the learned mask was refused ({error})"),
        )
    agreement = float((learned & thresholds).sum() / max((learned | thresholds).sum(), 1))
    if agreement >= _LEARNED_AGREEMENT:
        # Its boundary is a pixel or two off at 160 px; the thresholds' is right where JPEG
        # has not smeared it, and the smear lies beyond that band.
        h, w = image.shape[:2]
        reach = max(1, int(round(max(h, w) / _LEARNED_BAND)))
        disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1,) * 2)
        near = cv2.dilate(learned.view(np.uint8), disc).view(bool)
        core = cv2.erode(learned.view(np.uint8), disc).view(bool)
        count, labels, areas = component_areas(((thresholds & near) | core).view(np.uint8), 8)
        mask = fill_holes(labels == 1 + int(np.argmax(areas[1:])))
    elif float(probability[learned].mean()) >= _LEARNED_SURE and (
        estimate.confidence < _THRESHOLDS_UNSURE
    ):
        # The thresholds took part of the garment or of the table, and knew it.
        mask = learned
        doubts = [
            *doubts,
            f"the learned mask disagrees with the thresholds' (IoU {agreement:.2f}): taken",
        ]
    else:
        # The network took another region (the table, a garment of its colour).
        doubt = f"the learned mask disagrees with the thresholds' (IoU {agreement:.2f})"
        return MaskEstimate(thresholds, estimate.confidence, (*estimate.doubts, doubt))
    try:
        return MaskEstimate(_one_garment(mask), estimate.confidence, (*doubts, *shape_doubts(mask)))
    except MaskError as error:
        doubt = f"the learned mask was refused ({error})"
        return MaskEstimate(thresholds, estimate.confidence, (*estimate.doubts, doubt))


def _full_resolution(
    sharp: np.ndarray, region: np.ndarray, edge_level: float, shape: tuple[int, int], scale: float
) -> np.ndarray:
    """The mask at full resolution ``shape`` (H, W): the boundary from the upsampled distance
    map ``sharp``, near the ``region`` found (both at the working resolution).

    Where the working image is the full one shrunk by a power of two, only the region's box
    (and a margin for the band and the interpolation) is upsampled: each output pixel's
    source position and weights are the same in the box as in the whole image, so the values
    are too (``tests/test_photo_mask_full.py`` compares both)."""
    h, w = shape
    sh, sw = region.shape
    band = np.ones((2 * max(int(round(1.5 / scale)), 1) + 1,) * 2, np.uint8)
    factor = w // sw
    x, y, box_w, box_h = cv2.boundingRect(region.view(np.uint8))
    exact = factor in (2, 4, 8) and w == factor * sw and h == factor * sh and box_w > 0
    if exact:
        # Margin, working pixels: the band's reach and two pixels of interpolation.
        margin = -(-band.shape[0] // (2 * factor)) + 2
        y0, x0 = max(y - margin, 0), max(x - margin, 0)
        y1, x1 = min(y + box_h + margin, sh), min(x + box_w + margin, sw)
        part = (slice(y0, y1), slice(x0, x1))
        size = (factor * (x1 - x0), factor * (y1 - y0))
    else:
        part, size = (slice(None), slice(None)), (w, h)
    source = np.ascontiguousarray(sharp[part])
    full_distance = cv2.resize(source, size, interpolation=cv2.INTER_LINEAR)
    seed = np.ascontiguousarray(region[part]).view(np.uint8)
    full_region = cv2.resize(seed, size, interpolation=cv2.INTER_NEAREST)
    near = cv2.dilate(full_region, band) > 0
    inside = cv2.erode(full_region, band) > 0
    found = ((full_distance > edge_level) & near) | inside
    if not exact:
        return found
    mask = np.zeros((h, w), bool)
    mask[factor * y0 : factor * y1, factor * x0 : factor * x1] = found
    return mask


def _one_garment(mask: np.ndarray) -> np.ndarray:
    """The found mask under the library's one-garment rule (specks dropped; several garments or
    a too-thin one refused), the rule every entry point applies."""
    # Imported here: graphcloth.graphs.region imports validate_mask from this module.
    from graphcloth.graphs.region import GraphError, single_garment

    try:
        return single_garment(mask)
    except GraphError as error:  # a mask function's refusals are MaskErrors, callers catch them
        raise MaskError(f"the garment mask found breaks the one-garment rule: {error}") from error


# The learned mask network's working size, pixels a side at most: at 640 x 480 it won more
# masks on tuning run on the image shrunk to 320 x 240 than to 160 x 120 (its training size).
_LEARNED_SIZE = 320
# The band round the learned region's boundary that the thresholds' mask decides: a pixel at
# 160 pixels a side (1/160 of the longer side; 2 px bands lost masks at 160 x 160 on tuning,
# 4 px bands at 640 x 480 won more than 2 px).
_LEARNED_BAND = 160
# IoU with the thresholds' mask below which the two masks are taken as disagreeing: on tuning
# seeds 200-299 under JPEG the learned mask took another region on two images (IoU 0.04, 0.06
# with the truth). Then it is taken only when its mean probability is at least _LEARNED_SURE
# and the thresholds' confidence below _THRESHOLDS_UNSURE: on tuning (200-299, 5200-5299,
# JPEG and all) it was right at mean probability 0.90-0.95 (the thresholds' confidence
# 0.00-0.18), wrong at 0.60-0.85.
_LEARNED_AGREEMENT = 0.5
_LEARNED_SURE = 0.85
_THRESHOLDS_UNSURE = 0.5
# Floors on the background's spreads: a flat synthetic backdrop has none. JPEG quantises
# the chromaticity of flat table patches by more, block by block.
_CHROMA_FLOOR = 0.004
_JPEG_CHROMA_FLOOR = 0.008
# Blockiness (see _blockiness) above which an image is taken as strongly JPEG-compressed:
# uncompressed renderings and photographs without blocks measure 0.8-1.3.
_JPEG_BLOCKINESS = 1.4
# Under strong JPEG the table is also modelled by the colours of this many parts of the frame
# (two per side): JPEG turns its shading into flat terraces, which were taken for garment.
_JPEG_TONE_SEGMENTS = 8
# Pixels of the region found are kept where their distance exceeds this share of the
# region's median distance: table patches that JPEG blocks or blur lift above the
# threshold stay below it. JPEG-compressed images get the higher share.
_GARMENT_SHARE = 0.3
_JPEG_GARMENT_SHARE = 0.5
# Gaps in what clears that share narrower than this share of the garment's size (the
# square root of its area) are garment: stripes and checks of a table-like colour. Under
# strong JPEG, 4:2:0 chroma smear lifts the table in armpits, leg gaps and necklines above
# the level (a halo a chroma block wide, below the share): the wider closing filled those
# concavities back with it.
_STRIPE = 0.06
_JPEG_STRIPE = 0.03
# Notches in the outline narrower than this share of the garment's size (the square root
# of its area), whose pixels are unlike the table, are closed: dark stripes or checks at the
# edge look like the table in shadow.
_NOTCH = 0.02


def _level(distance: np.ndarray, threshold: float) -> float:
    """The garment threshold: ``threshold``, or Otsu's between table and garment where the
    table's own distances reach higher (JPEG blocks, strong noise)."""
    values = np.log1p(distance[::2, ::2]).astype(np.float32)
    top = float(values.max())
    if top <= 0:
        return threshold
    scaled = np.clip(values / top * 255.0, 0, 255).astype(np.uint8)
    otsu, _ = cv2.threshold(scaled, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    return max(threshold, float(np.expm1(otsu / 255.0 * top)))


def _distances(
    small: np.ndarray, border: int, *, chroma_floor: float = _CHROMA_FLOOR, segments: int = 0
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Per-pixel distances to the background, in its robust spreads, float32 (H, W) each:
    with shadows allowed for (chromaticity, and brightness outside what a shadow explains),
    and plain (chromaticity and brightness); first on the image smoothed over about a JPEG
    block at 160 pixels, against noise and block edges, for finding the garment, then
    without that smoothing, for placing its boundary. ``chroma_floor`` is the least
    chromaticity spread the background is given; ``segments``, the frame's parts whose
    colours may be further table tones (:func:`graphcloth.table_distance.table_distances`)."""
    sh, sw = small.shape[:2]
    # One median filter (against salt noise) for both: the smoothing comes after it.
    rgb = cv2.medianBlur(small, 3).astype(np.float32)
    smooth = cv2.GaussianBlur(rgb, (0, 0), max(0.8, 0.004 * max(sh, sw)))
    return (
        table_distances(smooth, border, chroma_floor, segments=segments),
        table_distances(rgb, border, chroma_floor, segments=segments),
    )


def _without_table_patches(
    region: np.ndarray, distance: np.ndarray, level: float, *, share: float, stripe: float
) -> np.ndarray:
    """The region less the table patches in it: its pixels whose distance exceeds ``share``
    of its median (and ``level``), closed over gaps up to ``stripe`` of the garment's size
    (a texture's stripes or checks close to the table's colour stay garment), the largest
    part, holes filled. The region itself when the cut would keep less than half of it."""
    filled = fill_holes(region)
    cut = max(level, share * float(median(distance[region][::7])))
    reach = max(1, int(round(stripe * np.sqrt(filled.sum()))))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1,) * 2)
    # Only pixels of ``filled`` are kept: the closing there sees no farther than ``reach``
    # beyond its box, and the 3 x 3 clean-up 2 px, so it runs on the box grown by that much
    # (OpenCV's morphology leaves out what lies beyond the image: the same values).
    x, y, w, h = cv2.boundingRect(filled.view(np.uint8))
    grow = reach + 2
    y0, x0 = max(y - grow, 0), max(x - grow, 0)
    box = (slice(y0, y + h + grow), slice(x0, x + w + grow))
    inside = filled[box]
    kept = close_by_disc(((distance[box] > cut) & inside).view(np.uint8), disc)
    try:
        part = _largest_region(kept.astype(bool) & inside, 0.0, 1.0)
    except MaskError:
        return region  # nothing clears the cut
    kept = np.zeros_like(filled)
    kept[box] = part
    kept = fill_holes(kept)
    return kept if kept.sum() >= 0.5 * filled.sum() else region


def _blockiness(image: np.ndarray) -> float:
    """How much more the image changes across JPEG's 8-pixel block edges than elsewhere: the
    largest, over Y, Cr and Cb, of the mean absolute step across block edges over that
    between other neighbouring pixels (smaller of columns and rows); about 1 without blocks."""
    ratios = []
    # The YCrCb planes stay uint8: their absolute steps and sums are exact integers
    # (graphcloth.block_steps: all three planes, rows and columns in one pass).
    ycrcb = cv2.cvtColor(image, cv2.COLOR_RGB2YCrCb)
    height, width = ycrcb.shape[:2]
    row_sums, column_sums = step_sums(ycrcb)
    for plane in range(3):
        per_axis = []
        # One sum per pair of rows (width steps each), one per pair of columns (height steps).
        for sums, count in ((row_sums[plane], width), (column_sums[plane], height)):
            at_edge = np.arange(len(sums)) % 8 == 7
            edge_mean = sums[at_edge].sum() / (at_edge.sum() * count)
            other_mean = sums[~at_edge].sum() / ((~at_edge).sum() * count)
            per_axis.append(float(edge_mean) / max(float(other_mean), 1e-6))
        ratios.append(min(per_axis))
    return float(max(ratios))


def _largest_region(
    binary: np.ndarray, min_area_fraction: float, second_component_ratio: float
) -> np.ndarray:
    """The largest region of a cleaned binary image; errors when none or several large."""
    sh, sw = binary.shape
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
    binary = cv2.morphologyEx(binary.astype(np.uint8), cv2.MORPH_OPEN, kernel)
    binary = cv2.morphologyEx(binary, cv2.MORPH_CLOSE, kernel)
    # Regions lie within the cleaned image's bounding box: label only that (the same labels,
    # in the same raster order, and areas), and paste the region back.
    x, y, w, h = cv2.boundingRect(binary)
    box = (slice(y, y + h), slice(x, x + w))
    if w == 0:  # nothing left: the background alone
        count, labels, areas = 1, None, np.zeros(1, np.int64)
    else:
        count, labels, areas = component_areas(np.ascontiguousarray(binary[box]), 8)
    if count < 2:
        raise MaskError(
            "no garment found: nothing in the image differs from its frame (the frame is the "
            "background sample: a garment that covers the frame, or an image without one, "
            "gives this)"
        )
    areas = areas[1:]
    order = np.argsort(areas)[::-1]
    largest = int(areas[order[0]])
    if largest < min_area_fraction * sh * sw:
        raise MaskError(
            f"no garment found: the largest region unlike the image's frame covers "
            f"{largest / (sh * sw):.2%} of the image, below {min_area_fraction:.0%} (the frame is "
            "the background sample: a garment that covers the frame, or an image without one, "
            "gives this)"
        )
    if len(order) > 1 and areas[order[1]] > second_component_ratio * largest:
        raise MaskError(
            f"several large regions found ({areas[order[1]] / largest:.0%} and 100% of the"
            " largest): expected one garment"
        )
    region = np.zeros((sh, sw), bool)
    region[box] = labels == order[0] + 1
    return region


def _grab_cut(image: np.ndarray, region: np.ndarray) -> np.ndarray:
    """The garment by GrabCut seeded with ``region``: sure garment and sure table beyond 4 %
    of the garment's size inside and outside its boundary, three iterations; the largest
    region, holes filled."""
    reach = max(3, int(0.04 * np.sqrt(region.sum())))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * reach + 1,) * 2)
    seeds = np.full(region.shape, cv2.GC_PR_BGD, np.uint8)
    seeds[region] = cv2.GC_PR_FGD
    seeds[cv2.erode(region.view(np.uint8), disc).astype(bool)] = cv2.GC_FGD
    seeds[~cv2.dilate(region.view(np.uint8), disc).astype(bool)] = cv2.GC_BGD
    models = np.zeros((1, 65)), np.zeros((1, 65))
    bgr = np.ascontiguousarray(image[..., ::-1])
    # GrabCut's k-means starts from OpenCV's global random state: seed it, so that the same
    # image gives the same mask on every call (it did not: hundreds of pixels moved).
    cv2.setRNGSeed(0)
    cv2.grabCut(bgr, seeds, None, *models, 3, cv2.GC_INIT_WITH_MASK)
    garment = ((seeds == cv2.GC_FGD) | (seeds == cv2.GC_PR_FGD)).astype(np.uint8)
    count, labels, areas = component_areas(garment, 8)
    if count < 2:
        return region
    return fill_holes(labels == 1 + int(np.argmax(areas[1:])))


def _stability(distance: np.ndarray, threshold: float, region: np.ndarray) -> float:
    """IoU of the filled largest regions at 0.7 and 1.4 times the threshold (0 if either
    has no garment)."""
    masks = []
    for factor in (0.7, 1.4):
        try:
            masks.append(fill_holes(_largest_region(distance > factor * threshold, 0.0, 1.0)))
        except MaskError:
            return 0.0
    low, high = masks
    return float((low & high).sum() / max((low | high).sum(), 1))
