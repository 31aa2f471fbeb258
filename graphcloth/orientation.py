"""A garment's frame from its mask: which way is up, at any rotation, back side up or not.

Garments lie about left-right symmetric, so the up direction lies along one of the mask's
reflection-symmetry axes (or its principal axis, for socks). Each candidate axis, both ways
along it and turned by 90 degrees, and every 10 degrees besides (a sleeve folded under breaks
the symmetry), gives an upright *canonical view* of the mask; the category
classifier (:mod:`graphcloth.category`), trained on views at the four quarter turns, says how
likely each view is upright and of which category. The most likely upright view gives up and
the category together.

Left and right are the garment's own as worn, for a garment lying **front side up**: a
silhouette cannot tell front from back for a left-right symmetric garment, so ``mirrored`` is
reported as unknown (``None``) with confidence 0.5, and a plan's "left sleeve" is the one on
the image's left when the garment is turned upright.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from graphcloth.canonical_views import PreparedMask, canonical_view, prepare_mask, view_at, views_at
from graphcloth.category import CategoryEstimate, MaskClassifier, load_classifier
from graphcloth.category_pair import PAIR, PairClassifier, load_pair_classifier
from graphcloth.masks import validate_mask
from graphcloth.shape_cues import (
    neck_depth,
    outwear_cues,
    shoulder_spread,
    strap_share,
)

if TYPE_CHECKING:  # torch is imported only where the encoder classifier is used
    from graphcloth.learn.category_encoder import EncoderClassifier

__all__ = [
    "LEFT_RIGHT_CONVENTION",
    "GarmentFrame",
    "Orientation",
    "canonical_view",
    "estimate_frame",
    "symmetry_axes",
    "up_vector",
]

# Candidate up directions besides the symmetry axes: every this many degrees.
_GRID_STEP_DEG = 10.0
# How much less upright (probability) a symmetry axis's view may look and still be chosen.
_AXIS_PREFERENCE = 0.1
# Categories whose top edge is straight (a waist, a towel's side), and those with a neckline.
_STRAIGHT_TOPPED = ("skirt", "towel")
_NECKED = (
    "short-sleeve-top",
    "long-sleeve-top",
    "long-sleeve-outwear",
    "vest",
    "short-sleeve-dress",
    "vest-dress",
)
# A neckline at least this deep (share of the square root of the area) is no waist or towel
# side: cap-sleeved tops (sleeves that barely leave the body) are 0.032-0.134 deep, skirts
# and towels at most 0.019 and 0.040 (tuning seeds 200000-200059, every state).
_NECK_DEPTH = 0.03
# ... and the classifier must give the necked categories together at least this probability:
# the cap-sleeved tops it took for skirts or towels had 0.0019-0.30, the skirts and towels
# with a dip as deep (drape, ragged outline) at most 0.0006 (seeds 200000-200199).
_NECKED_PROBABILITY = 0.0015
# A cap-sleeved top upside down can look like an upright towel with no neckline at either
# end (its top edge's dip under 0.03): where the view turned half round gives the necked
# categories at least this probability and that end does not bulge out (a neckline at least
# _FLIPPED_NECK_DEPTH), the garment taken for a towel is the likeliest necked category, up
# that way. On tuning seeds 220000-220199 the cap-sleeved tops found upside down measured
# 0.00004-0.039 and -0.019-0.022 (four of their eight masks pass both), the towels
# (every state, masks and rendered images' masks: 1184; 200000-200199 the same) at most
# 0.021 and, where the probability passed, at most -0.001.
_FLIPPED_NECKED_PROBABILITY = 0.002
_FLIPPED_NECK_DEPTH = 0.0
# A garment taken for a skirt whose top edge, at either end of its up axis, rises in the
# middle at least this much above the sides (a negative :func:`neck_depth`, share of the
# square root of the area) wears a collar: the collared short sleeve tops taken for skirts
# measured -0.051 to -0.07 (5 of the 7 masks and rendered images' masks on tuning seeds
# 200000-200199; the other two -0.026 and -0.039), the skirts found, every state, at least
# -0.035 (seeds 200000-200139, masks and rendered images' masks: about 1600).
_COLLAR_RISE = 0.045
# A garment taken for a towel with a strap sticking out (:func:`strap_share`) of at least this
# share of its area is one of the categories worn with a belt: the belted skirts the
# classifier took for towels had straps of 0.012-0.026, no towel had one (tuning seeds
# 200000-200199, every towel state, masks and rendered images: 1599 masks).
_STRAP_SHARE = 0.005
_BELTED = ("skirt", "trousers", "shorts")
# A garment taken for a sleeveless category to which the classifier still gives its sleeved
# counterpart at least this probability has sleeves that barely leave the body: the
# cap-sleeved dresses it took for vest-dresses had 0.36-0.44 (tuning seeds 200000-200039)
# and, of those left at 0.1, 0.025 and 0.093 (seeds 200000-200139); the vest-dresses it
# found, every state, at most 0.0029 (seeds 200000-200139; vests' short sleeve top 0.0001).
_SLEEVED_PROBABILITY = 0.01
# ... or whose shoulders spread at least this much past its chest (:func:`shoulder_spread`):
# vest-dresses and vests found, every state, at most 1.033 and 0.987, cap-sleeved dresses and
# tops taken for them 1.07-1.12 (seeds 200000-200139, masks; vests and images 200000-200149).
_SHOULDER_SPREAD = 1.05
_SLEEVED_COUNTERPART = {"vest-dress": "short-sleeve-dress", "vest": "short-sleeve-top"}
# Where the mask classifier's category is a long sleeve top or outwear, the pair classifier's
# log-odds (:mod:`graphcloth.category_pair`) and this weight times the mask classifier's
# decide between the two: on tuning seeds 200000-200139 (both categories, every state, masks
# and rendered images' masks: 4478) weights 0.5 and 1 made 103 and 77 garments right and 8
# and 3 wrong.
_PAIR_MASK_WEIGHT = 0.5
# A jacket's front panels part at the hem (0-6 cm), a pixel or two at 32 pixels: a hem notch
# (`shape_cues.hem_notch`) deeper than this share of the square root of the area adds this many
# log-odds of outwear per unit of depth beyond it. Long sleeve tops' notches measured at
# most 0.016 on masks (0.025 ragged), outwear's median 0.02; on tuning seeds 200000-200139
# (both categories, every state, masks and rendered images' masks: 4478) 0.015 and 400 made
# 27 more right and no row worse (0.012 and 200: 25; 0.015 and 1000: 34, one row worse).
_NOTCH_FREE = 0.015
_NOTCH_ODDS = 400.0
# A shirt collar spreads past the neck, a jacket's standing collar stops short of it: a top
# band (`shape_cues.top_band_width`) wider than this share of the square root of the area takes
# this many log-odds of outwear per unit of width beyond it, where the top does not rise
# like a hood (:func:`neck_depth` at least _HOOD_RISE; collars measured -0.11 at most,
# hoods mostly -0.3). Collared long sleeve tops measured 0.23-0.42, outwear 95 % under 0.27;
# on the tuning seeds above, with the notch, 0.25 and 50 made 18 more right and no row
# worse (100 and 200: 17 and 18, rows worse; 0.27 and 100: 15, one worse).
_BAND_FREE = 0.25
_BAND_ODDS = 50.0
_HOOD_RISE = -0.15


@dataclass(frozen=True)
class Orientation:
    """Which way a garment lies in its image.

    Attributes
    ----------
    up : (float, float)
        Unit vector in image coordinates (x right, y down) from the garment's bottom to its
        top (neck or waist).
    angle_deg : float
        The angle of ``up`` from the image's up (0, -1), degrees in [0, 360), clockwise on
        screen.
    confidence : float in [0, 1]
        The classifier's probability that the view turned by ``up`` is upright.
    mirrored : bool or None
        Back side up; ``None``: not decidable from a silhouette (see the module docstring).
    mirror_confidence : float in [0, 1]
    """

    up: tuple[float, float]
    angle_deg: float
    confidence: float
    mirrored: bool | None
    mirror_confidence: float


#: How a plan's "left" and "right" are meant, as written into plan JSON.
LEFT_RIGHT_CONVENTION = (
    "as worn, front side up: left is the image's left once the garment is turned upright "
    "(up at the top); a silhouette cannot tell the back side up, so mirrored is null"
)


@dataclass(frozen=True)
class GarmentFrame:
    """A garment's orientation and category, found together (see :func:`estimate_frame`)."""

    orientation: Orientation
    category: CategoryEstimate

    def to_json(self) -> dict[str, object]:
        """The frame as a JSON-ready dict: up, mirror flag, category and their confidences,
        and the left/right convention (:data:`LEFT_RIGHT_CONVENTION`)."""
        o, c = self.orientation, self.category
        return {
            "up": [o.up[0], o.up[1]],
            "up_angle_deg": o.angle_deg,
            "up_confidence": o.confidence,
            "mirrored": o.mirrored,
            "mirror_confidence": o.mirror_confidence,
            "category": c.category,
            "category_confidence": c.confidence,
            "category_doubtful": c.doubtful,
            "category_classifier": c.classifier,
            "left_right": LEFT_RIGHT_CONVENTION,
        }


