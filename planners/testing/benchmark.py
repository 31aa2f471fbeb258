"""Run planners over suite problems: one row per (planner, problem, run), and a summary."""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from planners.motion.errors import MotionPlanningError
from planners.motion.planner import MotionPlanner
from planners.problems.problem import MotionProblem
from planners.testing.checks import assert_collision_free
from robots.baxter import BaxterModel
from robots.checks import ArgumentValueError, check_integer

#: Columns of :func:`run_benchmark` rows, in CSV order.
COLUMNS = (
    "planner",
    "problem",
    "run",
    "success",
    "plan_time_s",
    "simplify_time_s",
    "parameterise_time_s",
    "total_time_s",
    "path_length",
    "collision_free",
    "error",
)


def run_benchmark(
    planners: Sequence[str],
    problems: Sequence[MotionProblem],
    *,
    runs: int = 1,
    timeout_s: float = 1.0,
    seed: int = 1,
) -> list[dict]:
    """Plan every problem ``runs`` times with every planner.

    Each run uses seed ``seed + run``. A solved run's trajectory is checked collision-free
    again (densely, independent of the planner's own checks) for the ``collision_free`` column.

    Returns
    -------
    list of dict
        Rows with the keys of :data:`COLUMNS`; times in seconds, lengths in radians; failed runs
        have ``success=False``, NaN times and the failure's class name in ``error``.
    """
    runs = check_integer(runs, "runs", minimum=1, maximum=1000)
    rows = []
    for problem in problems:
        robot = problem.build_robot()
        for name in planners:
            rows.extend(_plan_runs(robot, name, problem, runs=runs, timeout_s=timeout_s, seed=seed))
    return rows


def benchmark_trial(config: dict, seed: int) -> dict:
    """One (planner, problem) pair of the benchmark as a trial: ``config["runs"]`` runs.

    Parameters
    ----------
    config : dict
        ``planner`` (OMPL name), ``problem`` (:meth:`MotionProblem.to_dict`), ``runs`` and
        ``timeout_s`` (seconds per run).
    seed : int
        Seed of the first run; run ``r`` uses ``seed + r``, as :func:`run_benchmark`.

    Returns
    -------
    dict
        ``{"rows": [...]}``: the :func:`run_benchmark` rows of these runs.
    """
    problem = MotionProblem.from_dict(config["problem"])
    runs = int(config["runs"])
    runs = check_integer(runs, "runs", minimum=1, maximum=1000)
    rows = _plan_runs(
        problem.build_robot(), config["planner"], problem,
        runs=runs, timeout_s=float(config["timeout_s"]), seed=seed,
    )  # fmt: skip
    return {"rows": rows}


def _plan_runs(
    robot: BaxterModel,
    name: str,
    problem: MotionProblem,
    *,
    runs: int,
    timeout_s: float,
    seed: int,
) -> list[dict]:
    """Rows of ``runs`` plans of ``problem`` by planner ``name`` (seeds ``seed + run``)."""
    planner = MotionPlanner(robot, planner=name)
    rows = []
    for run in range(runs):
        row = {"planner": name, "problem": problem.name, "run": run}
        try:
            plan = planner.plan(problem.start, problem.goal, timeout_s=timeout_s, rng=seed + run)
        except MotionPlanningError as error:
            nan = float("nan")
            row.update(
                success=False,
                plan_time_s=nan,
                simplify_time_s=nan,
                parameterise_time_s=nan,
                total_time_s=nan,
                path_length=nan,
                collision_free=False,
                error=type(error).__name__,
            )
            rows.append(row)
            continue
        try:
            assert_collision_free(plan.trajectory, robot)
            collision_free = True
        except AssertionError:
            collision_free = False
        row.update(
            success=True,
            plan_time_s=plan.plan_time_s,
            simplify_time_s=plan.simplify_time_s,
            parameterise_time_s=plan.parameterise_time_s,
            total_time_s=plan.total_time_s,
            path_length=plan.path_length,
            collision_free=collision_free,
            error="",
        )
        rows.append(row)
    return rows


def summarise(rows: Iterable[dict]) -> list[dict]:
    """Per planner: runs, success rate, median / p90 planning, simplification and total times.

    Times are over successful runs, seconds; path length is the median, radians.
    """
    by_planner: dict[str, list[dict]] = {}
    for row in rows:
        by_planner.setdefault(row["planner"], []).append(row)
    summary = []
    for name, group in by_planner.items():
        solved = [r for r in group if r["success"]]

        def stat(key: str, q: float, solved=solved) -> float:
            return float(np.percentile([r[key] for r in solved], q)) if solved else float("nan")

        summary.append(
            {
                "planner": name,
                "runs": len(group),
                "success_rate": len(solved) / len(group),
                "collision_free_rate": sum(r["collision_free"] for r in group) / len(group),
                "plan_median_s": stat("plan_time_s", 50),
                "plan_p90_s": stat("plan_time_s", 90),
                "simplify_median_s": stat("simplify_time_s", 50),
                "total_median_s": stat("total_time_s", 50),
                "total_p90_s": stat("total_time_s", 90),
                "path_length_median": stat("path_length", 50),
            }
        )
    return summary


