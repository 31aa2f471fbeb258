"""The study's simulated folding and flattening tables: several seeded trials per garment.

Folding (as the study's folding table): per category, the planned steps and the share of
correctly placed nodes over all trials. Flattening (its flattening table): per category, the
final score's mean +- standard deviation and maximum over trials. Episodes whose simulation
diverged are counted apart and left out of the scores. Trial ``t`` of an experiment seeded
``s`` lays out garment seed ``s + t`` and runs its episode with ``rng = s + t + 1``.

Each episode is a :class:`graphcloth.trials.Trial` (:func:`fold_trials`, :func:`fold_trial`;
:func:`flatten_trials`, :func:`flatten_trial`) run by a :class:`graphcloth.trials.TrialRunner`
(in this process or on Ray) and recorded under ``out/trials``; the table is rebuilt from the
records (:func:`fold_table`, :func:`flatten_table`), so a stopped experiment resumes and a
trial that failed is counted in the ``failed`` column.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from graphcloth.pipeline.config import SCENE_REMOVED_FIELDS, FoldConfig, drop_removed_fields
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.trials import Trial, TrialRecord, TrialRun, TrialRunner
from robots.checks import ArgumentValueError, as_seed

__all__ = [
    "FLATTEN_COLUMNS",
    "FOLD_COLUMNS",
    "FULL_TRIALS",
    "QUICK_TRIALS",
    "STUDY_CATEGORIES",
    "ExperimentTable",
    "SimulationTrials",
    "flatten_experiment",
    "flatten_table",
    "flatten_trial",
    "flatten_trials",
    "fold_experiment",
    "fold_table",
    "fold_trial",
    "fold_trials",
]

#: The garments of the study's folding and flattening tables.
STUDY_CATEGORIES = ("long-sleeve-top", "short-sleeve-top", "trousers")
FOLD_COLUMNS = (
    "category", "trials", "failed", "unstable", "steps", "correct", "placed", "correct_pct",
    "mean_error_m", "episode_s",
)  # fmt: skip
FLATTEN_COLUMNS = (
    "category", "trials", "failed", "unstable", "steps", "score_mean", "score_sd", "score_max",
    "first_step_score", "coverage_final", "episode_s",
)  # fmt: skip


@dataclass(frozen=True)
class SimulationTrials:
    """How many simulated episodes a robot table runs: trials per category and flattening
    steps per trial (``FlattenConfig.max_steps`` of each episode)."""

    trials: int
    flatten_steps: int

    def __post_init__(self) -> None:
        if self.trials < 1 or self.flatten_steps < 1:
            raise ArgumentValueError(
                f"trials and flatten_steps must be >= 1, got {self.trials} and {self.flatten_steps}"
            )


QUICK_TRIALS = SimulationTrials(trials=2, flatten_steps=2)
FULL_TRIALS = SimulationTrials(trials=10, flatten_steps=4)


def _round(value: float | None, digits: int = 3) -> float | str:
    return "n/a" if value is None or not np.isfinite(value) else round(float(value), digits)


def _first_seed(rng: int | np.random.Generator) -> int:
    """The first trial's garment seed: ``rng`` itself, or drawn from a generator."""
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(2**31))
    return as_seed(rng, name="experiment")


def _plain_config(config: FoldConfig | FlattenConfig) -> dict[str, object]:
    return json.loads(json.dumps(config.to_json()))


def _trial_seeds(rng: int | np.random.Generator, trials: int) -> range:
    seed = _first_seed(rng)
    return range(seed, seed + trials)