def up_vector(angle_deg: float) -> np.ndarray:
    """The image-coordinate unit vector at ``angle_deg`` clockwise (on screen) from (0, -1)."""
    theta = np.deg2rad(angle_deg)
    return np.array([np.sin(theta), -np.cos(theta)])


def symmetry_axes(mask: np.ndarray, *, n_axes: int = 2, step_deg: float = 3.0) -> np.ndarray:
    """Angles (degrees in [0, 180)) of the mask's best reflection-symmetry axes, best first,
    then its principal axis: a candidate list for the up direction (each both ways).

    Symmetry of an axis is the overlap (sum of minima over sum of maxima) of the canonical
    view with its mirror image; the best ``n_axes`` local maxima, at least 20 degrees apart,
    are refined to a degree.
    """
    return _symmetry_axes(prepare_mask(validate_mask(mask)), n_axes=n_axes, step_deg=step_deg)


def _symmetry_axes(prepared: PreparedMask, *, n_axes: int, step_deg: float) -> np.ndarray:
    def scores_at(angles: np.ndarray) -> np.ndarray:
        views = views_at(prepared, angles)
        mirrors = views[:, :, ::-1]
        n_views = len(views)
        low = np.minimum(views, mirrors).reshape(n_views, -1).sum(axis=1)
        high = np.maximum(views, mirrors).reshape(n_views, -1).sum(axis=1)
        return (low / np.maximum(high, np.float32(1e-9))).astype(np.float64)

    angles = np.arange(0.0, 180.0, step_deg)
    scores = scores_at(angles)
    n = len(angles)
    peaks = [i for i in range(n) if scores[i] >= max(scores[i - 1], scores[(i + 1) % n])]
    peaks.sort(key=lambda i: -scores[i])
    chosen: list[float] = []
    for i in peaks:
        fine = angles[i] + np.arange(-step_deg, step_deg + 0.5, 1.0)
        best = float(fine[int(np.argmax(scores_at(fine)))]) % 180.0
        if all(min(abs(best - c), 180.0 - abs(best - c)) >= 20.0 for c in chosen):
            chosen.append(best)
        if len(chosen) == n_axes:
            break
    ys, xs = np.indices(prepared.source.shape, dtype=np.float64)
    w = prepared.source.astype(np.float64)
    dx, dy = xs - prepared.centre[0], ys - prepared.centre[1]
    cov = np.array([[(w * dx * dx).sum(), (w * dx * dy).sum()], [0.0, (w * dy * dy).sum()]])
    cov[1, 0] = cov[0, 1]
    major = np.linalg.eigh(cov)[1][:, -1]
    principal = float(np.rad2deg(np.arctan2(major[0], -major[1]))) % 180.0
    return np.array([*chosen, principal])


