"""Joint-space planning with OMPL over a :class:`CollisionChecker`.

Every OMPL object lives only inside :func:`plan_joint_path` and is released when it returns,
so that nanobind reports no leaked instances at interpreter exit. Optimising planners
(RRT*, BIT*, PRM*...) are given a path-length objective whose cost threshold is infinite, so
that every planner stops at its first exact solution: the time measured is the time to a
first solution, which post-processing then shortens. OMPL's AORRTC is left out: with that
objective it reports its first solution as a zero-length path and fails.

The time limit holds whatever a planner does between its looks at the termination condition
(RRT-Connect's connect step extends until an edge is refused): once the limit is past, every
edge check answers "invalid" at once (a long edge is cut short), so that no tree grows and
every inner loop ends; states are still checked, so that the start and goal stay valid. A
solution that comes after ``timeout_s + LATE_SLACK_S`` is refused as late
(:class:`PlannerTimeout`) rather than returned.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from planners.motion.collision import CollisionChecker, edge_check_order
from planners.motion.errors import PlannerStatistics, PlannerTimeout, UnknownPlanner
from planners.timing import timed
from robots.checks import ArgumentValueError, as_seed, check_number, check_vector

# Planner progress messages would flood every query; warnings and errors still show.
ou.setLogLevel(ou.LOG_WARN)

#: Planner name -> OMPL geometric planner class, as offered by the ``ompl`` 2.x wheel.
_PLANNER_CLASSES: dict[str, Callable[[ob.SpaceInformation], ob.Planner]] = {
    "RRTConnect": og.RRTConnect,
    "RRT": og.RRT,
    "RRTstar": og.RRTstar,
    "InformedRRTstar": og.InformedRRTstar,
    "SORRTstar": og.SORRTstar,
    "BITstar": og.BITstar,
    "PRM": og.PRM,
    "PRMstar": og.PRMstar,
    "FMT": og.FMT,
    "BFMT": og.BFMT,
    "KPIECE1": og.KPIECE1,
    "BKPIECE1": og.BKPIECE1,
    "LBKPIECE1": og.LBKPIECE1,
}
#: Names accepted by :func:`plan_joint_path`.
PLANNER_NAMES: tuple[str, ...] = tuple(_PLANNER_CLASSES)
#: Planners that accept a maximum extension length (``setRange``).
_HAS_RANGE = {"RRTConnect", "RRT", "RRTstar", "InformedRRTstar", "SORRTstar"}
_HAS_RANGE |= {"KPIECE1", "BKPIECE1", "LBKPIECE1"}


#: Shortest tree extension accepted, radians. RRT-Connect's connect step extends towards the
#: other tree until it stops advancing without looking at the time limit: about
#: distance / range edge checks, which a range of 1e-9 rad makes endless.
MIN_PLANNER_RANGE = 1e-2
#: Longest tree extension accepted, radians (well beyond the 7-joint arm's whole range).
MAX_PLANNER_RANGE = 100.0
#: Seconds past ``timeout_s`` that a solve may return in with its solution: the edge check in
#: progress when the limit passes finishes (a few milliseconds at the default resolution) and
#: OMPL returns. A solution that comes later is refused as late.
LATE_SLACK_S = 0.05
#: Longest time limit given to OMPL's own clock, s: longer ones overflow its deadline into the
#: past (an immediate timeout), so that beyond it only our deadline and ``solved`` stop it.
_OMPL_LONGEST_S = 1e6
#: Configurations of an edge checked between two looks at the deadline (about a millisecond).
_EDGE_CHUNK = 32


def check_timeout(timeout_s: float) -> float:
    """``timeout_s`` as a float in (0, inf] seconds (``inf``: no limit, until a solution)."""
    return check_number(timeout_s, "timeout_s", minimum=0.0, low_open=True, allow_inf=True)


def check_planner_range(planner_range: float | None, planner: str) -> float | None:
    """``planner_range`` as a float in [:data:`MIN_PLANNER_RANGE`, :data:`MAX_PLANNER_RANGE`]
    radians, for a planner that has a range; ``None`` as it is."""
    if planner_range is None:
        return None
    if planner not in _HAS_RANGE:
        raise ArgumentValueError(f"planner_range: planner {planner!r} has no range setting")
    return check_number(
        planner_range, "planner_range", minimum=MIN_PLANNER_RANGE, maximum=MAX_PLANNER_RANGE
    )


def check_planner_name(name: str) -> str:
    """Return ``name`` if OMPL offers a planner of that name, else raise :class:`UnknownPlanner`."""
    if not isinstance(name, str) or name not in _PLANNER_CLASSES:
        raise UnknownPlanner(f"unknown planner {name!r}; expected one of {list(PLANNER_NAMES)}")
    return name


def ompl_seed(rng: int | np.random.Generator) -> int:
    """The OMPL seed (1 .. 2**32 - 1) that ``rng`` stands for.

    An integer is the seed itself (so that a run is named by it); a generator gives the next
    integer it draws.
    """
    if isinstance(rng, np.random.Generator):
        return int(rng.integers(1, 2**32))
    seed = as_seed(rng, name="OMPL")
    if not 0 < seed < 2**32:
        raise ArgumentValueError(f"OMPL: rng must be an int seed in 1 .. 2**32 - 1, got {seed}")
    return seed


def seed_ompl(seed: int) -> None:
    """Seed OMPL's random number generators (the next planner run is then reproducible).

    OMPL logs an error when a seed is set after sampling started, yet re-seeds all the same;
    the message is silenced here because re-seeding per query is intended.
    """
    if not 0 < int(seed) < 2**32:
        raise ArgumentValueError(f"OMPL seeds must be within 1 .. 2**32 - 1, got {seed}")
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed))
    finally:
        ou.setLogLevel(level)


class _Deadline:
    """The wall-clock end of one solve: ``deadline()`` is True once ``seconds`` have passed."""

    def __init__(self, seconds: float):
        self.seconds = seconds
        self.end = time.perf_counter() + seconds

    def __call__(self) -> bool:
        return time.perf_counter() >= self.end


class _EdgeValidator(ob.MotionValidator):
    """OMPL motion validator that checks a whole edge as :meth:`CollisionChecker.motion_valid`
    does (the same configurations in the same order, the same counters), looking at the solve's
    deadline every :data:`_EDGE_CHUNK` configurations: past it, the edge is refused."""

    def __init__(
        self, space_information: ob.SpaceInformation, checker: CollisionChecker, past: _Deadline
    ):
        super().__init__(space_information)
        self._checker = checker
        self._nq = checker.nq
        self._past = past

    def checkMotion(self, first: ob.State, second: ob.State) -> bool:  # noqa: N802 (OMPL API)
        if self._past():
            return False
        checker = self._checker
        q0 = np.array(first[0 : self._nq])
        q1 = np.array(second[0 : self._nq])
        checker.motion_checks += 1
        if not (checker.within_limits(q0) and checker.within_limits(q1)):
            return False
        configurations = checker.edge_configurations(q0, q1)
        ordered = configurations[edge_check_order(len(configurations))]
        for begin in range(0, len(ordered), _EDGE_CHUNK):
            if begin and self._past():
                return False
            if checker.collisions(ordered[begin : begin + _EDGE_CHUNK], stop_at_first=True).any():
                return False
        return True


@dataclass(frozen=True, eq=False)
class JointPath:
    """The result of :func:`plan_joint_path`.

    Attributes
    ----------
    path : np.ndarray, shape (K, nq)
        Waypoints from the start to the goal as the planner found them (not simplified),
        radians.
    statistics : PlannerStatistics
    """

    path: np.ndarray
    statistics: PlannerStatistics


def plan_joint_path(
    checker: CollisionChecker,
    start: np.ndarray,
    goal: np.ndarray,
    *,
    planner: str = "RRTConnect",
    timeout_s: float = 1.0,
    rng: int | np.random.Generator = 1,
    planner_range: float | None = None,
) -> JointPath:
    """Plan a collision-free piecewise-linear joint path from ``start`` to ``goal``.

    Parameters
    ----------
    checker : CollisionChecker
        Validity of configurations and edges (its limits bound the state space).
    start, goal : np.ndarray, shape (nq,)
        Valid configurations, radians (callers check validity to name the failure).
    planner : str
        One of :data:`PLANNER_NAMES`.
    timeout_s : float
        Planning time limit, seconds, in (0, inf]; ``inf`` plans until a solution is found.
    rng : int or numpy.random.Generator
        Seed of OMPL's random number generators (1 .. 2**32 - 1), or a generator that draws
        it (:func:`ompl_seed`).
    planner_range : float, optional
        Longest tree extension, radians, in [:data:`MIN_PLANNER_RANGE`,
        :data:`MAX_PLANNER_RANGE`] (planners with a range only); OMPL's default otherwise.

    Returns
    -------
    JointPath

    Raises
    ------
    UnknownPlanner
        If ``planner`` is not offered.
    PlannerTimeout
        If no exact solution was found within ``timeout_s``, or one came only after
        ``timeout_s + LATE_SLACK_S`` (see the module's docstring).
    robots.checks.ArgumentValueError, robots.checks.ArgumentTypeError
        ``timeout_s`` not in (0, inf], ``planner_range`` not in
        [:data:`MIN_PLANNER_RANGE`, :data:`MAX_PLANNER_RANGE`] or given to a planner without
        a range, ``start`` / ``goal`` not finite ``(nq,)`` vectors, a seed out of range.
    """
    check_planner_name(planner)
    timeout_s = check_timeout(timeout_s)
    planner_range = check_planner_range(planner_range, planner)
    nq = checker.nq
    start = check_vector(start, "start", length=nq)
    goal = check_vector(goal, "goal", length=nq)
    seed_ompl(ompl_seed(rng))
    space = ob.RealVectorStateSpace(nq)
    bounds = ob.RealVectorBounds(nq)
    for i in range(nq):
        bounds.setLow(i, float(checker.lower[i]))
        bounds.setHigh(i, float(checker.upper[i]))
    space.setBounds(bounds)
    space_information = ob.SpaceInformation(space)
    past = _Deadline(timeout_s)

    def state_valid(state: ob.State) -> bool:
        return not checker.in_collision(np.array(state[0:nq]))

    space_information.setStateValidityChecker(state_valid)
    space_information.setMotionValidator(_EdgeValidator(space_information, checker, past))
    space_information.setup()
    setup = og.SimpleSetup(space_information)
    start_state = space_information.allocState()
    goal_state = space_information.allocState()
    for i in range(nq):
        start_state[i] = float(start[i])
        goal_state[i] = float(goal[i])
    setup.setStartAndGoalStates(start_state, goal_state)
    objective = ob.PathLengthOptimizationObjective(space_information)
    objective.setCostThreshold(ob.Cost(float("inf")))
    setup.setOptimizationObjective(objective)
    ompl_planner = _PLANNER_CLASSES[planner](space_information)
    if planner_range is not None:
        ompl_planner.setRange(planner_range)
    setup.setPlanner(ompl_planner)
    before = (checker.state_checks, checker.motion_checks, checker.states_in_edges)
    solved = ob.exactSolnPlannerTerminationCondition(setup.getProblemDefinition())
    # OMPL's own clock, not a Python callable: PRM reads the condition on a second thread,
    # which would wait forever for the interpreter lock the solving thread holds. OMPL's timed
    # condition turns an infinite duration into a deadline in the past, hence ``solved`` alone.
    termination = (
        solved
        if timeout_s > _OMPL_LONGEST_S
        else ob.plannerOrTerminationCondition(
            ob.timedPlannerTerminationCondition(timeout_s), solved
        )
    )
    with timed() as clock:
        past.end = time.perf_counter() + timeout_s  # the setup above is not the planner's time
        status = setup.solve(termination)
    statistics = PlannerStatistics(
        planner=planner,
        status=status.asString(),
        plan_time_s=clock.seconds,
        state_checks=checker.state_checks - before[0],
        motion_checks=checker.motion_checks - before[1],
        states_in_edges=checker.states_in_edges - before[2],
    )
    if not setup.haveExactSolutionPath():
        raise PlannerTimeout(
            f"{planner} found no exact solution within {timeout_s} s "
            f"({statistics.status}; {statistics.state_checks} state checks, "
            f"{statistics.motion_checks} edge checks)",
            statistics,
        )
    if clock.seconds > timeout_s + LATE_SLACK_S:
        raise PlannerTimeout(
            f"{planner} found a solution only after {clock.seconds:.3f} s, past timeout_s = "
            f"{timeout_s} s (+ {LATE_SLACK_S} s): refused as late",
            statistics,
        )
    states = setup.getSolutionPath().getStates()
    path = np.array([state[0:nq] for state in states], dtype=np.float64)
    # OMPL may stop within the goal threshold; end exactly at the requested goal.
    path[0] = start
    path[-1] = goal
    return JointPath(path, statistics)
