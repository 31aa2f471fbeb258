"""Seeded problem generation: random table scenes (MotionBenchMaker-like) and the named sets.

Run ``python -m planners.problems.generate`` to rewrite the stored sets in ``data/``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from planners.motion.collision import DEFAULT_CLEARANCE, CollisionChecker
from planners.problems.library import save_problem_set
from planners.problems.problem import MotionProblem
from planners.problems.scene import TABLE_TOP_Z, Obstacle, basket, table
from robots.baxter import READY_POSE, BaxterModel, arm_joint_names, load_baxter
from robots.checks import as_generator, check_integer
from robots.kinematics import IKError, solve_ik


class ProblemGenerationError(RuntimeError):
    """No valid problem could be drawn within the attempts allowed."""


def _mirror(y: float, arm: str) -> float:
    """Positions are written for the left arm (y > 0 on its side) and mirrored for the right."""
    return y if arm == "left" else -y


def top_down_configuration(
    robot: BaxterModel, position: Sequence[float], *, rng: int | np.random.Generator = 0
) -> np.ndarray:
    """Collision-free arm configuration with the gripper pointing down at ``position`` (m).

    ``rng`` (a seed or generator) draws the IK restarts.
    """
    return solve_ik(
        robot,
        np.asarray(position, dtype=np.float64),
        mode="top_down",
        rng=rng,
        collision_free=True,
    ).q


def _scene_robot(arm: str, obstacles: Sequence[Obstacle], locked_q=None) -> BaxterModel:
    robot = load_baxter(arm, locked_q=locked_q)
    return robot.add_obstacles(obstacles)


def _chain(
    set_name: str,
    arm: str,
    obstacles: Sequence[Obstacle],
    targets: Sequence[Sequence[float]],
    description: str,
    locked_q: dict[str, float] | None = None,
    start: np.ndarray | None = None,
) -> list[MotionProblem]:
    """Problems from the ready pose (or ``start``) through each top-down target in turn."""
    robot = _scene_robot(arm, obstacles, locked_q)
    current = robot.neutral() if start is None else start
    problems = []
    for index, target in enumerate(targets):
        goal = top_down_configuration(robot, target, rng=index)
        problems.append(
            MotionProblem(
                name=f"{set_name}/{index:02d}",
                arm=arm,
                start=current,
                goal=goal,
                obstacles=tuple(obstacles),
                locked_q=dict(locked_q or {}),
                description=f"{description}; gripper down at {np.round(target, 3).tolist()} m",
            )
        )
        current = goal
    return problems


def table_pick_place(arm: str = "left") -> list[MotionProblem]:
    """Pick and place moves between grasp points 5 cm above the table, over its reachable part."""
    z = TABLE_TOP_Z + 0.05
    targets = [(x, _mirror(y, arm), z) for y in (0.0, 0.2, 0.4) for x in (0.55, 0.65, 0.75)]
    return _chain("table_pick_place", arm, [table()], targets, "table pick/place transit")


def basket_problems(arm: str = "left") -> list[MotionProblem]:
    """Reaching into a basket (30 cm inside, 15 cm walls) from the table and back out."""
    centre = (0.65, _mirror(0.3, arm))
    obstacles = [table(), *basket(centre)]
    inside_z = TABLE_TOP_Z + 0.07
    outside = (0.65, _mirror(0.0, arm), TABLE_TOP_Z + 0.06)
    targets = []
    for dx, dy in ((0.0, 0.0), (0.06, 0.06), (-0.06, 0.06), (0.06, -0.06), (-0.06, -0.06)):
        targets += [(centre[0] + dx, centre[1] + dy, inside_z), outside]
    return _chain("basket", arm, obstacles, targets, "into and out of a basket")


def box_obstacle_problems(arm: str = "left") -> list[MotionProblem]:
    """From one side of a box on the table to the other, low over the table."""
    problems = []
    z = TABLE_TOP_Z + 0.06
    for index, (x, height) in enumerate(((0.65, 0.25), (0.7, 0.35), (0.6, 0.45), (0.72, 0.3))):
        box = Obstacle(
            "box", "box", (0.12, 0.12, height), (x, _mirror(0.25, arm), TABLE_TOP_Z + height / 2)
        )
        obstacles = [table(), box]
        robot = _scene_robot(arm, obstacles)
        start = top_down_configuration(robot, (x, _mirror(0.05, arm), z), rng=index)
        goal = top_down_configuration(robot, (x, _mirror(0.45, arm), z), rng=index)
        problems.append(
            MotionProblem(
                f"box_obstacle/{index:02d}",
                arm,
                start,
                goal,
                tuple(obstacles),
                description=f"around a {height:.2f} m box at x = {x} m",
            )
        )
    return problems


def narrow_passage_problems(arm: str = "left") -> list[MotionProblem]:
    """Down into the slot between two tall walls on the table, and out again."""
    problems = []
    for index, (x, gap) in enumerate(((0.65, 0.16), (0.7, 0.14), (0.6, 0.15), (0.72, 0.13))):
        y = _mirror(0.4, arm)
        walls = [
            Obstacle(
                f"wall_{side}",
                "box",
                (0.2, 0.02, 0.3),
                (x, y + sign * (gap / 2 + 0.01), TABLE_TOP_Z + 0.15),
            )
            for side, sign in (("a", 1.0), ("b", -1.0))
        ]
        obstacles = [table(), *walls]
        robot = _scene_robot(arm, obstacles)
        goal = top_down_configuration(robot, (x, y, TABLE_TOP_Z + 0.1), rng=index)
        problems.append(
            MotionProblem(
                f"narrow_passage/{index:02d}",
                arm,
                robot.neutral(),
                goal,
                tuple(obstacles),
                description=f"into a {gap:.2f} m slot between two 30 cm walls at x = {x} m",
            )
        )
    return problems


def other_arm_problems(arm: str = "left") -> list[MotionProblem]:
    """The other arm held in its ready pose over the table, as an obstacle."""
    other = "right" if arm == "left" else "left"
    locked_q = dict(zip(arm_joint_names(other), READY_POSE[other], strict=True))
    z = TABLE_TOP_Z + 0.08
    targets = [
        (0.7, _mirror(-0.05, arm), z),
        (0.75, _mirror(0.1, arm), z),
        (0.6, _mirror(0.05, arm), z + 0.1),
        (0.7, _mirror(-0.1, arm), z),
    ]
    return _chain("other_arm", arm, [table()], targets, "next to the other arm", locked_q)


def random_problems(
    count: int,
    *,
    rng: int | np.random.Generator,
    arm: str = "left",
    boxes: int = 3,
    max_attempts: int = 200,
    straight_blocked: bool = True,
) -> list[MotionProblem]:
    """Random table scenes with boxes, and start/goal grasp poses among them.

    Boxes (5-15 cm wide, 5-30 cm tall) stand on the table in the arm's half; start and goal are
    top-down grasp points 5-35 cm above the table, solved by IK collision-free and at least
    the planner's default clearance from the boxes and table. Most such pairs see each other
    along a straight joint-space edge, which makes trivial queries; by default a draw is kept
    only when that edge is blocked, so that a planner must search.

    Parameters
    ----------
    count : int
        Number of problems.
    rng : int or numpy.random.Generator
        Seed or generator of the scenes and ends drawn (SPEC 7).
    arm : {"left", "right"}
    boxes : int
        Boxes per scene.
    max_attempts : int
        Draws allowed per problem before giving up.
    straight_blocked : bool
        Keep only problems whose straight start-goal edge collides (at the default
        resolution).

    Raises
    ------
    ProblemGenerationError
        If a problem needs more than ``max_attempts`` draws.
    """
    check_integer(count, "count", minimum=0, maximum=10_000)
    check_integer(boxes, "boxes", minimum=0, maximum=100)
    check_integer(max_attempts, "max_attempts", minimum=1)
    rng = as_generator(rng, name="random_problems")
    problems = []
    for index in range(count):
        for _ in range(max_attempts):
            obstacles = [table()]
            for b in range(boxes):
                width, depth = rng.uniform(0.05, 0.15, size=2)
                height = rng.uniform(0.05, 0.3)
                x = rng.uniform(0.55, 0.95)
                y = _mirror(rng.uniform(-0.1, 0.65), arm)
                obstacles.append(
                    Obstacle(
                        f"box_{b}",
                        "box",
                        (width, depth, height),
                        (x, y, TABLE_TOP_Z + height / 2),
                        (0.0, 0.0, rng.uniform(-np.pi, np.pi)),
                    )
                )
            robot = _scene_robot(arm, obstacles)
            ends = []
            for _end in range(2):
                position = (
                    rng.uniform(0.5, 0.78),
                    _mirror(rng.uniform(0.0, 0.45), arm),
                    TABLE_TOP_Z + rng.uniform(0.05, 0.35),
                )
                try:
                    ends.append(
                        top_down_configuration(robot, position, rng=int(rng.integers(1 << 30)))
                    )
                except IKError:
                    break
            checker = CollisionChecker.for_robot(robot, clearance=DEFAULT_CLEARANCE)
            if (
                len(ends) == 2
                and all(checker.is_valid(q) for q in ends)
                and not (straight_blocked and checker.motion_valid(*ends))
            ):
                problems.append(
                    MotionProblem(
                        f"random/{index:03d}",
                        arm,
                        ends[0],
                        ends[1],
                        tuple(obstacles),
                        description=f"random table scene with {boxes} boxes",
                    )
                )
                break
        else:
            raise ProblemGenerationError(
                f"no valid random problem found in {max_attempts} draws (problem {index})"
            )
    return problems


NAMED_SET_BUILDERS = {
    "table_pick_place": table_pick_place,
    "basket": basket_problems,
    "box_obstacle": box_obstacle_problems,
    "narrow_passage": narrow_passage_problems,
    "other_arm": other_arm_problems,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite the stored problem sets (all, or those named on the command line)."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("sets", nargs="*", default=list(NAMED_SET_BUILDERS))
    args = parser.parse_args(argv)
    for name in args.sets:
        if name not in NAMED_SET_BUILDERS:
            parser.error(f"unknown set {name!r}; expected some of {list(NAMED_SET_BUILDERS)}")
        problems = NAMED_SET_BUILDERS[name]()
        print(f"{name}: {len(problems)} problems -> {save_problem_set(name, problems)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
