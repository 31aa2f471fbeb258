"""Fragment joining: the fragments of one item made one area again, by the encoder's features.

Colour edges cut a patterned or shaded item into several fragments
(:func:`~graphcloth.segment.regions.cloth_fragments`), and an area that holds one fragment of
an item covers only that share of it. The patch encoder sees texture over 16-pixel patches, so
the fragments of one fabric have close mean patch embeddings where a colour edge inside a
pattern lies, and farther ones where two fabrics meet. :func:`join_fragments` merges
neighbouring fragments greedily, the closest pair first (cosine similarity of their mean
embeddings, recomputed for the merged fragment: average linkage), while the pair is at least
``min_similarity`` alike and the whole boundary between the two groups has (almost) no depth
step — a step is where one item lies on another, so it is not joined across, even for one
look, unless the step is a fold's (``fold_similarity``: near-identical looks and a mean depth
difference along the boundary of about one cloth layer). Each joined area keeps its weakest
link (:func:`link_confidence`), which caps its confidence. The threshold is chosen on tuning
scenes with the area confidence (:mod:`graphcloth.segment.calibrate`).
:func:`fill_near` then gives the colour-edge pixels next to an area (both sides of an edge are
edge pixels, so the one next to an area belongs to it) that area's label.
"""

from __future__ import annotations

import heapq

import numpy as np
from scipy import ndimage

from robots.checks import ArgumentValueError, check_integer, check_number

from .mixtures import piece_mismatch


def _offsets(reach_px: int) -> list[tuple[int, int]]:
    """Offsets (dy >= 0) along rows, columns and diagonals, up to ``reach_px`` pixels away."""
    diagonal = max(int(reach_px / np.sqrt(2.0)), 1)
    straight = [(0, d) for d in range(1, reach_px + 1)] + [(d, 0) for d in range(1, reach_px + 1)]
    return straight + [(d, e * d) for d in range(1, diagonal + 1) for e in (1, -1)]


def _shifted(image: np.ndarray, dy: int, dx: int) -> tuple[np.ndarray, np.ndarray]:
    """(image[p], image[p + (dy, dx)]) over every p where both lie in the image."""
    h, w = image.shape
    rows, cols = slice(0, h - dy), slice(max(0, -dx), w - max(0, dx))
    moved_cols = slice(max(0, dx), w - max(0, -dx))
    return image[rows, cols], image[dy:, moved_cols]


