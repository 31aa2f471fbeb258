"""Gymnasium environments of the simulated fold and flatten tasks.

Importing this package registers ``graphcloth/GarmentFold-v0`` and
``graphcloth/GarmentFlatten-v0``:

>>> import gymnasium                                                     # doctest: +SKIP
>>> import graphcloth.envs                                               # doctest: +SKIP
>>> env = gymnasium.make("graphcloth/GarmentFold-v0", category="trousers")  # doctest: +SKIP
>>> observation, info = env.reset(seed=0)                                # doctest: +SKIP
>>> action = env.unwrapped.planned_action()  # the study's next fold, as pixels  # doctest: +SKIP
>>> observation, reward, terminated, truncated, info = env.step(action)  # doctest: +SKIP

(``gymnasium.make("graphcloth.envs:graphcloth/GarmentFold-v0")`` imports the package itself.)
An observation is the overhead RGB-D view, an action a pick-and-place in pixels of that view,
run by the episodes' own grounding, motion planning and MuJoCo execution
(:func:`graphcloth.pipeline.step.run_step`). The environment classes load MuJoCo and the robot
models only when they are made.
"""

from __future__ import annotations

import importlib
import os
import sys

_GYMNASIUM_SETS = "PYGAME_HIDE_SUPPORT_PROMPT"
_restore = "gymnasium" not in sys.modules and _GYMNASIUM_SETS not in os.environ

from gymnasium.envs.registration import register, registry  # noqa: E402

# gymnasium's first import sets PYGAME_HIDE_SUPPORT_PROMPT; importing graphcloth changes
# nothing in the process (DESIGN.md), so that is undone
if _restore:
    os.environ.pop(_GYMNASIUM_SETS, None)

__all__ = ["ENV_IDS", "GarmentEnv", "GarmentFlattenEnv", "GarmentFoldEnv"]

#: The registered ids, by task.
ENV_IDS = {"fold": "graphcloth/GarmentFold-v0", "flatten": "graphcloth/GarmentFlatten-v0"}

_ENTRY_POINTS = {
    ENV_IDS["fold"]: "graphcloth.envs.fold:GarmentFoldEnv",
    ENV_IDS["flatten"]: "graphcloth.envs.flatten:GarmentFlattenEnv",
}
_EXPORTS = {
    "GarmentEnv": "graphcloth.envs.base",
    "GarmentFoldEnv": "graphcloth.envs.fold",
    "GarmentFlattenEnv": "graphcloth.envs.flatten",
}

for _id, _entry_point in _ENTRY_POINTS.items():
    # a re-imported package (importlib.reload) must not register twice
    if _id not in registry:
        register(id=_id, entry_point=_entry_point)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
