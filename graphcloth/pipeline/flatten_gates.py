"""The gates of a flatten episode: what a pull is predicted to leave, whether it is worth its
risk, and whether the garment is already flat enough to be left alone.

The episode (:mod:`graphcloth.pipeline.flattening`) asks them before every step; they read
the step's view and plan only, never the simulation.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from graphcloth.pipeline.flatten_config import FLATTEN_DRAG_RADIUS_PX, GAIN_MODELS
from graphcloth.pipeline.flatten_pull import predicted_pull_error
from graphcloth.pipeline.perception import Observation, PerceptionError, surface_point
from planners.task import Step, predicted_flatten_error
from robots.checks import ArgumentValueError

__all__ = ["flat_enough", "predicted_step_error", "worth_the_risk"]


def predicted_step_error(
    observation: Observation | None,
    current: nx.Graph,
    goal: nx.Graph,
    step: Step,
    max_carry: float | None,
    *,
    model: str = "contour",
    drag_radius_px: float = FLATTEN_DRAG_RADIUS_PX,
    slide: float = 0.0,
) -> float | None:
    """The episode's prediction of the error ``e`` after ``step`` (pixels).

    The carry is cut to ``max_carry`` metres as :func:`~graphcloth.pipeline.step.run_step`
    cuts it, converted to pixels by the ratio of the pull's pixel length to the horizontal
    distance of its grounded surface points.

    Parameters
    ----------
    observation : Observation or None
        The view ``current`` was taken from; read to cut the carry and by the ``"mask"``
        model only (None: the ``"contour"`` model with no ``max_carry``).
    current, goal : nx.Graph or np.ndarray
        Contour graphs (or their ``(N, 2)`` node positions, pixels) of the garment now and of
        its target (same node count).
    step : Step
        Pick node of ``current``, place pixel on the target contour.
    max_carry : float or None
        As :attr:`FlattenConfig.max_carry` (metres); None: the whole pull.
    model : str
        ``"contour"`` (default): the contour nodes moved
        (:func:`planners.task.predicted_flatten_error`); ``"mask"``: the view's mask moved by
        the pull (:func:`~graphcloth.pipeline.flatten_pull.predicted_pull_error`). As
        :attr:`FlattenConfig.gain_model`.
    drag_radius_px : float
        With ``"mask"``: as :attr:`FlattenConfig.drag_radius_px` (pixels, > 0).
    slide : float
        With ``"contour"``: as :attr:`FlattenConfig.gain_slide` (in [0, 1]; the ``"mask"``
        model takes no slide).

    Returns
    -------
    float or None
        Predicted ``e``; None where the ``"mask"`` model cannot predict it (the moved mask
        has no single-garment contour).
    """
    if model not in GAIN_MODELS:
        raise ArgumentValueError(f"model must be one of {GAIN_MODELS}, got {model!r}")
    if model == "mask" and slide != 0.0:
        raise ArgumentValueError(f"the mask model takes no slide, got slide={slide!r}")
    if observation is None and (max_carry is not None or model == "mask"):
        raise ArgumentValueError("a view is needed to cut the carry and by the mask model")
    carry_px = None
    if max_carry is not None:
        try:
            pick = surface_point(observation, step.pick.xy)
            place = surface_point(observation, step.place.xy)
        except PerceptionError:
            # this step cannot be grounded, so it will not start: predict the whole pull
            pick = place = None
        if pick is not None:
            metres = float(np.hypot(*(place[:2] - pick[:2])))
            pixels = float(np.hypot(*np.subtract(step.place.xy, step.pick.xy)))
            if metres > 0.0 and pixels > 0.0:
                carry_px = max_carry * pixels / metres
    if model == "contour":
        return predicted_flatten_error(current, goal, step, carry_px=carry_px, slide=slide)
    return predicted_pull_error(
        observation.mask, goal, step, radius_px=drag_radius_px, carry_px=carry_px
    )


def worth_the_risk(
    steps: list[Step],
    before_px: float,
    predicted_px: list[float | None],
    risk_px: float,
    *,
    best_first: bool = False,
) -> tuple[list[Step], str | None]:
    """The steps whose predicted gain ``before_px - predicted_px`` is at least ``risk_px``.

    Parameters
    ----------
    steps : list of Step
        Candidate pulls, best-ranked first.
    before_px : float
        The error ``e`` now, pixels.
    predicted_px : list of float or None
        Each step's predicted ``e`` after it (:func:`predicted_step_error`), pixels; None (no
        prediction) is not worth the risk.
    risk_px : float
        The gain (pixels) a step must be predicted to make to be worth taking.
    best_first : bool
        Return the kept steps by predicted gain, largest first (ties in their order),
        instead of in their order (``FlattenConfig.rank_by_gain``).

    Returns
    -------
    kept : list of Step
        In their order, or best first.
    why : str or None
        With no step kept: the best of them, its predicted gain and the risk it fell short of.
    """
    if len(predicted_px) != len(steps):
        raise ArgumentValueError(
            f"one predicted error per step: {len(predicted_px)} for {len(steps)} steps"
        )
    gains = [-np.inf if predicted is None else before_px - predicted for predicted in predicted_px]
    ranked = sorted(range(len(steps)), key=lambda i: -gains[i]) if best_first else range(len(steps))
    kept = [steps[i] for i in ranked if gains[i] >= risk_px]
    if kept or not steps:
        return kept, None
    best = int(np.argmax(gains))
    if not np.isfinite(gains[best]):
        return kept, f"no pull's outcome could be predicted at e = {before_px:.1f} px"
    return kept, (
        f"its best pull (node {steps[best].pick.node}) is predicted to gain {gains[best]:.1f} "
        f"px of e = {before_px:.1f} px, below the risk of a step, {risk_px} px"
    )


def flat_enough(error_px: float, k: int, *, flat_error_px: float, every_view: bool) -> str | None:
    """Why an episode stops before step ``k`` because the garment is flat, or None.

    Parameters
    ----------
    error_px : float
        The error ``e`` in the view before step ``k``, pixels.
    k : int
        The step about to be planned (0: the first view).
    flat_error_px : float
        At most this ``e`` (pixels) is flat (``FlattenConfig.flat_error_px``).
    every_view : bool
        Test every view, not only the first (``FlattenConfig.stop_when_flat``).
    """
    if (k > 0 and not every_view) or error_px > flat_error_px:
        return None
    if k == 0:
        return (
            f"the garment is already flat: e = {error_px:.1f} px <= {flat_error_px} px, left alone"
        )
    return f"flat after {k} steps: e = {error_px:.1f} px <= {flat_error_px} px"
