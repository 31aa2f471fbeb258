"""What an episode reports: one record per executed step and the episode's scores, as JSON."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planners.task import Plan

__all__ = ["FAILURE_POLICIES", "EpisodeResult", "StepResult", "StepTimings"]

#: What an episode does after a failed step: ``"continue"`` with the next planned step (a fold
#: or flatten step does not depend on the previous one succeeding), or ``"stop"``.
#: A diverged simulation always stops the episode.
FAILURE_POLICIES = ("continue", "stop")


def _plain(value: Any) -> Any:
    """JSON-ready copy: numpy arrays and scalars become lists and Python numbers."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    return value


@dataclass
class StepTimings:
    """Wall time of one step's stages, seconds."""

    perception_s: float = 0.0
    task_planning_s: float = 0.0
    motion_planning_s: float = 0.0
    simulation_s: float = 0.0

    @property
    def total_s(self) -> float:
        """Sum of the stages, seconds."""
        return self.perception_s + self.task_planning_s + self.motion_planning_s + self.simulation_s

    def to_json(self) -> dict[str, float]:
        return {
            "perception_s": self.perception_s,
            "task_planning_s": self.task_planning_s,
            "motion_planning_s": self.motion_planning_s,
            "simulation_s": self.simulation_s,
            "total_s": self.total_s,
        }


@dataclass
class StepResult:
    """One pick-and-place step as executed.

    Attributes
    ----------
    index : int
        Step number, from 0.
    pick_node, place_node : int
        Graph nodes of the step (place nodes index the target contour for flattening).
    pick_xy, place_xy : tuple of float
        Their pixels (column, row) in the image the step was planned on.
    arm : str or None
        The arm that ran the step (None if it failed before one was chosen).
    pick_target_m, place_target_m : list of float or None
        World positions of the grasp frame at the pick and over the place target, metres.
    release_m : list of float or None
        World position of the grasp frame where it let go, metres: ``place_target_m``, or
        beyond it by a fold's over-fold.
    grasped_vertex : int or None
        Garment vertex held by the gripper (the picked node, as the simulation tracks it).
    placed_correctly : bool
        Folding: the grasped vertex ended within the place radius of the place target.
    error_m : float or None
        Folding: that distance (horizontal), metres.
    error_px, score : float or None
        Flattening: contour error ``e`` after the step (pixels) and the score so far.
    coverage : float or None
        Garment area seen from above after the step / its flat area.
    reason : str or None
        Why the step failed (perception, IK, planning, nothing grasped, grasp slipped,
        simulation unstable), or, for a fold step that ran but ended off its target
        (``misplaced``), why it missed (:func:`~graphcloth.pipeline.scoring.misplacement`);
        None when it ran and placed its node.
    cause : str or None
        Which part the failure or miss comes from: ``"perception"``, ``"plan"``, ``"motion"``
        or ``"cloth"`` (:data:`~graphcloth.pipeline.scoring.CAUSES`); None with no reason.
    misplaced : bool
        Folding: the step ran but its node ended outside the place radius.
    grasp_offset_m : float or None
        Horizontal distance from the gripper's grasp point to the vertex it held, at the
        grasp, metres.
    gripper_error_m : float or None
        Horizontal distance from the gripper to ``release_m`` when it let go, metres.
    release_error_m : float or None
        Horizontal distance from the held vertex to ``place_target_m`` when the gripper let
        go, metres (``error_m`` is the same after settling).
    place_drift_m : float or None
        How far the garment under the place target moved (horizontally) from the view the
        step was planned on to the release, metres.
    rest : str or None
        How the cloth's settling after the release ended (:meth:`robots.rest.Rest.note`:
        which rest test, or the cap, after how many simulated seconds); None if the step did
        not run.
    timings : StepTimings
    """

    index: int
    pick_node: int
    place_node: int
    pick_xy: tuple[float, float]
    place_xy: tuple[float, float]
    arm: str | None = None
    pick_target_m: list[float] | None = None
    place_target_m: list[float] | None = None
    release_m: list[float] | None = None
    grasped_vertex: int | None = None
    placed_correctly: bool = False
    error_m: float | None = None
    error_px: float | None = None
    score: float | None = None
    coverage: float | None = None
    reason: str | None = None
    cause: str | None = None
    misplaced: bool = False
    grasp_offset_m: float | None = None
    gripper_error_m: float | None = None
    release_error_m: float | None = None
    place_drift_m: float | None = None
    rest: str | None = None
    timings: StepTimings = field(default_factory=StepTimings)

    @property
    def failed(self) -> bool:
        """The step did not run through (a reason that is not a miss)."""
        return self.reason is not None and not self.misplaced

    def to_json(self) -> dict[str, Any]:
        return _plain(
            {
                "index": self.index,
                "pick_node": self.pick_node,
                "place_node": self.place_node,
                "pick_xy": list(self.pick_xy),
                "place_xy": list(self.place_xy),
                "arm": self.arm,
                "pick_target_m": self.pick_target_m,
                "place_target_m": self.place_target_m,
                "release_m": self.release_m,
                "grasped_vertex": self.grasped_vertex,
                "placed_correctly": self.placed_correctly,
                "error_m": self.error_m,
                "error_px": self.error_px,
                "score": self.score,
                "coverage": self.coverage,
                "reason": self.reason,
                "cause": self.cause,
                "misplaced": self.misplaced,
                "grasp_offset_m": self.grasp_offset_m,
                "gripper_error_m": self.gripper_error_m,
                "release_error_m": self.release_error_m,
                "place_drift_m": self.place_drift_m,
                "rest": self.rest,
                "timings": self.timings.to_json(),
            }
        )