def estimate_frame(
    mask: np.ndarray,
    *,
    classifier: MaskClassifier | None = None,
    min_confidence: float = 0.6,
    category_model: EncoderClassifier | None = None,
    pair_classifier: PairClassifier | None = None,
) -> GarmentFrame:
    """Estimate a garment's up direction and category from its mask.

    Parameters
    ----------
    mask : (H, W) bool
    classifier : MaskClassifier, optional
        ``None`` loads the one shipped with the package.
    min_confidence : float in [0, 1]
        Category probability below which the estimate is marked doubtful.
    category_model : EncoderClassifier, optional
        Read the category from this classifier on the SimCLR encoder's features of the
        upright view (:mod:`graphcloth.learn.category_encoder`) instead of from the mask
        classifier; up is the mask classifier's either way.
    pair_classifier : PairClassifier, optional
        The second look at long sleeve tops against outwear
        (:mod:`graphcloth.category_pair`); ``None`` loads the one shipped with the package.

    A garment the mask classifier takes for a skirt or a towel is looked at once more:
    sleeves that barely leave the body make a top look like either at 32 pixels, and where
    one end of its up axis has a neckline (:func:`neck_depth`) and the classifier gives the
    necked categories a little probability, it is the likeliest of those, up towards the
    neckline; one taken for a towel whose view turned half round gives the necked
    categories a little probability, where that end does not bulge out, is the likeliest
    of those, up that way (a cap-sleeved top upside down). One still taken for a towel
    with a strap sticking out (:func:`strap_share`: a belt's free end, lost at 32 pixels)
    is the likeliest of the belted categories (skirt, trousers, shorts), up from their
    views. One taken for a vest-dress (a vest) to which the
    classifier still gives a short sleeve dress (top) at least ``_SLEEVED_PROBABILITY``, or
    whose shoulders spread past its chest (:func:`shoulder_spread`), has cap sleeves: the
    likeliest category but the sleeveless one. One taken for a long sleeve top or
    long sleeve outwear is one or the other as the pair classifier and the mask classifier
    say together (their log-odds summed, the mask classifier's weighted by
    ``_PAIR_MASK_WEIGHT``), with a jacket's front split and a shirt collar's width read
    from the full mask (:func:`~graphcloth.shape_cues.outwear_cues`). The encoder
    classifier's category is left as it says.

    Returns
    -------
    GarmentFrame

    Raises
    ------
    MaskError
        If ``mask`` is not a usable garment mask.
    """
    mask = validate_mask(mask)
    classifier = classifier if classifier is not None else load_classifier()
    prepared = prepare_mask(mask)
    axes = _symmetry_axes(prepared, n_axes=2, step_deg=3.0)
    symmetric = [(axis + turn) % 360.0 for axis in axes for turn in (0, 90, 180, 270)]
    # A sleeve folded under breaks the symmetry: every _GRID_STEP_DEG is a candidate too.
    candidates = symmetric + list(np.arange(0.0, 360.0, _GRID_STEP_DEG))
    views = views_at(prepared, candidates)
    # probabilities: (n_views, n_categories, 5 turns); turn 0 is upright.
    probabilities = classifier.probabilities(views)
    upright = probabilities[:, :, 0]
    best = _best_view(upright.sum(axis=1), len(symmetric))
    angle = float(candidates[best])
    per_category = upright[best] / max(float(upright[best].sum()), 1e-12)
    categories = classifier.categories
    if category_model is not None:
        per_category = category_model.probabilities(views[best : best + 1])[0]
        categories = category_model.categories
    category = categories[int(np.argmax(per_category))]
    if category in _STRAIGHT_TOPPED and category_model is None:
        # Sleeves that barely leave the body make a top look like a skirt or a towel at 32
        # pixels; its neckline, a few pixels deep, tells it from them.
        angle, per_category = _necked_instead(
            mask, prepared, classifier, angle, category, per_category
        )
        category = categories[int(np.argmax(per_category))]
    if (
        category == "skirt"
        and category_model is None
        and min(neck_depth(mask, up_vector(angle + turn)) for turn in (0.0, 180.0)) <= -_COLLAR_RISE
    ):
        # A shirt collar fills the neckline that the check above looks for, and a short
        # sleeved top upside down can look like a skirt; a collar rises above the shoulders,
        # a skirt's waist and hem do not: the likeliest necked category instead.
        best, per_category = _restricted(upright, categories, _NECKED, len(symmetric))
        angle = float(candidates[best])
        category = categories[int(np.argmax(per_category))]
    if category == "towel" and category_model is None and strap_share(mask) >= _STRAP_SHARE:
        # A belt's free end, a few pixels wide, is lost at 32 pixels and a belted skirt can
        # look like a towel; a towel has no strap: the likeliest belted category instead.
        best, per_category = _restricted(upright, categories, _BELTED, len(symmetric))
        angle = float(candidates[best])
        category = categories[int(np.argmax(per_category))]
    sleeved = _SLEEVED_COUNTERPART.get(category)
    if sleeved is not None and category_model is None:
        index = categories.index(sleeved)
        if (
            per_category[index] >= _SLEEVED_PROBABILITY
            or shoulder_spread(mask, up_vector(angle)) >= _SHOULDER_SPREAD
        ):
            # Cap sleeves are a pixel or two at 32 pixels: the likeliest category but the
            # sleeveless one (its sleeved counterpart on every tuning case).
            per_category = per_category.copy()
            per_category[categories.index(category)] = 0.0
            per_category = per_category / max(float(per_category.sum()), 1e-12)
            category = categories[int(np.argmax(per_category))]
    if category in PAIR and category_model is None:
        # A shirt collar or a hood makes a top and a jacket look alike at 32 pixels: the
        # classifier trained on those two alone has a second look.
        pair = pair_classifier if pair_classifier is not None else load_pair_classifier()
        per_category = _pair_look(
            pair,
            view_at(prepared, up_vector(angle)),
            categories,
            per_category,
            _outwear_cue_odds(mask, up_vector(angle)),
        )
        category = categories[int(np.argmax(per_category))]
    confidence = float(per_category.max())
    orientation = Orientation(
        up=tuple(float(v) for v in up_vector(angle)),
        angle_deg=angle,
        confidence=float(upright[best].sum()),
        mirrored=None,
        mirror_confidence=0.5,
    )
    estimate = CategoryEstimate(
        category=category,
        confidence=confidence,
        probabilities={c: float(p) for c, p in zip(categories, per_category, strict=True)},
        doubtful=confidence < min_confidence,
        classifier="mask-mlp" if category_model is None else "simclr-binary",
    )
    return GarmentFrame(orientation, estimate)


