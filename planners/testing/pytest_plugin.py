"""pytest plugin: the Baxter problem suite as fixtures.

Load it with ``pytest -p planners.testing.pytest_plugin``. It adds the option
``--motion-problems SET`` (a stored set name or ``all``, default ``all``) and:

- ``motion_problem``: a test asking for it runs once per problem of the chosen set;
- ``motion_robot``: the arm model of that problem, obstacles added;
- ``motion_checks``: the module :mod:`planners.testing.checks` (``assert_collision_free``,
  ``assert_within_limits``, ``assert_reaches``, ``assert_executes``).
"""

from __future__ import annotations

import pytest

from planners.problems.library import load_problem_set
from planners.testing import checks


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--motion-problems",
        default="all",
        help="Baxter problem set the motion_problem fixture runs over (a set name or 'all')",
    )


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "motion_problem" in metafunc.fixturenames:
        problems = load_problem_set(metafunc.config.getoption("--motion-problems"))
        metafunc.parametrize("motion_problem", problems, ids=[p.name for p in problems])


@pytest.fixture
def motion_robot(motion_problem):
    """The arm model of the current problem, its obstacles added."""
    return motion_problem.build_robot()


@pytest.fixture
def motion_checks():
    """The suite's assertions (:mod:`planners.testing.checks`)."""
    return checks
