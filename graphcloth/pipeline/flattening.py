"""The flatten episode: contour graphs of the garment now and of its target, one pull per step.

Flattening differs from folding in how a step handles the cloth: it lifts the picked node only
a little, holds the top layer only and carries the node a few centimetres per step before
looking again (:class:`~graphcloth.pipeline.config.FlattenConfig`): the garments are light and
slide over the table as a whole once a pull has taken up the slack of the part held.

When a pick cannot be started (its points cannot be grounded, or its motion is blocked), the
step falls back, before the next-ranked pick, to the pick's ring neighbours pulled to their own
targets: the same part, held elsewhere. When none of a step's candidates can be started the
episode stops: the cloth was not touched, so the next look would plan the same candidates again.
The gates before each step (flat enough, worth its risk) are in
:mod:`graphcloth.pipeline.flatten_gates`.
"""

from __future__ import annotations

from collections.abc import Callable

import networkx as nx
import numpy as np

from graphcloth.graphs import GraphError, contour_graph
from graphcloth.masks import MaskError
from graphcloth.pipeline.config import config_or_default
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.pipeline.flatten_gates import (
    flat_enough,
    predicted_step_error,
    worth_the_risk,
)
from graphcloth.pipeline.perception import Observation, PerceptionError
from graphcloth.pipeline.provenance import provenance
from graphcloth.pipeline.results import EpisodeResult, StepResult, StepTimings
from graphcloth.pipeline.runner import PerceptionRecord, run_episode
from graphcloth.pipeline.scene import GarmentScene
from graphcloth.pipeline.scoring import failure_cause
from graphcloth.pipeline.step import StepFailed, StepNotStarted, run_step
from planners.motion.ompl_planning import ompl_seed
from planners.task import (
    Correspondence,
    Plan,
    PlanError,
    Step,
    Target,
    flatten_error,
    flatten_plan,
    flatten_score,
    match_nodes,
)
from planners.timing import timed
from robots.checks import ArgumentValueError

# the gates are re-exported: they are the episode's, and were defined here first
__all__ = ["flat_enough", "predicted_step_error", "run_flatten_episode", "worth_the_risk"]


def run_flatten_episode(
    scene: GarmentScene,
    config: FlattenConfig | None = None,
    *,
    target: np.ndarray | None = None,
    rng: int | np.random.Generator = 1,
    on_frame: Callable[[], None] | None = None,
    on_perception: Callable[[PerceptionRecord], None] | None = None,
) -> EpisodeResult:
    """Flatten the scene's garment towards a target state, scoring after every step.

    Parameters
    ----------
    scene : GarmentScene
    config : FlattenConfig, optional
        The episode's settings (default ``FlattenConfig()``).
    target : np.ndarray, shape (H, W), bool, optional
        Overhead mask of the target state (default: ``scene.flat_mask``, the garment as it
        lay flat before it was disturbed).
    rng, on_frame, on_perception
        As for :func:`~graphcloth.pipeline.folding.run_fold_episode`.

    Returns
    -------
    EpisodeResult
        ``kind="flatten"``; ``errors`` = e before and after each step (pixels), each step's
        ``score`` = (e_initial - e_after) / e_initial.
    """
    config = config_or_default(config, FlattenConfig)
    target_mask = scene.flat_mask if target is None else np.asarray(target)
    if target_mask.dtype != bool or target_mask.shape != scene.flat_mask.shape:
        raise ArgumentValueError(
            f"target must be a bool mask of shape {scene.flat_mask.shape}, got "
            f"{target_mask.dtype} {target_mask.shape}"
        )
    category = scene.config.category
    seed = ompl_seed(rng)
    recorded = provenance(
        config=config, seeds={"scene": scene.config.seed, "episode": seed}, scene=scene.config
    )
    # the garment's own fields (FlattenConfig.by_category); the record keeps the whole table
    config = config.for_category(category)
    result = EpisodeResult("flatten", category, policy=config.on_failure)
    result.provenance = recorded
    task = _FlattenTask(scene, config, target_mask, seed, on_frame, on_perception)
    return run_episode(scene, task, result)


