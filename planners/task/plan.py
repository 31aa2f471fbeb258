"""Plans: ordered (pick node -> place node) steps over a garment graph, with JSON I/O.

The JSON form is a public contract::

    {"kind": "fold" | "flatten", "category": str | null, "image_size": [w, h],
     "steps": [{"pick": {"node": int, "xy": [x, y]}, "place": {"node": int, "xy": [x, y]}}, ...]}

Pick nodes index the graph the plan was made on (the current contour, for flatten plans);
place nodes index the same graph for fold plans, and the target contour for flatten plans.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Self

from planners.task.documents import check_document, check_inside, load_schema, read_json
from robots.checks import ArgumentTypeError, check_integer

if TYPE_CHECKING:
    from planners.task.pick import PickPlan

__all__ = ["Plan", "PlanError", "PlanKind", "Step", "Target", "load_plan"]


class PlanKind(StrEnum):
    """What a plan does: fold a skeleton's leaves, or flatten a contour onto its target."""

    FOLD = "fold"
    FLATTEN = "flatten"
    PICK = "pick"


#: The JSON Schema of fold and flatten plans, a file of this package.
PLAN_SCHEMA = "plan.schema.json"

#: The kinds a :class:`Plan` holds; pick plans are :class:`planners.task.pick.PickPlan`.
PLAN_KINDS = (PlanKind.FOLD.value, PlanKind.FLATTEN.value)


class PlanError(ValueError):
    """A graph that cannot be planned on, or a malformed plan document."""


@dataclass(frozen=True)
class Target:
    """A graph node and its image position (x, y) in pixels."""

    node: int
    xy: tuple[float, float]

    def to_json(self) -> dict[str, Any]:
        return {"node": int(self.node), "xy": [float(self.xy[0]), float(self.xy[1])]}

    @classmethod
    def from_json(cls, document: dict[str, Any]) -> Target:
        x, y = document["xy"]
        return cls(int(document["node"]), (float(x), float(y)))


@dataclass(frozen=True)
class Step:
    """Pick the garment at ``pick`` and place that point at ``place``."""

    pick: Target
    place: Target

    def to_json(self) -> dict[str, Any]:
        return {"pick": self.pick.to_json(), "place": self.place.to_json()}

    @classmethod
    def from_json(cls, document: dict[str, Any]) -> Step:
        return cls(Target.from_json(document["pick"]), Target.from_json(document["place"]))


class PlanFile:
    """``save`` and ``load`` for a plan with ``to_json`` / ``from_json`` and a schema."""

    _what: ClassVar[str] = "a plan"

    def save(self, path: str | Path) -> None:
        """Write the plan as standard JSON (no ``NaN``) to ``path``.

        Raises
        ------
        PlanError
            The plan does not follow the schema (it would not load back).
        """
        document = self.to_json()
        type(self).from_json(document, where=self._what.removeprefix("a "))
        Path(path).write_text(json.dumps(document, indent=1, allow_nan=False))

    @classmethod
    def load(cls, path: str | Path) -> Self:
        """Read a plan written by :meth:`save`.

        Raises
        ------
        PlanError
            The file cannot be read, is not JSON or does not follow the plan's schema; the
            message names the path and the field.
        """
        return cls.from_json(read_json(path, what=cls._what, error=PlanError), where=str(path))


@dataclass(frozen=True)
class Plan(PlanFile):
    """A fold or flatten plan.

    Attributes
    ----------
    kind
        A :class:`PlanKind` value (``"fold"`` or ``"flatten"``).
    category
        Garment category name, or ``None`` when unknown.
    image_size
        (width, height) in pixels of the image the graph came from.
    steps
        The steps, in execution order.
    """

    kind: str
    category: str | None
    image_size: tuple[int, int]
    steps: tuple[Step, ...]

    def __post_init__(self) -> None:
        if self.kind not in PLAN_KINDS:
            raise PlanError(f"plan kind must be one of {PLAN_KINDS}, got {self.kind!r}")
        if self.category is not None and not isinstance(self.category, str):
            raise ArgumentTypeError(f"category must be a str or None, got {self.category!r}")
        if isinstance(self.image_size, str | bytes) or len(self.image_size) != 2:
            raise ArgumentTypeError(f"image_size must be (width, height), got {self.image_size!r}")
        for name, value in zip(("width", "height"), self.image_size, strict=True):
            check_integer(value, f"image_size {name}", minimum=1)
        if not all(isinstance(step, Step) for step in self.steps):
            raise ArgumentTypeError("steps must be Step objects")

    def __len__(self) -> int:
        return len(self.steps)

    def to_json(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "category": self.category,
            "image_size": [int(self.image_size[0]), int(self.image_size[1])],
            "steps": [step.to_json() for step in self.steps],
        }

    @classmethod
    def from_json(cls, document: Any, *, where: str = "plan document") -> Plan:
        """The plan of a JSON document, checked against ``plan.schema.json``.

        Raises
        ------
        PlanError
            The first offending field, by its path in the document, or a pick plan.
        """
        if isinstance(document, dict) and document.get("kind") == PlanKind.PICK:
            raise PlanError("a pick plan: read it with planners.task.PickPlan or load_plan")
        check_document(document, load_schema(PLAN_SCHEMA), error=PlanError, where=where)
        width, height = (int(v) for v in document["image_size"])
        for index, step in enumerate(document["steps"]):
            for part in ("pick", "place"):
                field = f"{where}.steps[{index}].{part}.xy"
                check_inside(step[part]["xy"], (width, height), field, error=PlanError)
        return cls(
            kind=document["kind"],
            category=document.get("category"),
            image_size=(width, height),
            steps=tuple(Step.from_json(step) for step in document["steps"]),
        )


def load_plan(path: str | Path) -> Plan | PickPlan:
    """Read any plan written by a plan's ``save`` (fold, flatten or pick), by its ``kind``."""
    from planners.task.pick import PickPlan  # pick.py imports this module

    document = read_json(path, what="a plan", error=PlanError)
    if not isinstance(document, dict):
        raise PlanError(f"{path} must hold a JSON object, got {type(document).__name__}")
    reader = PickPlan if document.get("kind") == PlanKind.PICK else Plan
    return reader.from_json(document, where=str(path))
