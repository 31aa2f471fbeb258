"""The motion-planning benchmark as trials: one (planner, problem) pair per trial.

``graphcloth bench motion`` runs these through a :class:`graphcloth.trials.TrialRunner`
(serially or on Ray, resumable); each trial is
:func:`planners.testing.benchmark.benchmark_trial`.
"""

from __future__ import annotations

from collections.abc import Sequence

from graphcloth.trials import Trial, TrialRun
from robots.checks import check_integer, check_number

__all__ = ["motion_rows", "motion_trials"]

#: Most runs per (planner, problem) of one benchmark.
MAX_RUNS = 1000


def _key(planner: str, problem: str) -> str:
    return f"{planner}-{problem.replace('/', '.')}"


def motion_trials(
    planners: Sequence[str],
    problems: Sequence,
    *,
    runs: int = 1,
    timeout_s: float = 1.0,
    seed: int = 1,
) -> list[Trial]:
    """One trial per (problem, planner), each planning its problem ``runs`` times.

    Parameters
    ----------
    planners : sequence of str
        OMPL planner names.
    problems : sequence of MotionProblem
    runs : int
        Runs per trial; run ``r`` is seeded ``seed + r`` (as ``run_benchmark``).
    timeout_s : float
        Planning time limit per run, seconds.
    seed : int
        Seed of every trial's first run.

    Returns
    -------
    list of Trial
        Keys ``"<planner>-<problem>"`` (``/`` in a problem name read as ``.``).
    """
    runs = check_integer(runs, "runs", minimum=1, maximum=MAX_RUNS)
    timeout_s = check_number(timeout_s, "timeout_s", minimum=0.0, low_open=True, allow_inf=True)
    return [
        Trial(
            key=_key(planner, problem.name),
            seed=seed,
            config={
                "planner": planner,
                "problem": problem.to_dict(),
                "runs": runs,
                "timeout_s": float(timeout_s),
            },
        )
        for problem in problems
        for planner in planners
    ]


def motion_rows(run: TrialRun) -> list[dict]:
    """The benchmark's rows (``planners.testing.benchmark.COLUMNS``) of the finished trials,
    in the trials' order; failed trials have no rows (``run.failed`` lists them)."""
    return [row for record in run.finished for row in record.outcome["rows"]]
