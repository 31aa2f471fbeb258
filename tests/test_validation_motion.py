"""Motion planning options: a time limit the user gives holds whatever the other options
(planner_range, the cause of the endless connect step, is checked), ``timeout_s=inf`` means
no limit, and every numeric option and seed is checked."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given
from test_validation_support import ODD_NUMBERS, ODD_TYPES, PROPERTY, refused_naming, within

from planners.motion import MotionPlanner
from planners.motion.shortcut import shorten_path
from planners.problems import load_problem
from planners.problems.generate import random_problems


@cache
def _problem():
    problem = load_problem("box_obstacle/01")
    return problem, problem.build_robot()


@given(value=ODD_NUMBERS)
@PROPERTY
def test_planner_range_is_checked(value):
    _, robot = _problem()
    planner, error = within(MotionPlanner, robot, planner_range=value)
    if error is not None:
        refused_naming(error, "planner_range")
    else:
        assert 1e-2 <= planner.planner_range <= 100


def test_tiny_planner_range_is_refused_not_run():
    _, robot = _problem()
    with pytest.raises(ValueError, match="planner_range"):
        MotionPlanner(robot, planner_range=1e-9)


@given(value=ODD_NUMBERS)
@PROPERTY
def test_timeout_is_checked(value):
    problem, robot = _problem()
    planner = MotionPlanner(robot)
    if 0 < value < math.inf:
        return  # a finite positive limit plans or times out (tests of the planner); not here
    result, error = within(planner.plan, problem.start, problem.goal, timeout_s=value, rng=3)
    if value == math.inf:
        assert error is None and np.allclose(result.path[-1], problem.goal)
    else:
        refused_naming(error, "timeout_s")


def test_infinite_timeout_plans_through_the_planner():
    problem, robot = _problem()
    plan = MotionPlanner(robot, direct_first=False).plan(
        problem.start, problem.goal, timeout_s=math.inf, rng=3
    )
    assert plan.statistics.status != "Direct edge"
    np.testing.assert_allclose(plan.path[0], problem.start)


@given(value=ODD_NUMBERS)
@PROPERTY
def test_shortcut_attempts_is_checked(value):
    _, robot = _problem()
    planner, error = within(MotionPlanner, robot, shortcut_attempts=value)
    if error is not None:
        refused_naming(error, "shortcut_attempts")
    else:
        assert isinstance(planner.shortcut_attempts, int) and planner.shortcut_attempts >= 0


@pytest.mark.parametrize("rng", [None, 1.5, -1, "3", True])
def test_sampling_refuses_bad_seeds(rng):
    problem, robot = _problem()
    planner = MotionPlanner(robot)
    path = np.vstack([problem.start, problem.goal])
    with pytest.raises((TypeError, ValueError), match="rng"):
        shorten_path(path, planner.checker.motion_valid, rng=rng)
    with pytest.raises((TypeError, ValueError), match="rng"):
        random_problems(1, rng=rng)


@given(value=ODD_TYPES)
@PROPERTY
def test_plan_refuses_odd_time_limits(value):
    problem, robot = _problem()
    planner = MotionPlanner(robot)
    _, error = within(planner.plan, problem.start, problem.goal, timeout_s=value)
    refused_naming(error, "timeout_s")
