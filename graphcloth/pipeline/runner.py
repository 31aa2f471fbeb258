"""The episode runner: one loop for every task that perceives, plans and moves step by step.

A task (fold, flatten; store, bin-pick and sort to come) is an :class:`EpisodeTask`: it
``begin``\\ s (the first perception and plan), runs its steps one at a time and may end the
episode after a step. :func:`run_episode` owns what every task shares: the wall time, the
garment's coverage before, after every step and at the end, the failure policy
(:data:`~graphcloth.pipeline.results.FAILURE_POLICIES`: a failed step is recorded with its
reason and scored as not placed; the episode then goes on, ``"continue"``, or ends,
``"stop"``) and a diverged simulation, which always ends the episode and marks it unstable
(left out of the scores).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import networkx as nx

from graphcloth.pipeline.perception import Observation
from graphcloth.pipeline.results import EpisodeResult, StepResult
from graphcloth.pipeline.scene import GarmentScene
from planners.task import Plan
from planners.timing import timed
from robots.simulation import SimulationError

__all__ = ["EpisodeTask", "PerceptionRecord", "run_episode"]


@dataclass(frozen=True, eq=False)
class PerceptionRecord:
    """What one perception pass saw: the observation, its graph and the plan made on it."""

    step: int
    observation: Observation
    graph: nx.Graph
    plan: Plan


class EpisodeTask(Protocol):
    """What :func:`run_episode` asks of a task."""

    def begin(self, result: EpisodeResult) -> bool:
        """First perception and plan; False (with ``result.stopped`` set) ends the episode
        before any step, without a final coverage."""

    def run_step(self, k: int, result: EpisodeResult) -> StepResult | None:
        """Run step ``k`` (0, 1, ...) and return its record (appended to ``result.steps``), or
        None when the episode is over (``result.stopped`` says why if it ended early).

        A :class:`~robots.simulation.SimulationError` propagates to the runner."""

    def stop_after(self, k: int, record: StepResult, result: EpisodeResult) -> str | None:
        """Why the episode ends after step ``k`` although it succeeded (None: go on)."""


def run_episode(scene: GarmentScene, task: EpisodeTask, result: EpisodeResult) -> EpisodeResult:
    """Run ``task`` on ``scene`` step by step until it is over, filling ``result``.

    Returns
    -------
    EpisodeResult
        ``result``, with its steps, coverages, stop reason and wall time.
    """
    with timed() as episode:
        result.initial_coverage = scene.coverage()
        if not task.begin(result):
            result.wall_time_s = episode.seconds
            return result
        k = 0
        while True:
            try:
                record = task.run_step(k, result)
            except SimulationError as error:
                if result.steps:
                    result.steps[-1].reason = f"simulation unstable: {error}"
                    result.steps[-1].cause = "cloth"
                    result.steps[-1].misplaced = False
                result.unstable = str(error)
                result.stopped = f"simulation unstable at step {k}"
                break
            if record is None:
                break
            record.coverage = scene.coverage()
            if record.failed and result.policy == "stop":
                result.stopped = f"step {k} failed: {record.reason}"
                break
            stop = task.stop_after(k, record, result)
            if stop is not None:
                result.stopped = stop
                break
            k += 1
        result.final_coverage = scene.coverage()
    result.wall_time_s = episode.seconds
    return result