@dataclass
class EpisodeResult:
    """A fold or flatten episode.

    Attributes
    ----------
    kind : str
        ``"fold"`` or ``"flatten"``.
    category : str or None
    plan : Plan or None
        The plan made from the first view (None if perception failed).
    steps : list of StepResult
    wall_time_s : float
        Whole episode, seconds.
    policy : str
        One of :data:`FAILURE_POLICIES`.
    place_radius_m : float or None
        Folding: radius of a correct placement, metres.
    unstable : str or None
        The simulation diverged (message); the episode stopped there and is not scored.
    stopped : str or None
        Why the episode ended before its plan did (failure policy, instability, perception).
    errors : list of float
        Flattening: ``e`` before the first step and after each step, pixels.
    initial_coverage, final_coverage : float or None
    provenance : dict or None
        How the episode was made (:func:`graphcloth.pipeline.provenance.provenance`: config,
        seeds, scene, command line, versions).
    """

    kind: str
    category: str | None
    plan: Plan | None = None
    steps: list[StepResult] = field(default_factory=list)
    wall_time_s: float = 0.0
    policy: str = "continue"
    place_radius_m: float | None = None
    unstable: str | None = None
    stopped: str | None = None
    errors: list[float] = field(default_factory=list)
    initial_coverage: float | None = None
    final_coverage: float | None = None
    provenance: dict[str, Any] | None = None

    @property
    def scored(self) -> bool:
        """Whether the episode counts in scores: it ran without the simulation diverging."""
        return self.unstable is None

    @property
    def correct_fraction(self) -> float | None:
        """Folding: share of planned steps placed correctly (None if unscored or no plan)."""
        if not self.scored or self.plan is None or len(self.plan) == 0:
            return None
        return sum(step.placed_correctly for step in self.steps) / len(self.plan)

    @property
    def scores(self) -> list[float]:
        """Flattening: the score after each step."""
        return [step.score for step in self.steps if step.score is not None]

    @property
    def score(self) -> float | None:
        """Flattening: the final score (None if unscored or no step ran)."""
        if not self.scored or not self.scores:
            return None
        return self.scores[-1]

    def to_json(self) -> dict[str, Any]:
        document: dict[str, Any] = {
            "kind": self.kind,
            "category": self.category,
            "plan": None if self.plan is None else self.plan.to_json(),
            "steps": [step.to_json() for step in self.steps],
            "wall_time_s": self.wall_time_s,
            "step_wall_time_s": [step.timings.total_s for step in self.steps],
            "policy": self.policy,
            "unstable": self.unstable,
            "stopped": self.stopped,
            "initial_coverage": self.initial_coverage,
            "final_coverage": self.final_coverage,
        }
        if self.kind == "fold":
            document["place_radius_m"] = self.place_radius_m
            document["correct_fraction"] = self.correct_fraction
        else:
            document["errors"] = list(self.errors)
            document["scores"] = self.scores
            document["score"] = self.score
        document["provenance"] = self.provenance
        return _plain(document)

    def save(self, path: str | Path) -> None:
        """Write :meth:`to_json` to ``path``."""
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_json(), indent=1))