def fold_trials(
    categories: Sequence[str] = STUDY_CATEGORIES,
    size: SimulationTrials = QUICK_TRIALS,
    *,
    config: FoldConfig | None = None,
    rng: int | np.random.Generator = 0,
    cache: str | None = None,
    state: str = "flat",
    scene: Mapping[str, object] | None = None,
) -> list[Trial]:
    """The folding table's trials: ``size.trials`` garment seeds per category (``s``,
    ``s + 1``, ... from ``rng``), keys ``"<category>-s<seed>"`` (``"...-<state>"`` for a
    start other than flat), run by :func:`fold_trial`; ``state`` is the garment's start
    (:data:`~graphcloth.pipeline.scene.GARMENT_STATES`); ``scene``: other
    :class:`~graphcloth.pipeline.scene.SceneConfig` fields (e.g. ``far_edge_x``), JSON values,
    over the fold task's layout of each category
    (:func:`~graphcloth.pipeline.scene.fold_scene_fields`): each trial's config records the
    fields its scene is built with."""
    from graphcloth.pipeline.scene import GARMENT_STATES, fold_scene_fields

    if state not in GARMENT_STATES:
        raise ArgumentValueError(f"state must be one of {GARMENT_STATES}, got {state!r}")
    episode = _plain_config(FoldConfig() if config is None else config)
    suffix = "" if state == "flat" else f"-{state}"
    extra = {c: _checked_scene([c], fold_scene_fields(c, scene)) for c in categories}
    return [
        Trial(
            key=f"{category}-s{seed}{suffix}",
            seed=seed,
            config={
                "category": category,
                "episode": episode,
                "cache": cache,
                "state": state,
                **extra[category],
            },
        )
        for category in categories
        for seed in _trial_seeds(rng, size.trials)
    ]


def fold_trial(config: dict[str, object], seed: int) -> dict[str, object]:
    """One fold episode: garment ``seed``, episode ``rng = seed + 1``.

    Returns
    -------
    dict
        The episode's ``EpisodeResult.to_json()`` and ``planned_steps``.
    """
    from graphcloth.pipeline.folding import run_fold_episode
    from graphcloth.pipeline.scene import make_scene

    category = config["category"]
    episode = FoldConfig.from_mapping(config["episode"])
    state = config.get("state", "flat")  # trials recorded before the state was a choice
    fields = _scene_fields(config.get("scene", {}))
    with make_scene(category, seed=seed, state=state, cache=config["cache"], **fields) as scene:
        result = run_fold_episode(scene, episode, category=category, rng=seed + 1)
    planned = len(result.plan) if result.plan is not None else 0
    return {**result.to_json(), "planned_steps": planned}


def _checked_scene(
    categories: Sequence[str], scene: Mapping[str, object] | None
) -> dict[str, object]:
    """A trial config's ``{"scene": ...}`` entry (empty without fields), checked by building
    each category's :class:`~graphcloth.pipeline.scene.SceneConfig` before any trial runs."""
    from graphcloth.pipeline.scene import SceneConfig

    extra = {} if not scene else {"scene": dict(scene)}
    for category in categories:
        try:
            SceneConfig(category, **_scene_fields(extra.get("scene", {})))
        except TypeError as error:
            raise ArgumentValueError(f"scene: not a SceneConfig field ({error})") from error
    return extra


def _scene_fields(scene: Mapping[str, object]) -> dict[str, object]:
    """SceneConfig fields from JSON values: lists (JSON's tuples) become tuples; a removed
    field (:data:`~graphcloth.pipeline.config.SCENE_REMOVED_FIELDS`) at its off value is left
    out, one set otherwise raises :class:`~graphcloth.pipeline.config.ConfigError`."""
    kept = drop_removed_fields(dict(scene), SCENE_REMOVED_FIELDS, "SceneConfig")
    return {k: tuple(v) if isinstance(v, list) else v for k, v in kept.items()}


def _by_category(run: TrialRun, categories: Sequence[str]) -> dict[str, list[TrialRecord]]:
    groups: dict[str, list[TrialRecord]] = {category: [] for category in categories}
    for record in run.records:
        groups.setdefault(record.config["category"], []).append(record)
    return groups


