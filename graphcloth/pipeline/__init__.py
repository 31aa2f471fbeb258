"""Fold and flatten episodes executed end to end by Baxter on simulated cloth.

>>> from graphcloth.pipeline import FoldConfig, make_scene, run_fold_episode  # doctest: +SKIP
>>> with make_scene("short-sleeve-top", seed=0) as scene:                      # doctest: +SKIP
...     result = run_fold_episode(scene, FoldConfig(), category="short-sleeve-top")
...     result.correct_fraction

One module per stage: :mod:`~graphcloth.pipeline.config` and
:mod:`~graphcloth.pipeline.flatten_config` (settings),
:mod:`~graphcloth.pipeline.runner` (the episode loop every task shares),
:mod:`~graphcloth.pipeline.step` (one pick-and-place step; where its carry may end:
:mod:`~graphcloth.pipeline.step_targets`; its execution:
:mod:`~graphcloth.pipeline.step_execution`), :mod:`~graphcloth.pipeline.folding` and
:mod:`~graphcloth.pipeline.flattening` (the tasks). The names below are imported lazily:
the scene and the episodes load MuJoCo and the robot models.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "GarmentScene": "graphcloth.pipeline.scene",
    "SceneConfig": "graphcloth.pipeline.scene",
    "make_scene": "graphcloth.pipeline.scene",
    "FoldConfig": "graphcloth.pipeline.config",
    "FlattenConfig": "graphcloth.pipeline.flatten_config",
    "load_config": "graphcloth.pipeline.config",
    "run_fold_episode": "graphcloth.pipeline.folding",
    "run_flatten_episode": "graphcloth.pipeline.flattening",
    "StoreConfig": "graphcloth.pipeline.store_config",
    "StoreScene": "graphcloth.pipeline.store_scene",
    "StoreResult": "graphcloth.pipeline.store_results",
    "GraspOutcome": "graphcloth.pipeline.store_results",
    "run_store_episode": "graphcloth.pipeline.storing",
    "run_episode": "graphcloth.pipeline.runner",
    "EpisodeTask": "graphcloth.pipeline.runner",
    "PerceptionRecord": "graphcloth.pipeline.runner",
    "EpisodeResult": "graphcloth.pipeline.results",
    "StepResult": "graphcloth.pipeline.results",
    "Observation": "graphcloth.pipeline.perception",
    "PerceptionError": "graphcloth.pipeline.perception",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
