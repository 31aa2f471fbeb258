"""Motion planning options: a time limit the user gives holds whatever the other options
(planner_range, the cause of the endless connect step, and the edge resolution are checked;
past the limit no edge is checked and a late solution is refused), ``timeout_s=inf`` means
no limit, and every numeric option and seed is checked."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_validation_support import (
    ODD_NUMBERS,
    ODD_TYPES,
    PROPERTY,
    refused_naming,
    time_limit,
    within,
)

from planners.motion import MotionPlanner, PlannerTimeout
from planners.motion.ompl_planning import (
    LATE_SLACK_S,
    MAX_PLANNER_RANGE,
    MIN_PLANNER_RANGE,
    PLANNER_NAMES,
)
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


@pytest.mark.parametrize("name", PLANNER_NAMES)
def test_past_the_time_limit_no_edge_is_checked(name):
    # 1 microsecond passes before any planner reaches its first edge: the guard refuses every
    # edge from then on, so none is checked, whatever the planner does between its looks at
    # OMPL's termination condition (PRM's first construction round checked edges here).
    problem, robot = _problem()
    planner = MotionPlanner(robot, planner=name, direct_first=False)
    with time_limit(5.0), pytest.raises(PlannerTimeout) as timeout:
        planner.plan(problem.start, problem.goal, timeout_s=1e-6, rng=3)
    assert timeout.value.statistics.motion_checks == 0
    assert timeout.value.statistics.states_in_edges == 0


@given(
    name=st.sampled_from(PLANNER_NAMES),
    timeout_s=st.sampled_from([1e-5, 1e-3, 1e-2, 5e-2]),
    planner_range=st.sampled_from([None, MIN_PLANNER_RANGE, MAX_PLANNER_RANGE]),
    resolution=st.sampled_from([1e-3, 0.02, 0.5]),
)
@settings(PROPERTY, max_examples=16)
def test_a_tiny_time_limit_gives_a_timeout_or_a_valid_path(
    name, timeout_s, planner_range, resolution
):
    problem, robot = _problem()
    has_range = name in {"RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "SORRTstar"}
    has_range |= name in {"KPIECE1", "BKPIECE1", "LBKPIECE1"}
    planner = MotionPlanner(
        robot,
        planner=name,
        direct_first=False,
        resolution=resolution,
        planner_range=planner_range if has_range else None,
        shortcut_attempts=0,
    )
    try:
        with time_limit(10.0):
            plan = planner.plan(problem.start, problem.goal, timeout_s=timeout_s, rng=3)
    except PlannerTimeout as timeout:
        assert str(timeout) and timeout.statistics.planner == name
        return
    # a solution is returned only in time, and it is a valid path from start to goal
    assert plan.statistics.plan_time_s <= timeout_s + LATE_SLACK_S
    np.testing.assert_array_equal(plan.path[0], problem.start)
    np.testing.assert_array_equal(plan.path[-1], problem.goal)
    assert planner.checker.path_valid(plan.raw_path)


@pytest.mark.parametrize("resolution", [0.0, 1e-9, 1e-4, math.nan, math.inf])
def test_edge_resolutions_that_never_end_are_refused(resolution):
    _, robot = _problem()
    with pytest.raises(ValueError, match="resolution"):
        MotionPlanner(robot, resolution=resolution)