def _best_view(scores: np.ndarray, n_symmetric: int) -> int:
    """The candidate view that looks most upright (``scores`` (N,): upright probability of
    the categories considered), or the best symmetry axis's (the first ``n_symmetric``)
    when it looks about as upright: an axis places up to a degree, the grid to half its
    step."""
    best = int(np.argmax(scores))
    on_axis = int(np.argmax(scores[:n_symmetric]))
    return on_axis if scores[on_axis] >= scores[best] - _AXIS_PREFERENCE else best


def _restricted(
    upright: np.ndarray, categories: tuple[str, ...], allowed: tuple[str, ...], n_symmetric: int
) -> tuple[int, np.ndarray]:
    """The candidate view that looks most upright as one of the ``allowed`` categories
    (``upright`` (N, n_categories): each view's upright probabilities; see
    :func:`_best_view`) and its probabilities limited to them, renormalised."""
    allowed_mask = np.array([c in allowed for c in categories])
    best = _best_view(upright[:, allowed_mask].sum(axis=1), n_symmetric)
    per_category = np.where(allowed_mask, upright[best], 0.0)
    return best, per_category / max(float(per_category.sum()), 1e-12)


def _necked_instead(
    mask: np.ndarray,
    prepared: PreparedMask,
    classifier: MaskClassifier,
    angle: float,
    category: str,
    per_category: np.ndarray,
) -> tuple[float, np.ndarray]:
    """For a garment taken for a skirt or towel at ``angle`` (``per_category``: the
    probabilities of its view there): where the necked categories have together at least
    ``_NECKED_PROBABILITY`` and either end of the up axis has a neckline (:func:`neck_depth`
    at least ``_NECK_DEPTH``), the up angle towards it and the category probabilities of its
    view limited to the necked categories (renormalised); for a towel whose view turned
    half round gives the necked categories at least ``_FLIPPED_NECKED_PROBABILITY`` where
    that end's neckline is at least ``_FLIPPED_NECK_DEPTH``, the same turned half round;
    else ``angle`` and ``per_category``, unchanged."""
    necked = np.array([c in _NECKED for c in classifier.categories])
    turns = (0.0, 180.0)
    depths = [neck_depth(mask, up_vector(angle + turn)) for turn in turns]
    if float(per_category[necked].sum()) >= _NECKED_PROBABILITY and max(depths) >= _NECK_DEPTH:
        angle = (angle + turns[int(np.argmax(depths))]) % 360.0
        upright = classifier.probabilities(view_at(prepared, up_vector(angle))[None])[0, :, 0]
    elif category == "towel" and depths[1] >= _FLIPPED_NECK_DEPTH:
        # Upside down, a cap-sleeved top's shoulders look like a towel's corners; turned
        # half round, the classifier sees a little of the top in it.
        flipped = (angle + 180.0) % 360.0
        upright = classifier.probabilities(view_at(prepared, up_vector(flipped))[None])[0, :, 0]
        if float(upright[necked].sum()) < _FLIPPED_NECKED_PROBABILITY:
            return angle, per_category
        angle = flipped
    else:
        return angle, per_category
    upright = np.where(necked, upright, 0.0)
    return angle, upright / max(float(upright.sum()), 1e-12)


