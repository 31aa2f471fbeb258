"""The Baxter motion-planning problem suite: named problem sets stored as JSON, and a seeded
generator of random problems in the spirit of MotionBenchMaker."""

from planners.problems.library import PROBLEM_SETS, load_problem, load_problem_set
from planners.problems.problem import MotionProblem
from robots.obstacles import Obstacle

__all__ = ["PROBLEM_SETS", "MotionProblem", "Obstacle", "load_problem", "load_problem_set"]
