"""The fold episode: overhead view -> skeleton graph -> fold plan -> one pick-and-place per step.

Folding turns each held part over along a half circle about the fold line (an ``"arc"``
carry, :mod:`planners.motion.carries`) and releases it slightly beyond its target
(:attr:`FoldConfig.overfold <graphcloth.pipeline.config.FoldConfig>`), on cloth that collides
with itself, so that folded layers lie on the garment rather than pass through it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import networkx as nx
import numpy as np

from graphcloth.graphs import GraphError
from graphcloth.pipeline.config import (
    FoldConfig,
    StepOptions,
    config_or_default,
)
from graphcloth.pipeline.perception import Observation, PerceptionError
from graphcloth.pipeline.provenance import provenance
from graphcloth.pipeline.results import EpisodeResult, StepResult, StepTimings
from graphcloth.pipeline.runner import PerceptionRecord, run_episode
from graphcloth.pipeline.scene import GarmentScene
from graphcloth.pipeline.scoring import failure_cause, misplacement, placement_error
from graphcloth.pipeline.step import StepFailed, run_step
from graphcloth.planning import fold_skeleton
from planners.motion.ompl_planning import ompl_seed
from planners.task import FOLD_STEPS, Plan, PlanError, Step, fold_plan
from planners.timing import timed

__all__ = ["run_fold_episode"]


def run_fold_episode(
    scene: GarmentScene,
    config: FoldConfig | None = None,
    *,
    category: str | None = None,
    rng: int | np.random.Generator = 1,
    on_frame: Callable[[], None] | None = None,
    on_perception: Callable[[PerceptionRecord], None] | None = None,
) -> EpisodeResult:
    """Fold the scene's garment: overhead view -> skeleton -> fold plan -> Baxter executes it.

    Parameters
    ----------
    scene : GarmentScene
    config : FoldConfig, optional
        The episode's settings (default ``FoldConfig()``).
    category : str, optional
        Garment category for the plan (None: the generic leaves-onto-parents plan).
    rng : int or numpy.random.Generator
        Seeds IK restarts and OMPL: with the seed ``s`` (a generator draws it), step ``k``
        uses ``s + 3 k``.
    on_frame : callable, optional
        Called during execution about every 0.2 simulated seconds (video frames).
    on_perception : callable, optional
        Called with a :class:`~graphcloth.pipeline.runner.PerceptionRecord` after each
        perception pass (overlays).

    Returns
    -------
    EpisodeResult
        ``kind="fold"``; ``correct_fraction`` = correctly placed steps / planned steps.
    """
    config = config_or_default(config, FoldConfig)
    result = EpisodeResult(
        "fold", category, policy=config.on_failure, place_radius_m=config.place_radius
    )
    seed = ompl_seed(rng)
    result.provenance = provenance(
        config=config, seeds={"scene": scene.config.seed, "episode": seed}, scene=scene.config
    )
    task = _FoldTask(scene, config, category, seed, on_frame, on_perception)
    return run_episode(scene, task, result)


class _FoldTask:
    """Fold one step per planned (pick leaf, place node), re-grounded in a new view."""

    def __init__(
        self,
        scene: GarmentScene,
        config: FoldConfig,
        category: str | None,
        seed: int,
        on_frame: Callable[[], None] | None,
        on_perception: Callable[[PerceptionRecord], None] | None,
    ) -> None:
        self.scene, self.config, self.category, self.seed = scene, config, category, seed
        self.on_frame, self.on_perception = on_frame, on_perception
        self.options = config.step_options()
        self.plan: Plan | None = None
        self.observation: Observation | None = None
        self.first = StepTimings()

    def begin(self, result: EpisodeResult) -> bool:
        try:
            with timed() as perceiving:
                self.observation = self.scene.observe()
            self.first.perception_s = perceiving.seconds
            with timed() as planning:
                skeleton = fold_skeleton(self.observation.mask, category=self.category)
                plan = fold_plan(skeleton, category=self.category, up=self.config.up)
        except (PerceptionError, GraphError, PlanError) as error:
            result.stopped = f"perception or planning failed: {error}"
            return False
        self.first.task_planning_s = planning.seconds
        self.plan = result.plan = plan
        if self.on_perception is not None:
            self.on_perception(PerceptionRecord(0, self.observation, skeleton, plan))
        return True

    def run_step(self, k: int, result: EpisodeResult) -> StepResult | None:
        if k == len(self.plan.steps):
            return None
        planned = self.plan.steps[k]
        step = planned
        timings = self.first if k == 0 else StepTimings()
        if k > 0 and self.config.reperceive:
            try:
                step = self._reground(k, planned, timings)
            except (PerceptionError, GraphError) as error:
                record = _record(k, planned, planned, timings, reason=f"perception: {error}")
                result.steps.append(record)
                return record
        record = _record(k, planned, step, timings)
        result.steps.append(record)
        try:
            run_step(
                self.scene, self.observation, step, record, options=self._options(k),
                seed=self.seed + 3 * k, on_frame=self.on_frame,
            )  # fmt: skip
        except StepFailed as error:
            record.reason = str(error)
        if record.grasped_vertex is not None and record.place_target_m is not None:
            vertex = self.scene.cloth.vertices()[record.grasped_vertex]
            record.error_m = placement_error(vertex, np.array(record.place_target_m))
            record.placed_correctly = (
                record.reason is None and record.error_m <= self.config.place_radius
            )
            if record.reason is None and not record.placed_correctly:
                record.misplaced = True
                record.cause, record.reason = misplacement(
                    record.error_m, radius=self.config.place_radius,
                    grasp_offset=record.grasp_offset_m, gripper_error=record.gripper_error_m,
                    release_error=record.release_error_m, place_drift=record.place_drift_m,
                )  # fmt: skip
        if record.reason is not None and record.cause is None:
            record.cause = failure_cause(record.reason)
        return record

    def _options(self, k: int) -> StepOptions:
        """Step ``k``'s options: a pinch where its pick's role is one of the config's
        ``pinch_roles``, a turned patch where it is one of its ``turn_roles`` (the plan of a
        known category follows :data:`FOLD_STEPS`)."""
        steps = FOLD_STEPS.get(self.category, ())
        role = steps[k][0] if k < len(steps) else None
        options = self.options
        if role in self.config.pinch_roles:
            options = dataclasses.replace(options, grasp_vertices=1)
        if role in self.config.turn_roles:
            options = dataclasses.replace(options, turn_patch=True)
        return options

    def stop_after(self, k: int, record: StepResult, result: EpisodeResult) -> str | None:
        return None

    def _reground(self, k: int, planned: Step, timings: StepTimings) -> Step:
        """The planned step with its pixels snapped to the skeleton of a new view."""
        with timed() as perceiving:
            try:
                self.observation = self.scene.observe()
            finally:
                timings.perception_s = perceiving.seconds
        with timed() as planning:
            current = fold_skeleton(self.observation.mask, category=self.category)
            radius = self.config.snap_radius_px
            pick = _snap(current, planned.pick.xy, radius, leaves_only=True)
            step = Step(
                type(planned.pick)(planned.pick.node, pick),
                type(planned.place)(planned.place.node, _snap(current, planned.place.xy, radius)),
            )
        timings.task_planning_s = planning.seconds
        if self.on_perception is not None:
            self.on_perception(PerceptionRecord(k, self.observation, current, self.plan))
        return step


def _record(
    k: int, planned: Step, step: Step, timings: StepTimings, *, reason: str | None = None
) -> StepResult:
    """A step's record: its planned nodes, the pixels it ran on."""
    return StepResult(
        k, planned.pick.node, planned.place.node, step.pick.xy, step.place.xy, reason=reason,
        timings=timings,
    )  # fmt: skip


def _snap(
    graph: nx.Graph, xy: tuple[float, float], radius: float, *, leaves_only: bool = False
) -> tuple[float, float]:
    """The position of the graph node (or leaf) nearest ``xy`` within ``radius`` pixels, else
    ``xy``."""
    nodes = [n for n, kind in graph.nodes(data="kind") if not leaves_only or kind == "leaf"]
    if not nodes:
        return float(xy[0]), float(xy[1])
    positions = np.array([graph.nodes[n]["pos"] for n in nodes], float)
    distance = np.hypot(*(positions - np.asarray(xy, float)).T)
    k = int(np.argmin(distance))
    return tuple(positions[k].tolist()) if distance[k] <= radius else (float(xy[0]), float(xy[1]))
