"""Fold and flatten pipelines executed end to end by Baxter on simulated cloth.

>>> from graphcloth.pipeline import fold, make_scene           # doctest: +SKIP
>>> with make_scene("short-sleeve-top", seed=0) as scene:       # doctest: +SKIP
...     result = fold(scene, "short-sleeve-top")
...     result.correct_fraction

Import :mod:`graphcloth.pipeline.scene` and :mod:`graphcloth.pipeline.episodes` lazily
through this package: they load MuJoCo and the robot models.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "GarmentScene": "graphcloth.pipeline.scene",
    "SceneConfig": "graphcloth.pipeline.scene",
    "make_scene": "graphcloth.pipeline.scene",
    "fold": "graphcloth.pipeline.episodes",
    "flatten": "graphcloth.pipeline.episodes",
    "PerceptionRecord": "graphcloth.pipeline.episodes",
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
