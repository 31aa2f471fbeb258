"""How well fold plans come out with neither up nor category given: the measured table.

For garments at uniformly random rotations (half back side up) and in the real states of
:mod:`graphcloth.garments.states`, each garment's mask goes through
:func:`graphcloth.orientation.estimate_frame` (up and category) and the fold planner; a plan
is right when every pick lies within ``0.2 * sqrt(area)`` of its keypoint. A silhouette
cannot tell a garment's back from its front (see :mod:`graphcloth.orientation`), so a plan
is scored against the keypoints as worn or all mirrored, whichever it matches (a towel also
turned by half a turn: it is the same towel).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from graphcloth.category import MaskClassifier, load_classifier
from graphcloth.framed_fold import plan_in_frame
from graphcloth.garments.states import STATES, sample_lying_garment, state_applies
from graphcloth.garments.towel import TOWEL
from graphcloth.graphs import GraphError
from graphcloth.masks import MaskError
from graphcloth.orientation import estimate_frame
from graphcloth.photo_mask import estimate_garment_mask
from planners.task import Plan, PlanError
from robots.checks import ArgumentValueError

if TYPE_CHECKING:
    from graphcloth.learn.category_encoder import EncoderClassifier

__all__ = [
    "CategoryFigures",
    "FrameFigures",
    "PICK_KEYPOINTS",
    "evaluate_categories",
    "evaluate_frames",
]

#: The keypoint each pick of a category's plan must reach, step by step.
PICK_KEYPOINTS: dict[str, tuple[str, ...]] = {
    "short-sleeve-top": ("sleeve_end_left", "sleeve_end_right", "hem_left", "hem_right"),
    "long-sleeve-top": ("sleeve_end_left", "sleeve_end_right", "hem_left"),
    "trousers": ("leg_outer_left", "leg_outer_right"),
    "shorts": ("leg_outer_left", "leg_outer_right"),
    TOWEL: ("corner_bottom_left", "corner_bottom_right", "corner_top_right"),
}
# How keypoint names change under the towel's and the garments' symmetries.
_LEFT_RIGHT = {"left": "right", "right": "left"}
_TOP_BOTTOM = {"top": "bottom", "bottom": "top"}


@dataclass(frozen=True)
class FrameFigures:
    """Figures on one category in one state.

    Attributes
    ----------
    category, state : str
    n : int
        Garments.
    plans_right : float
        Share of plans whose every pick lies within 0.2 sqrt(area) of its keypoint.
    orientation_median_deg, orientation_p90_deg : float
        Error of the estimated up (degrees; towels modulo a half turn).
    category_top1 : float
        Share of garments whose category was found.
    doubtful : float
        Share of estimates that said they were doubtful (mask or category).
    folded_found : float
        Share of plans that said a part lies folded under (a leaf put at a fold's edge):
        wanted in the corner and sleeve states, a false alarm elsewhere.
    failed : int
        Garments for which no mask (from the image), no skeleton or no plan could be made
        (counted as wrong; their orientation and category are not in the figures).
    """

    category: str
    state: str
    n: int
    plans_right: float
    orientation_median_deg: float
    orientation_p90_deg: float
    category_top1: float
    doubtful: float
    folded_found: float
    failed: int


def _renamed(name: str, swaps: tuple[dict[str, str], ...]) -> str:
    parts = name.split("_")
    for swap in swaps:
        parts = [swap.get(p, p) for p in parts]
    return "_".join(parts)


def _plan_right(plan: Plan, keypoints: dict[str, np.ndarray], category: str, area: float) -> bool:
    names = PICK_KEYPOINTS[category]
    symmetries: list[tuple[dict[str, str], ...]] = [(), (_LEFT_RIGHT,)]
    if category == TOWEL:
        symmetries += [(_TOP_BOTTOM,), (_LEFT_RIGHT, _TOP_BOTTOM)]
    limit = 0.2 * np.sqrt(area)
    for swaps in symmetries:
        targets = [keypoints[_renamed(n, swaps)] for n in names]
        if len(plan.steps) == len(targets) and all(
            np.linalg.norm(np.asarray(step.pick.xy) - xy) < limit
            for step, xy in zip(plan.steps, targets, strict=True)
        ):
            return True
    return False


def _angle_error(estimated: tuple[float, float], true: np.ndarray, half_turn: bool) -> float:
    cosine = float(np.clip(np.dot(estimated, true), -1.0, 1.0))
    error = float(np.rad2deg(np.arccos(cosine)))
    return min(error, 180.0 - error) if half_turn else error


def evaluate_frames(
    categories: tuple[str, ...] = tuple(PICK_KEYPOINTS),
    *,
    states: tuple[str, ...] = STATES,
    seeds: range | tuple[int, ...] = range(100_000, 100_100),
    from_image: bool = False,
    classifier: MaskClassifier | None = None,
    category_model: EncoderClassifier | None = None,
) -> list[FrameFigures]:
    """Measure plans, orientation and category with neither up nor category given.

    Parameters
    ----------
    categories : tuple of str
        Keys of :data:`PICK_KEYPOINTS`.
    states : tuple of str
        Of :data:`graphcloth.garments.states.STATES`.
    seeds : range or tuple of int
        One garment per seed (keep them out of training: the shipped classifier was trained
        on seed 0's stream, the default here starts at 100000).
    from_image : bool
        Find the mask in the rendering (:func:`graphcloth.photo_mask.estimate_garment_mask`)
        rather than take the state's mask; not for ``ragged_outline``, whose mask is the
        segmentation's.
    classifier : MaskClassifier, optional
        ``None``: the shipped one.
    category_model : EncoderClassifier, optional
        Category from the SimCLR encoder classifier instead (see
        :func:`graphcloth.orientation.estimate_frame`).

    Returns
    -------
    list of FrameFigures
        One per category and state that applies to it
        (:func:`graphcloth.garments.states.state_applies`).
    """
    unknown = set(categories) - set(PICK_KEYPOINTS)
    if unknown:
        raise ArgumentValueError(
            f"no pick keypoints for {sorted(unknown)}; known: {sorted(PICK_KEYPOINTS)}"
        )
    classifier = classifier if classifier is not None else load_classifier()
    rows = []
    for state in states:
        for category in categories:
            if not state_applies(category, state):
                continue  # a towel has no sleeve, trousers no hood
            right, errors, top1, doubtful, folded, failed = [], [], [], [], [], 0
            for seed in seeds:
                lying = sample_lying_garment(category, rng=seed, state=state)
                garment = lying.garment
                mask, mask_doubtful = garment.mask, False
                if from_image and state != "ragged_outline":
                    try:
                        estimate = estimate_garment_mask(garment.image)
                    except MaskError:
                        failed += 1
                        right.append(False)
                        doubtful.append(True)
                        continue
                    mask, mask_doubtful = estimate.mask, estimate.doubtful
                frame = estimate_frame(mask, classifier=classifier, category_model=category_model)
                errors.append(_angle_error(frame.orientation.up, lying.up, category == TOWEL))
                top1.append(frame.category.category == category)
                doubtful.append(mask_doubtful or frame.category.doubtful)
                try:
                    planned = plan_in_frame(mask, frame.category.category, frame.orientation.up)
                except (PlanError, GraphError):
                    failed += 1
                    right.append(False)
                    folded.append(False)
                    continue
                plan = planned.plan
                folded.append(bool(planned.doubts))
                # The plan of the category found (a long sleeve outwear's is a long sleeve
                # top's) is right when its picks reach the true category's keypoints.
                right.append(
                    _plan_right(plan, garment.keypoints, category, float(garment.mask.sum()))
                )
            rows.append(
                FrameFigures(
                    category=category,
                    state=state,
                    n=len(right),
                    plans_right=float(np.mean(right)),
                    orientation_median_deg=float(np.median(errors)),
                    orientation_p90_deg=float(np.percentile(errors, 90)),
                    category_top1=float(np.mean(top1)),
                    doubtful=float(np.mean(doubtful)),
                    folded_found=float(np.mean(folded)) if folded else 0.0,
                    failed=failed,
                )
            )
    return rows


@dataclass(frozen=True)
class CategoryFigures:
    """Category top-1 of one category in one state, by both classifiers.

    Attributes
    ----------
    category, state : str
    n : int
        Garments.
    mask_top1 : float
        Share found by the mask classifier (:mod:`graphcloth.category`).
    encoder_top1 : float
        Share found by the SimCLR encoder classifier on the same upright view
        (:mod:`graphcloth.learn.category_encoder`).
    encoder_doubtful : float
        Share of the encoder's estimates below the doubt threshold.
    """

    category: str
    state: str
    n: int
    mask_top1: float
    encoder_top1: float
    encoder_doubtful: float


def evaluate_categories(
    categories: tuple[str, ...] | None = None,
    *,
    states: tuple[str, ...] = STATES,
    seeds: range | tuple[int, ...] = range(100_000, 100_050),
    classifier: MaskClassifier | None = None,
    category_model: EncoderClassifier | None = None,
) -> list[CategoryFigures]:
    """Category top-1 of the mask classifier and the encoder classifier, side by side, on
    garments at random rotations (half mirrored) in each state that applies, with up
    estimated (by the mask classifier, for both).

    ``categories`` ``None``: every one of
    :data:`graphcloth.garments.states.LYING_CATEGORIES`; ``category_model`` ``None``: the
    shipped encoder classifier.
    """
    from graphcloth.garments.states import LYING_CATEGORIES
    from graphcloth.learn.category_encoder import load_encoder_classifier

    classifier = classifier if classifier is not None else load_classifier()
    model = category_model if category_model is not None else load_encoder_classifier()
    rows = []
    for state in states:
        for category in categories or LYING_CATEGORIES:
            if not state_applies(category, state):
                continue
            mask_right, encoder_right, doubtful = [], [], []
            for seed in seeds:
                mask = sample_lying_garment(category, rng=seed, state=state).garment.mask
                frame = estimate_frame(mask, classifier=classifier)
                by_encoder = estimate_frame(mask, classifier=classifier, category_model=model)
                mask_right.append(frame.category.category == category)
                encoder_right.append(by_encoder.category.category == category)
                doubtful.append(by_encoder.category.doubtful)
            rows.append(
                CategoryFigures(
                    category,
                    state,
                    len(mask_right),
                    float(np.mean(mask_right)),
                    float(np.mean(encoder_right)),
                    float(np.mean(doubtful)),
                )
            )
    return rows
