"""What a result needs to be reproduced: the settings, the seeds, the command, the versions."""

from __future__ import annotations

import dataclasses
import os
import platform
import shlex
import sys
from importlib import metadata
from typing import Any

__all__ = ["PACKAGES", "package_versions", "provenance"]

#: Distributions whose versions a result records (``pin`` is Pinocchio's).
PACKAGES = ("graphcloth", "mujoco", "ompl", "pin", "torch")


def package_versions(packages: tuple[str, ...] = PACKAGES) -> dict[str, str | None]:
    """Installed version of each distribution (None where it is not installed)."""
    versions: dict[str, str | None] = {}
    for name in packages:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        value = dataclasses.asdict(value)
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    return value


def _command(argv: list[str]) -> str:
    """The command line as one shell string; ``python -m graphcloth`` and the console script
    both read ``graphcloth ...``."""
    if argv:
        program = os.path.normpath(argv[0])
        if program.endswith(os.path.join("graphcloth", "__main__.py")) or (
            os.path.basename(program) == "graphcloth"
        ):
            argv = ["graphcloth", *argv[1:]]
    return shlex.join(argv)


def provenance(
    *,
    config: Any,
    seeds: dict[str, int],
    scene: Any = None,
    argv: list[str] | None = None,
) -> dict[str, Any]:
    """A JSON-ready record of how a result was made.

    Parameters
    ----------
    config : dataclass or dict
        The episode's or experiment's settings (a ``FoldConfig``, say).
    seeds : dict of str to int
        Every seed that fed the result, by what it seeded (``{"scene": 0, "episode": 1}``).
    scene : dataclass or dict, optional
        The scene's description (its ``SceneConfig``).
    argv : list of str, optional
        The command line (default ``sys.argv``).

    Returns
    -------
    dict
        ``config``, ``seeds``, ``scene``, ``command`` (one shell-quoted string), ``python``
        and ``versions`` (:func:`package_versions`).
    """
    argv = sys.argv if argv is None else argv
    return {
        "config": _plain(config),
        "seeds": dict(seeds),
        "scene": _plain(scene),
        "command": _command(argv),
        "python": platform.python_version(),
        "versions": package_versions(),
    }