class _FlattenTask:
    """Pull the worst nodes of the current contour to their matched target nodes."""

    def __init__(
        self,
        scene: GarmentScene,
        config: FlattenConfig,
        target_mask: np.ndarray,
        seed: int,
        on_frame: Callable[[], None] | None,
        on_perception: Callable[[PerceptionRecord], None] | None,
    ) -> None:
        self.scene, self.config, self.seed = scene, config, seed
        self.target_mask = target_mask
        self.on_frame, self.on_perception = on_frame, on_perception
        self.options = config.step_options()
        self.category = scene.config.category
        self.goal: nx.Graph | None = None
        self.plan: Plan | None = None
        self.pending: list[Step] = []
        # (observation, contour graph) of the garment as it lies now: the view taken after a
        # step is the next step's
        self.view: tuple[Observation, nx.Graph] | None = None
        # set when no candidate of the last step could be started: the episode's stop reason
        self.untouched: str | None = None

    def _contour(self, mask: np.ndarray) -> nx.Graph:
        return contour_graph(mask, n_nodes=self.config.n_nodes, category=self.category)

    def begin(self, result: EpisodeResult) -> bool:
        try:
            self.goal = self._contour(self.target_mask)
        except GraphError as error:
            raise MaskError(f"the target mask has no usable contour: {error}") from error
        return True

    def run_step(self, k: int, result: EpisodeResult) -> StepResult | None:
        config = self.config
        if k == config.max_steps or (k > 0 and not config.reperceive and not self.pending):
            return None
        timings = StepTimings()
        try:
            with timed() as perceiving:
                if self.view is None:
                    seen = self.scene.observe()
                    self.view = (seen, self._contour(seen.mask))
                observation, current = self.view
            timings.perception_s = perceiving.seconds
            with timed() as planning:
                if k == 0:
                    result.errors.append(flatten_error(current, self.goal))
                flat = flat_enough(
                    result.errors[-1],
                    k,
                    flat_error_px=config.flat_error_px,
                    every_view=config.stop_when_flat,
                )
                if flat is not None:
                    result.stopped = flat
                    return None
                done = [s.place_node for s in result.steps if s.reason is None]
                if k == 0 or config.reperceive:
                    matched = match_nodes(current, self.goal, match=config.match)
                    plan = self._plan(current, matched, done)
                    self.pending = list(plan.steps)
                    self.plan = plan
                    if result.plan is None:
                        result.plan = plan
            timings.task_planning_s = planning.seconds
        except (PerceptionError, GraphError, PlanError) as error:
            result.stopped = f"perception or planning failed before step {k}: {error}"
            return None
        if self.on_perception is not None:
            self.on_perception(PerceptionRecord(k, observation, current, self.plan))
        # FlattenConfig.replan_refused: a view after the first whose pulls are all refused, or
        # whose every part is blocked, is planned again with no part blocked
        replan = (
            config.replan_refused and config.reperceive and config.step_risk_px is not None
            and bool(done)
        )  # fmt: skip
        nothing = f"no node is off its target before step {k}: nothing to flatten"
        if not self.pending and not replan:
            result.stopped = nothing
            return None
        # reperceiving plans ranked candidates for this one step; otherwise the next planned one
        if config.reperceive:
            tried = self._with_ring_neighbours(self.pending, current, matched)
            self.pending = []
        else:
            tried, self.pending = self.pending[:1], self.pending[1:]
        if config.step_risk_px is not None:
            tried = self._worth_their_risk(k, tried, observation, current, result)
            if not tried and replan:
                tried = self._unblocked(k, observation, current, matched, result)
            if not tried:
                result.stopped = result.stopped or nothing
                return None
        record = self._run_first_feasible(k, tried, result, observation, timings)
        self._score(record, result)
        return record

    def stop_after(self, k: int, record: StepResult, result: EpisodeResult) -> str | None:
        if self.untouched is not None:
            return self.untouched
        if (
            self.config.stop_when_worse
            and record.error_px is not None
            and record.error_px > (1 + self.config.worse_tolerance) * result.errors[-2]
        ):
            return (
                f"step {k} raised the error from {result.errors[-2]:.1f} to "
                f"{record.error_px:.1f} px: stopping"
            )
        return None

    def _score(self, record: StepResult, result: EpisodeResult) -> None:
        """Look again after a step: its error and score (the new view is the next step's)."""
        self.view = None
        with timed() as perceiving:
            try:
                seen = self.scene.observe()
                after = self._contour(seen.mask)
                self.view = (seen, after)
                record.error_px = flatten_error(after, self.goal)
                record.score = flatten_score(result.errors[0], record.error_px)
                result.errors.append(record.error_px)
            except (PerceptionError, GraphError) as error:
                record.reason = record.reason or f"perception after the step: {error}"
        record.timings.perception_s += perceiving.seconds

    def _worth_their_risk(
        self,
        k: int,
        steps: list[Step],
        observation: Observation,
        current: nx.Graph,
        result: EpisodeResult,
    ) -> list[Step]:
        """The steps worth their risk (:func:`worth_the_risk`); with none, the episode's
        stop reason."""
        config = self.config
        model = dict(
            model=config.gain_model,
            drag_radius_px=config.drag_radius_px,
            # the mask model's drag has no slide
            slide=config.slide_for(self.category) if config.gain_model == "contour" else 0.0,
        )
        predicted = [
            predicted_step_error(observation, current, self.goal, step, config.max_carry, **model)
            for step in steps
        ]
        before = flatten_error(current, self.goal)
        kept, why = worth_the_risk(
            steps, before, predicted, config.step_risk_px, best_first=config.rank_by_gain
        )
        if why is not None:
            result.stopped = f"step {k} not taken: {why}"
        return kept

    def _unblocked(
        self,
        k: int,
        observation: Observation,
        current: nx.Graph,
        matched: Correspondence,
        result: EpisodeResult,
    ) -> list[Step]:
        """The view planned with no part blocked, with ring neighbours, worth their risk
        (:attr:`FlattenConfig.replan_refused`)."""
        unblocked = self._plan(current, matched, [])
        steps = self._with_ring_neighbours(list(unblocked.steps), current, matched)
        kept = self._worth_their_risk(k, steps, observation, current, result)
        if kept:
            # the blocked plan's refusal is no longer the episode's stop reason
            result.stopped = None
        return kept

    def _plan(self, current: nx.Graph, matched: Correspondence, done: list[int]) -> Plan:
        """The view's ranked picks, parts near the target nodes ``done`` blocked."""
        config = self.config
        return flatten_plan(
            current, self.goal,
            max_steps=config.candidates if config.reperceive else config.max_steps,
            done_targets=done, match=matched, flap_peak=config.flap_peak,
        )  # fmt: skip

    def _with_ring_neighbours(
        self, steps: list[Step], current: nx.Graph, matched: Correspondence
    ) -> list[Step]:
        """Each step followed by the steps that pull the nodes ``neighbour_steps`` ring steps
        after and before its pick to their matched targets."""
        n = current.number_of_nodes()
        offset = self.config.neighbour_steps
        tried = []
        for planned in steps:
            tried.append(planned)
            if offset == 0:
                continue
            for shift in (offset, -offset):
                node = (planned.pick.node + shift) % n
                place = int(matched.target_index[node])
                tried.append(
                    Step(
                        Target(node, current.nodes[node]["pos"]),
                        Target(place, self.goal.nodes[place]["pos"]),
                    )
                )
        return tried

    def _run_first_feasible(
        self,
        k: int,
        steps: list[Step],
        result: EpisodeResult,
        observation: Observation,
        timings: StepTimings,
    ) -> StepResult:
        """Run the first of ``steps`` that gets past grounding and motion planning as step
        ``k``.

        Its record is appended to ``result.steps`` and returned; when none of them gets that
        far, the last one's record holds all their reasons and the cause of the first, and the
        episode stops after it. A diverged simulation propagates.
        """
        skipped: list[str] = []
        causes: list[str] = []
        for step in steps:
            record = StepResult(
                k, step.pick.node, step.place.node, step.pick.xy, step.place.xy, timings=timings
            )
            result.steps.append(record)
            try:
                run_step(
                    self.scene, observation, step, record, options=self.options,
                    seed=self.seed + 3 * k, on_frame=self.on_frame,
                )  # fmt: skip
            except StepNotStarted as error:
                skipped.append(f"node {step.pick.node}: {error}")
                causes.append(failure_cause(str(error)))
                result.steps.pop()
                continue
            except StepFailed as error:
                record.reason = str(error)
                record.cause = failure_cause(record.reason)
            return record
        record.reason = "; ".join(skipped)
        record.cause = causes[0]
        result.steps.append(record)
        self.untouched = (
            f"step {k}: none of its {len(steps)} candidate pulls could be started (the cloth is "
            f"untouched, the next view would plan them again): stopping"
        )
        return record