def fragment_pairs(
    fragments: np.ndarray, depth: np.ndarray, *, step_m: float, reach_px: int = 4
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Neighbouring fragments, the share of their boundary at a depth step and its mean gap.

    Parameters
    ----------
    fragments : (H, W) int >= 0, 0 = no fragment
    depth : (H, W) float, metres
    step_m : float > 0, a depth difference above this across the boundary is a step, metres
    reach_px : int >= 1, fragments this close (along rows, columns, diagonals) are neighbours,
        pixels: a colour edge is 2 pixels wide (both sides marked), and the edge zones of a
        checked or striped fabric wider (4 on the tuning scenes: +3 points of coverage
        over 3 at the same mFDR)

    Returns
    -------
    pairs : (P, 2) int64, fragment labels a < b
    step_share : (P,) float in [0, 1], share of the pixel pairs across their boundary whose
        depths differ by more than ``step_m``
    counts : (P,) int64 >= 1, the pixel pairs across their boundary (its length, weighted by
        the offsets within reach)
    gaps : (P,) float >= 0, mean depth difference over the pixel pairs across their boundary,
        metres (a fold's two layers meet at about two cloth thicknesses, mostly within the
        step; an item lying on another shows the whole layer beneath it)
    """
    fragments, depth = np.asarray(fragments), np.asarray(depth, dtype=np.float64)
    if fragments.shape != depth.shape or fragments.ndim != 2:
        raise ArgumentValueError(
            f"fragments {fragments.shape} and depth {depth.shape} must be equal 2-D shapes"
        )
    check_number(step_m, "step_m", minimum=0.0, low_open=True)
    check_integer(reach_px, "reach_px", minimum=1)
    base = int(fragments.max(initial=0)) + 1
    keys, gaps = [], []
    for dy, dx in _offsets(reach_px):
        if dy >= fragments.shape[0] or abs(dx) >= fragments.shape[1]:
            continue  # a reach beyond the image: no pixel pair at that offset
        a, b = _shifted(fragments, dy, dx)
        da, db = _shifted(depth, dy, dx)
        across = (a > 0) & (b > 0) & (a != b)
        low, high = np.minimum(a[across], b[across]), np.maximum(a[across], b[across])
        keys.append(low.astype(np.int64) * base + high)
        gaps.append(np.abs(da[across] - db[across]))
    keys, gaps = np.concatenate(keys), np.concatenate(gaps)
    unique, inverse = np.unique(keys, return_inverse=True)
    counts = np.bincount(inverse)
    share = np.bincount(inverse, weights=gaps > step_m) / counts
    mean_gap = np.bincount(inverse, weights=gaps) / counts
    pairs = np.stack([unique // base, unique % base], axis=1)
    return pairs, share, counts.astype(np.int64), mean_gap


def _linear_weights(size_out: int, size_in: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bilinear resampling along one axis as OpenCV's INTER_LINEAR does it (pixel centres).

    Returns (first source index, second source index, weight of the second), each
    (size_out,); the first's weight is one minus the second's.
    """
    source = (np.arange(size_out) + 0.5) * (size_in / size_out) - 0.5
    first = np.floor(source).astype(np.int64)
    weight = source - first
    weight[first < 0] = 0.0
    first = np.clip(first, 0, size_in - 1)
    weight[first >= size_in - 1] = 0.0
    return first, np.minimum(first + 1, size_in - 1), weight


def fragment_feature_sums(fragments: np.ndarray, features: np.ndarray) -> np.ndarray:
    """Per-fragment sums of the patch features, brought (bilinearly) to the fragments' pixels.

    The bilinear upsampling is linear, so each fragment's sum is its pixels' interpolation
    weights on the patch grid (four patches per pixel) times the patch features: one weighted
    count over the pixels and one matrix product, not D upsampled images.

    Parameters
    ----------
    fragments : (H, W) int >= 0
    features : (D, h, w) float, patch features of the same view

    Returns
    -------
    (F + 1, D) float64, row f = the sum over fragment f's pixels (row 0: unfragmented pixels)
    """
    fragments, features = np.asarray(fragments), np.asarray(features, dtype=np.float64)
    if features.ndim != 3 or fragments.ndim != 2:
        raise ArgumentValueError(
            f"features must be (D, h, w) and fragments (H, W), got {features.shape}, "
            f"{fragments.shape}"
        )
    depth, rows, cols = features.shape
    count = int(fragments.max(initial=0)) + 1
    top, bottom, down = _linear_weights(fragments.shape[0], rows)
    left, right, across = _linear_weights(fragments.shape[1], cols)
    weights = np.zeros(count * rows * cols)
    base = fragments.astype(np.int64) * (rows * cols)
    for row, row_weight in ((top, 1.0 - down), (bottom, down)):
        for col, col_weight in ((left, 1.0 - across), (right, across)):
            index = base + row[:, None] * cols + col[None, :]
            share = row_weight[:, None] * col_weight[None, :]
            weights += np.bincount(index.ravel(), weights=share.ravel(), minlength=weights.size)
    return weights.reshape(count, rows * cols) @ features.reshape(depth, rows * cols).T


def join_fragments(
    pairs: np.ndarray,
    step_share: np.ndarray,
    counts: np.ndarray,
    feature_sums: np.ndarray,
    candidates: np.ndarray,
    *,
    min_similarity: float,
    max_step_share: float,
    gaps: np.ndarray | None = None,
    fold_similarity: float | None = None,
    fold_gap_m: float = 0.005,
    textured: np.ndarray | None = None,
    texture_similarity: float | None = None,
    texture_density: float = 0.4,
    mixtures: np.ndarray | None = None,
    mixture_delta_e: float | None = None,
    mixture_steps: bool = False,
    colours: np.ndarray | None = None,
    piece_px: float | None = None,
    piece_delta_e: float = 10.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Greedy average-linkage joining of neighbouring candidate fragments.

    Two groups join, the most alike first, while their mean features are at least
    ``min_similarity`` alike and at most ``max_step_share`` of the boundary *between the two
    groups* is a depth step. The boundary of a joined group is the sum of its fragments'
    boundaries, so the step share is that of the whole boundary: a group that reaches an item
    across a short flat stretch beside a long step (one item lying on another, touching it at
    one height at a corner) does not join it. (Checking only the fragment pairs that first
    touched let such joins through: on the tuning scenes 26-35 that cost 0.39 % mFDR against
    0.22 % at the same coverage; on the fit scenes 0-25, 0.94 % against 0.26 %.)

    Parameters
    ----------
    pairs, step_share, counts : from :func:`fragment_pairs`
    feature_sums : (F + 1, D), from :func:`fragment_feature_sums`
    candidates : (F + 1,) bool, the fragments that may be joined (cloth)
    min_similarity : float in [-1, 1], least cosine similarity of two groups' mean features
    max_step_share : float in [0, 1], most share of a boundary at a depth step
    gaps : (P,) float >= 0 or None, from :func:`fragment_pairs`, metres (needed by
        ``fold_similarity``)
    fold_similarity : float in [-1, 1] or None
        Two groups whose boundary is at a depth step still join (a fold: one item's top layer
        lying on its own lower layer) when they are at least this alike *and* the mean depth
        difference across their whole boundary is at most ``fold_gap_m``. A fold's layers
        meet along the fold edge, where the depth does not jump, and lie one cloth layer
        apart; a second item on top shows a step along all its edge, often over a thicker
        pile beneath. None: never join across a step
    fold_gap_m : float > 0, metres (on the fit and tuning scenes, fragment pairs of one item
        across a step: median 5 mm; of two items: 12 mm)
    textured : (F + 1, 2) float or None, per fragment [its pixels' summed colour-edge density
        (:func:`~graphcloth.segment.regions.edge_density`), its pixel count] (needed by
        ``texture_similarity``; a group's density is its pixels' mean)
    texture_similarity : float in [-1, 1] or None
        Two groups whose mean edge densities are both at least ``texture_density`` join across
        a flat boundary at this similarity where it is below ``min_similarity``: the checks or
        stripes of a patterned fabric are fragments of two colours whose means differ more
        than a plain item's parts do. Such a join counts as made at ``min_similarity`` in
        ``weakest``. None: none
    texture_density : float in [0, 1], share of colour-edge pixels around a group's pixels
    mixtures : (F + 1, 3) float or None, per fragment its pixels' summed local mean colours
        (:func:`~graphcloth.segment.regions.local_colours`, CIE Lab; a group's mixture is its
        pixels' mean, divided by the pixel count of ``textured``; needed by ``mixture_delta_e``)
    mixture_delta_e : float > 0 or None
        Two groups whose mean edge densities are both at least ``texture_density`` also join
        across a flat boundary, whatever their similarity, where their mixtures lie within
        this CIE76 distance: a check of one colour and its neighbour of the other see the same
        mixture of the fabric's two colours around them, which the mean embeddings of single
        checks do not show (on the tuning scenes the mean embeddings of one checked item's
        neighbouring checks had cosines down to 0.94). Such a join counts as made at
        ``min_similarity`` in ``weakest``. None: none
    mixture_steps : bool, such joins also across a depth step (a patterned item folded over
        itself; two items of one pattern and both its colours are rare)
    colours : (F + 1, 5) float or None, per fragment its
        :func:`~graphcloth.segment.mixtures.colour_moments` (needed by ``piece_px``)
    piece_px : float > 0 or None
        A join by look (cosine, flat or across a fold; not a mixture join) of a group smaller
        than this many pixels with a large single-coloured one is made only where their mean
        colours lie within ``piece_delta_e``
        (:func:`~graphcloth.segment.mixtures.piece_mismatch`): a piece of a few patches has
        its neighbours' mean embedding. On the tuning scenes such joins put other items'
        stripes and checks into plain items' areas (0.14 of the summed item FDR of 0.93).
        None: no such test
    piece_delta_e : float > 0, CIE76

    Returns
    -------
    group : (F + 1,) int64, each fragment's group: the smallest fragment label in it
    weakest : (F + 1,) float64, at each group's label the least similarity among the joins
        that made it (its weakest link, in [``min_similarity``, 1]); 1.0 for a fragment that
        joined nothing and at labels that are no group's
    """
    check_number(min_similarity, "min_similarity", minimum=-1.0, maximum=1.0)
    check_number(max_step_share, "max_step_share", minimum=0.0, maximum=1.0)
    check_number(fold_gap_m, "fold_gap_m", minimum=0.0, low_open=True)
    if fold_similarity is not None:
        check_number(fold_similarity, "fold_similarity", minimum=-1.0, maximum=1.0)
        if gaps is None:
            raise ArgumentValueError("fold_similarity needs the pairs' depth gaps")
    if texture_similarity is not None:
        check_number(texture_similarity, "texture_similarity", minimum=-1.0, maximum=1.0)
        check_number(texture_density, "texture_density", minimum=0.0, maximum=1.0)
        if textured is None or np.shape(textured) != (len(feature_sums), 2):
            raise ArgumentValueError("texture_similarity needs (F + 1, 2) texture sums")
    if mixture_delta_e is not None:
        check_number(mixture_delta_e, "mixture_delta_e", minimum=0.0, low_open=True)
        check_number(texture_density, "texture_density", minimum=0.0, maximum=1.0)
        if textured is None or np.shape(textured) != (len(feature_sums), 2):
            raise ArgumentValueError("mixture_delta_e needs (F + 1, 2) texture sums")
        if mixtures is None or np.shape(mixtures) != (len(feature_sums), 3):
            raise ArgumentValueError("mixture_delta_e needs (F + 1, 3) summed mixtures")
    if piece_px is not None:
        check_number(piece_px, "piece_px", minimum=0.0, low_open=True)
        check_number(piece_delta_e, "piece_delta_e", minimum=0.0, low_open=True)
        if colours is None or np.shape(colours) != (len(feature_sums), 5):
            raise ArgumentValueError("piece_px needs (F + 1, 5) colour moments")
    shades = None if piece_px is None else np.array(colours, dtype=np.float64)
    dense_joins = texture_similarity is not None or mixture_delta_e is not None
    texture = np.array(textured, dtype=np.float64) if dense_joins else None
    mixed = None if mixture_delta_e is None else np.array(mixtures, dtype=np.float64)
    gaps = np.zeros(len(step_share)) if gaps is None else np.asarray(gaps, dtype=np.float64)
    candidates = np.asarray(candidates, dtype=bool)
    sums = np.array(feature_sums, dtype=np.float64)
    pairs, step_share, counts = np.asarray(pairs), np.asarray(step_share), np.asarray(counts)
    if (
        len(candidates) != len(sums)
        or pairs.shape[0] != len(step_share)
        or len(counts) != len(step_share)
        or len(gaps) != len(step_share)
    ):
        raise ArgumentValueError(
            f"{len(candidates)} candidate flags, {len(sums)} feature rows, {pairs.shape[0]} "
            f"pairs, {len(step_share)} step shares, {len(counts)} counts and {len(gaps)} gaps "
            "do not agree"
        )
    group = np.arange(len(sums))
    weakest = np.ones(len(sums))
    # boundary[(a, b)] = [pixel pairs across it, those at a depth step, their summed depth
    # differences], a < b
    boundary: dict[tuple[int, int], list[float]] = {}
    neighbours: dict[int, set[int]] = {}
    for (a, b), share, count, gap in zip(pairs, step_share, counts, gaps, strict=True):
        if candidates[a] and candidates[b]:
            a, b = int(a), int(b)
            boundary[(a, b)] = [float(count), float(share) * float(count), float(gap) * count]
            neighbours.setdefault(a, set()).add(b)
            neighbours.setdefault(b, set()).add(a)

    def similarity(a: int, b: int) -> float:
        x, y = sums[a], sums[b]
        return float(x @ y / (np.linalg.norm(x) * np.linalg.norm(y) + 1e-12))

    def dense(a: int, b: int) -> bool:
        return (
            texture is not None
            and (texture[[a, b], 0] / texture[[a, b], 1]).min() >= texture_density
        )

    def least(a: int, b: int) -> float:
        if texture_similarity is None or not dense(a, b):
            return min_similarity
        return min(texture_similarity, min_similarity)

    def same_mixture(a: int, b: int) -> bool:
        if mixed is None or not dense(a, b):
            return False
        means = mixed[[a, b]] / texture[[a, b], 1:2]
        return bool(np.linalg.norm(means[0] - means[1]) <= mixture_delta_e)

    def push(a: int, b: int) -> None:
        count, stepped, gap = boundary[(a, b)]
        alike = similarity(a, b)
        flat = stepped <= max_step_share * count
        mixture = same_mixture(a, b) and (flat or mixture_steps)
        fold = fold_similarity is not None and alike >= max(fold_similarity, min_similarity)
        by_look = (flat and alike >= least(a, b)) or (fold and gap <= fold_gap_m * count)
        if by_look and not mixture and shades is not None:
            by_look = not piece_mismatch(
                shades[a], shades[b], piece_px=piece_px, delta_e=piece_delta_e
            )
        if mixture or by_look:
            heapq.heappush(heap, (-alike, a, b, version[a], version[b]))

    # a max-heap of (−similarity, a, b, versions); a join bumps the version of its group, so
    # stale entries are skipped when they come up
    version = np.zeros(len(sums), dtype=np.int64)
    heap: list = []
    for a, b in boundary:
        push(a, b)
    while heap:
        negative, a, b, va, vb = heapq.heappop(heap)
        if version[a] != va or version[b] != vb or group[a] != a or group[b] != b:
            continue
        keep, gone = a, b  # a < b: the group keeps the smaller label
        sums[keep] += sums[gone]
        if texture is not None:
            texture[keep] += texture[gone]
        if mixed is not None:
            mixed[keep] += mixed[gone]
        if shades is not None:
            shades[keep] += shades[gone]
        weakest[keep] = min(weakest[keep], weakest[gone], max(-negative, min_similarity))
        weakest[gone] = 1.0
        group[group == gone] = keep
        version[keep] += 1
        del boundary[(keep, gone)]
        merged = (neighbours.pop(gone, set()) | neighbours.get(keep, set())) - {keep, gone}
        neighbours[keep] = merged
        for other in merged:
            neighbours[other].discard(gone)
            neighbours[other].add(keep)
            low, high = min(keep, other), max(keep, other)
            moved = boundary.pop((min(gone, other), max(gone, other)), None)
            if moved is not None:
                total = boundary.setdefault((low, high), [0.0, 0.0, 0.0])
                for k in range(3):
                    total[k] += moved[k]
            push(low, high)
    return group, weakest


def link_confidence(weakest: np.ndarray, min_similarity: float) -> np.ndarray:
    """A joined area's confidence in its weakest link, on the cloth probability's scale.

    A join made just at ``min_similarity`` is as doubtful as a pixel at the decoder's 0.5
    cloth threshold, one of identical looks (similarity 1) is sure: the confidence rises
    linearly from 0.5 to 1 between them. An area's confidence is then the lesser of its mean
    cloth probability and this, so that the calibrated threshold can drop the joined areas
    whose doubtful link may straddle two items, and keep their sure neighbours (a stricter
    ``min_similarity`` would instead split every area at that similarity).

    Parameters
    ----------
    weakest : (N,) float in [``min_similarity``, 1], from :func:`join_fragments`
    min_similarity : float in [-1, 1], the joining's similarity

    Returns
    -------
    (N,) float in [0.5, 1]
    """
    weakest = np.asarray(weakest, dtype=np.float64)
    check_number(min_similarity, "min_similarity", minimum=-1.0, maximum=1.0)
    if (weakest < min_similarity - 1e-12).any() or (weakest > 1.0 + 1e-12).any():
        raise ArgumentValueError(
            f"weakest links must lie in [{min_similarity}, 1], got {weakest.min()}..{weakest.max()}"
        )
    if min_similarity >= 1.0:
        return np.ones_like(weakest)  # only identical looks join: every link is sure
    return 0.5 + 0.5 * (weakest - min_similarity) / (1.0 - min_similarity)


def fill_near(labels: np.ndarray, fillable: np.ndarray, *, reach_px: int) -> np.ndarray:
    """Unlabelled ``fillable`` pixels within ``reach_px`` of a label take the nearest label.

    Parameters
    ----------
    labels : (H, W) int >= 0, 0 = unlabelled
    fillable : (H, W) bool (e.g. cloth off the depth steps)
    reach_px : int >= 0, Euclidean distance, pixels (1: the edge pixels next to an area)

    Returns
    -------
    (H, W) int
    """
    labels, fillable = np.asarray(labels), np.asarray(fillable, dtype=bool)
    if labels.shape != fillable.shape or labels.ndim != 2:
        raise ArgumentValueError(
            f"labels {labels.shape} and fillable {fillable.shape} must be equal 2-D shapes"
        )
    check_integer(reach_px, "reach_px", minimum=0)
    if reach_px == 0 or not (labels > 0).any():
        return labels
    distance, (rows, cols) = ndimage.distance_transform_edt(labels == 0, return_indices=True)
    near = (labels == 0) & fillable & (distance <= reach_px)
    return np.where(near, labels[rows, cols], labels)
