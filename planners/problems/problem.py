"""A motion-planning problem: one Baxter arm, a scene, a start and a goal configuration."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.baxter import ARMS, BaxterModel, load_baxter
from robots.checks import ArgumentValueError
from robots.obstacles import Obstacle


@dataclass(frozen=True, eq=False)
class MotionProblem:
    """One planning query.

    Attributes
    ----------
    name : str
        Unique within its set (e.g. ``"table_pick_place/03"``).
    arm : str
        ``"left"`` or ``"right"``: the arm that moves.
    start, goal : np.ndarray, shape (7,)
        Collision-free configurations of that arm, radians.
    obstacles : tuple of Obstacle
        The scene.
    locked_q : dict of str -> float
        Joints held elsewhere than their defaults (e.g. the other arm as an obstacle).
    description : str
        What the problem exercises.
    """

    name: str
    arm: str
    start: np.ndarray
    goal: np.ndarray
    obstacles: tuple[Obstacle, ...] = ()
    locked_q: dict[str, float] = field(default_factory=dict)
    description: str = ""

    def __post_init__(self):
        if self.arm not in ARMS:
            raise ArgumentValueError(f"problem {self.name!r}: arm must be one of {ARMS}")
        for label in ("start", "goal"):
            value = np.asarray(getattr(self, label), dtype=np.float64)
            if value.shape != (7,) or not np.all(np.isfinite(value)):
                raise ArgumentValueError(
                    f"problem {self.name!r}: {label} must be 7 finite joint values"
                )
            object.__setattr__(self, label, value)
        names = [o.name for o in self.obstacles]
        if len(set(names)) != len(names):
            raise ArgumentValueError(f"problem {self.name!r}: obstacle names repeat: {names}")
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "locked_q", {k: float(v) for k, v in self.locked_q.items()})

    def build_robot(self) -> BaxterModel:
        """The arm model with the other joints at ``locked_q`` and the obstacles added."""
        robot = load_baxter(self.arm, locked_q=self.locked_q or None)
        return robot.add_obstacles(self.obstacles)

    def to_dict(self) -> dict:
        """Plain-JSON form."""
        return {
            "name": self.name,
            "arm": self.arm,
            "start": self.start.tolist(),
            "goal": self.goal.tolist(),
            "obstacles": [o.to_dict() for o in self.obstacles],
            "locked_q": dict(self.locked_q),
            "description": self.description,
        }

    @classmethod
    def from_dict(cls, data: dict) -> MotionProblem:
        """Inverse of :meth:`to_dict`; raises ValueError naming a missing field."""
        missing = [k for k in ("name", "arm", "start", "goal") if k not in data]
        if missing:
            raise ArgumentValueError(f"problem JSON lacks the fields {missing}")
        return cls(
            name=str(data["name"]),
            arm=str(data["arm"]),
            start=np.asarray(data["start"], dtype=np.float64),
            goal=np.asarray(data["goal"], dtype=np.float64),
            obstacles=tuple(Obstacle.from_dict(o) for o in data.get("obstacles", [])),
            locked_q=dict(data.get("locked_q", {})),
            description=str(data.get("description", "")),
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MotionProblem):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None
