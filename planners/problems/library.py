"""The named problem sets, stored as JSON files next to this module."""

from __future__ import annotations

import json
from pathlib import Path

from planners.problems.problem import MotionProblem
from robots.checks import ArgumentValueError

DATA_DIR = Path(__file__).parent / "data"
#: Names of the stored problem sets.
PROBLEM_SETS: tuple[str, ...] = (
    "table_pick_place",
    "basket",
    "box_obstacle",
    "narrow_passage",
    "other_arm",
)


def load_problem_set(name: str) -> list[MotionProblem]:
    """Problems of one stored set, or of every set for ``name="all"``.

    Raises
    ------
    ValueError
        Unknown set name.
    """
    if name == "all":
        return [p for set_name in PROBLEM_SETS for p in load_problem_set(set_name)]
    if name not in PROBLEM_SETS:
        raise ArgumentValueError(
            f"unknown problem set {name!r}; expected 'all' or one of {PROBLEM_SETS}"
        )
    data = json.loads((DATA_DIR / f"{name}.json").read_text())
    return [MotionProblem.from_dict(entry) for entry in data["problems"]]


def load_problem(name: str) -> MotionProblem:
    """One stored problem by its full name, e.g. ``"basket/02"``."""
    set_name = name.split("/", 1)[0]
    for problem in load_problem_set(set_name):
        if problem.name == name:
            return problem
    raise ArgumentValueError(f"no problem named {name!r} in set {set_name!r}")


def save_problem_set(name: str, problems: list[MotionProblem], folder: Path = DATA_DIR) -> Path:
    """Write problems as the JSON file of set ``name`` in ``folder``; returns the file."""
    path = Path(folder) / f"{name}.json"
    path.write_text(json.dumps({"problems": [p.to_dict() for p in problems]}, indent=1))
    return path