def fold_table(run: TrialRun, categories: Sequence[str] = STUDY_CATEGORIES) -> list[dict]:
    """The folding table from the trials' records: one row per category, :data:`FOLD_COLUMNS`.

    ``steps`` planned steps per trial (as ``"min-max"`` when trials differ), ``correct`` /
    ``placed`` correctly placed and executed steps over the stable trials, ``correct_pct`` =
    correct / planned steps; ``failed`` trials (raised, or lost their worker) and
    ``unstable`` ones (the simulation diverged) are left out of the scores.
    """
    rows = []
    for category, records in _by_category(run, categories).items():
        results = [r.outcome for r in records if not r.failed]
        stable = [r for r in results if r["unstable"] is None]
        planned = [r["planned_steps"] for r in results]
        steps = [s for r in stable for s in r["steps"]]
        total = sum(r["planned_steps"] for r in stable)
        correct = sum(s["placed_correctly"] for s in steps)
        errors = [s["error_m"] for s in steps if s["error_m"] is not None]
        rows.append(
            {
                "category": category,
                "trials": len(records),
                "failed": len(records) - len(results),
                "unstable": len(results) - len(stable),
                "steps": "n/a"
                if not planned
                else f"{min(planned)}-{max(planned)}"
                if min(planned) != max(planned)
                else str(planned[0]),
                "correct": correct,
                # ran through: placed on the target or missed it (a misplacement's reason)
                "placed": sum(s["reason"] is None or s.get("misplaced", False) for s in steps),
                "correct_pct": _round(100.0 * correct / total if total else None, 1),
                "mean_error_m": _round(float(np.mean(errors)) if errors else None),
                "episode_s": _mean_wall_time(results),
            }
        )
    return rows


def _mean_wall_time(results: list[dict]) -> float | str:
    return _round(float(np.mean([r["wall_time_s"] for r in results])) if results else None, 1)


@dataclass(frozen=True)
class ExperimentTable:
    """A robot table and the trials it was rebuilt from.

    Attributes
    ----------
    rows : list of dict
        One row per category (:data:`FOLD_COLUMNS` or :data:`FLATTEN_COLUMNS`).
    run : TrialRun
        Every trial's record (``run.failed``: those that raised or lost their worker).
    """

    rows: list[dict[str, object]]
    run: TrialRun


def fold_experiment(
    categories: Sequence[str] = STUDY_CATEGORIES,
    size: SimulationTrials = QUICK_TRIALS,
    *,
    config: FoldConfig | None = None,
    rng: int | np.random.Generator = 0,
    cache: str | None = None,
    out: str | Path | None = None,
    runner: TrialRunner | None = None,
    state: str = "flat",
    scene: Mapping[str, object] | None = None,
) -> ExperimentTable:
    """Fold garments, ``size.trials`` seeds per category (``s``, ``s + 1``, ... from
    ``rng``), each episode with ``config`` (default ``FoldConfig()``).

    Parameters
    ----------
    state : str
        How each garment starts: ``"flat"`` (default), ``"displaced"`` or ``"crumpled"``.
    scene : mapping, optional
        Other :class:`~graphcloth.pipeline.scene.SceneConfig` fields of every scene.
    out : path, optional
        Output folder: each trial is recorded in ``out/trials/<key>.json`` as it finishes,
        and the trials already recorded there are not run again.
    runner : TrialRunner, optional
        Serially in this process (default, no progress bar) or on Ray.

    Returns
    -------
    ExperimentTable
        :func:`fold_table` rows and the trials' records.
    """
    trials = fold_trials(
        categories, size, config=config, rng=rng, cache=cache, state=state, scene=scene
    )
    runner = TrialRunner(progress=False) if runner is None else runner
    run = runner.run(fold_trial, trials, out)
    return ExperimentTable(rows=fold_table(run, categories), run=run)