def format_summary(summary: Sequence[dict]) -> str:
    """A fixed-width table of :func:`summarise` rows (times in milliseconds)."""
    lines = [
        f"{'planner':16s} {'runs':>5s} {'success':>8s} {'plan med':>9s} {'plan p90':>9s} "
        f"{'simp med':>9s} {'total med':>10s} {'total p90':>10s} {'length':>7s}"
    ]
    for s in summary:
        lines.append(
            f"{s['planner']:16s} {s['runs']:5d} {s['success_rate']:8.1%} "
            f"{s['plan_median_s'] * 1e3:7.2f}ms {s['plan_p90_s'] * 1e3:7.2f}ms "
            f"{s['simplify_median_s'] * 1e3:7.2f}ms {s['total_median_s'] * 1e3:8.2f}ms "
            f"{s['total_p90_s'] * 1e3:8.2f}ms {s['path_length_median']:7.2f}"
        )
    return "\n".join(lines)


def write_csv(rows: Sequence[dict], path: str | Path) -> Path:
    """Write rows (keys of :data:`COLUMNS`) as CSV; returns the path."""
    path = Path(path)
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    return path


#: Per-run properties of :func:`write_ompl_log`: OMPL's name and type, and the row's key.
OMPL_PROPERTIES = (
    ("time REAL", "plan_time_s"),
    ("solved BOOLEAN", "success"),
    ("solution length REAL", "path_length"),
    ("correct solution BOOLEAN", "collision_free"),
    ("simplification time REAL", "simplify_time_s"),
    ("time parameterisation time REAL", "parameterise_time_s"),
    ("total time REAL", "total_time_s"),
)


def _ompl_value(value: object) -> str:
    if isinstance(value, bool | np.bool_):
        return "1" if value else "0"
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "nan"
    return repr(float(value))


def write_ompl_log(
    rows: Sequence[dict],
    path: str | Path,
    *,
    problem: str,
    timeout_s: float,
    seed: int,
    total_time_s: float,
    host: str = "localhost",
    started: str = "",
) -> Path:
    """Write one problem's :func:`run_benchmark` rows in OMPL's benchmark log format.

    ``ompl_benchmark_statistics.py`` (and so Planner Arena) reads it: one experiment named
    after the problem, a planner block per planner, and per run the plan time, solved,
    solution length (after shortcutting, radians), correct solution (collision-free when
    checked again densely), and as extra properties the simplification, time
    parameterisation and total times (seconds).

    Parameters
    ----------
    rows : sequence of dict
        Rows of one problem (every row's ``problem`` equals ``problem``).
    path : path
    problem : str
    timeout_s : float
        Planning time limit per run, seconds.
    seed : int
        Seed of the first run.
    total_time_s : float
        Time spent collecting these rows, seconds.
    host : str
    started : str
        When the runs started (ISO 8601).

    Returns
    -------
    Path
    """
    if not rows:
        raise ArgumentValueError(f"no rows for problem {problem!r}")
    others = sorted({row["problem"] for row in rows} - {problem})
    if others:
        raise ArgumentValueError(f"rows of other problems than {problem!r}: {others}")
    from importlib import metadata

    planners: dict[str, list[dict]] = {}
    for row in rows:
        planners.setdefault(row["planner"], []).append(row)
    runs = {len(group) for group in planners.values()}
    lines = [
        f"OMPL version {metadata.version('ompl')}",
        f"Experiment {problem.replace(' ', '_')}",
        f"Running on {host}",
        f"Starting at {started}",
        "<<<|",
        f"graphcloth motion benchmark, problem {problem} (Baxter, Pinocchio + coal collisions)",
        "|>>>",
        f"{seed} is the random seed",
        f"{float(timeout_s)} seconds per run",
        "0 MB per run",
        *([f"{runs.pop()} runs per planner"] if len(runs) == 1 else []),
        f"{float(total_time_s)} seconds spent to collect the data",
        "0 enum types",
        f"{len(planners)} planners",
    ]
    for name, group in planners.items():
        lines += [name, "0 common properties", f"{len(OMPL_PROPERTIES)} properties for each run"]
        lines += [ompl_name for ompl_name, _ in OMPL_PROPERTIES]
        lines.append(f"{len(group)} runs")
        for row in group:
            lines.append("".join(f"{_ompl_value(row[key])}; " for _, key in OMPL_PROPERTIES))
        lines.append(".")
    path = Path(path)
    path.write_text("\n".join(lines) + "\n")
    return path