def _pair_look(
    pair: PairClassifier,
    view: np.ndarray,
    categories: tuple[str, ...],
    per_category: np.ndarray,
    cue_odds: float,
) -> np.ndarray:
    """``per_category`` with the two categories of ``pair`` sharing their summed probability
    as the pair classifier's log-odds on ``view`` plus ``_PAIR_MASK_WEIGHT`` times theirs
    in ``per_category`` plus ``cue_odds`` (:func:`_outwear_cue_odds`) say."""
    first, second = (categories.index(c) for c in pair.categories)
    total = float(per_category[first] + per_category[second])
    mask_odds = np.log(max(float(per_category[second]), 1e-12)) - np.log(
        max(float(per_category[first]), 1e-12)
    )
    odds = float(pair.log_odds(view[None])[0]) + _PAIR_MASK_WEIGHT * mask_odds
    odds += cue_odds
    share = 1.0 / (1.0 + np.exp(-np.clip(odds, -50.0, 50.0)))
    shared = per_category.copy()
    shared[first], shared[second] = total * (1.0 - share), total * share
    return shared


def _outwear_cue_odds(mask: np.ndarray, up: np.ndarray) -> float:
    """Log-odds of outwear over a long sleeve top from what the 32-pixel view loses: a hem
    notch (a jacket's front split) beyond ``_NOTCH_FREE``, and, where the top does not rise
    like a hood, a top band wider than ``_BAND_FREE`` (a shirt collar) against it."""
    notch, neck, band = outwear_cues(mask, up)
    odds = _NOTCH_ODDS * max(notch - _NOTCH_FREE, 0.0)
    if neck >= _HOOD_RISE:
        odds -= _BAND_ODDS * max(band - _BAND_FREE, 0.0)
    return odds