def flatten_trials(
    categories: Sequence[str] = STUDY_CATEGORIES,
    size: SimulationTrials = QUICK_TRIALS,
    *,
    config: FlattenConfig | None = None,
    rng: int | np.random.Generator = 0,
    state: str = "displaced",
    cache: str | None = None,
    scene: Mapping[str, object] | None = None,
) -> list[Trial]:
    """The flattening table's trials, as :func:`fold_trials` (``scene`` too), each episode
    ``config`` with ``max_steps = size.flatten_steps``; run by :func:`flatten_trial`."""
    episode = replace(FlattenConfig() if config is None else config, max_steps=size.flatten_steps)
    extra = _checked_scene(categories, scene)
    return [
        Trial(
            key=f"{category}-s{seed}",
            seed=seed,
            config={
                "category": category,
                "episode": _plain_config(episode),
                "state": state,
                "cache": cache,
                **extra,
            },
        )
        for category in categories
        for seed in _trial_seeds(rng, size.trials)
    ]


def flatten_trial(config: dict[str, object], seed: int) -> dict[str, object]:
    """One flatten episode: garment ``seed`` in ``config["state"]``, episode ``rng = seed + 1``.

    Returns
    -------
    dict
        The episode's ``EpisodeResult.to_json()`` (``score``, ``scores``, ``unstable``, ...).
    """
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    episode = FlattenConfig.from_mapping(config["episode"])
    fields = _scene_fields(config.get("scene", {}))
    with make_scene(
        config["category"], seed=seed, state=config["state"], cache=config["cache"], **fields
    ) as scene:
        result = run_flatten_episode(scene, episode, rng=seed + 1)
    return result.to_json()


def flatten_table(run: TrialRun, categories: Sequence[str] = STUDY_CATEGORIES) -> list[dict]:
    """The flattening table from the trials' records: one row per category,
    :data:`FLATTEN_COLUMNS` (scores of the stable trials): the final score's mean, sd and
    max, and the mean score after the first step.

    A stable trial with no scored step (the garment left alone as already flat, or every step
    refused as not worth its risk) scores 0: it ends as it began. Leaving it out would raise
    the mean by whatever the gate declined to try."""
    rows = []
    for category, records in _by_category(run, categories).items():
        results = [r.outcome for r in records if not r.failed]
        stable = [r for r in results if r["unstable"] is None]
        scores = [0.0 if r["score"] is None else r["score"] for r in stable]
        first = [r["scores"][0] for r in stable if r["scores"]]
        coverage = [r["final_coverage"] for r in stable if r["final_coverage"] is not None]
        rows.append(
            {
                "category": category,
                "trials": len(records),
                "failed": len(records) - len(results),
                "unstable": len(results) - len(stable),
                "steps": records[0].config["episode"]["max_steps"] if records else "n/a",
                "score_mean": _round(float(np.mean(scores)) if scores else None),
                "score_sd": _round(float(np.std(scores)) if scores else None),
                "score_max": _round(float(np.max(scores)) if scores else None),
                "first_step_score": _round(float(np.mean(first)) if first else None),
                "coverage_final": _round(float(np.mean(coverage)) if coverage else None),
                "episode_s": _mean_wall_time(results),
            }
        )
    return rows


def flatten_experiment(
    categories: Sequence[str] = STUDY_CATEGORIES,
    size: SimulationTrials = QUICK_TRIALS,
    *,
    config: FlattenConfig | None = None,
    rng: int | np.random.Generator = 0,
    state: str = "displaced",
    cache: str | None = None,
    out: str | Path | None = None,
    runner: TrialRunner | None = None,
    scene: Mapping[str, object] | None = None,
) -> ExperimentTable:
    """Flatten disturbed garments, ``size.trials`` seeds per category, each episode with
    ``config`` (default ``FlattenConfig()``) for ``size.flatten_steps`` steps at most.

    ``out``, ``runner`` and ``scene`` as in :func:`fold_experiment`.

    Returns
    -------
    ExperimentTable
        :func:`flatten_table` rows and the trials' records.
    """
    trials = flatten_trials(
        categories, size, config=config, rng=rng, state=state, cache=cache, scene=scene
    )
    runner = TrialRunner(progress=False) if runner is None else runner
    run = runner.run(flatten_trial, trials, out)
    return ExperimentTable(rows=flatten_table(run, categories), run=run)
