"""Reusable checks for Baxter trajectories, for the project's tests and users' own suites."""

from planners.testing.checks import (
    assert_collision_free,
    assert_executes,
    assert_reaches,
    assert_within_limits,
)

__all__ = ["assert_collision_free", "assert_executes", "assert_reaches", "assert_within_limits"]
