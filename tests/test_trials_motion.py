"""The motion benchmark as trials, and its OMPL benchmark logs read by OMPL's own parser."""

import sqlite3

import pytest

from graphcloth.motion_trials import motion_rows, motion_trials
from graphcloth.trials import TrialRunner
from planners.problems.library import load_problem_set
from planners.testing.benchmark import benchmark_trial, run_benchmark, write_ompl_log


@pytest.fixture(scope="module")
def problems():
    return load_problem_set("narrow_passage")[:2]


def test_trials_give_the_rows_of_run_benchmark(problems):
    trials = motion_trials(["RRTConnect"], problems, runs=2, timeout_s=5.0, seed=3)
    assert [t.key for t in trials] == [
        "RRTConnect-narrow_passage.00",
        "RRTConnect-narrow_passage.01",
    ]
    rows = motion_rows(TrialRunner(progress=False).run(benchmark_trial, trials, None))
    reference = run_benchmark(["RRTConnect"], problems, runs=2, timeout_s=5.0, seed=3)
    seeded = ("planner", "problem", "run", "success", "path_length", "collision_free")
    assert [{k: r[k] for k in seeded} for r in rows] == [
        {k: r[k] for k in seeded} for r in reference
    ]


def test_ompl_reads_the_benchmark_log(problems, tmp_path):
    statistics = pytest.importorskip("ompl._benchmark_statistics")
    problem = problems[0]
    rows = run_benchmark(["RRTConnect", "RRT"], [problem], runs=2, timeout_s=0.5, seed=3)
    log = write_ompl_log(
        rows, tmp_path / "a.log", problem=problem.name, timeout_s=0.5, seed=3, total_time_s=1.0
    )
    statistics.readBenchmarkLog(str(tmp_path / "a.db"), [str(log)], False)
    with sqlite3.connect(tmp_path / "a.db") as db:
        planners = [name for (name,) in db.execute("SELECT name FROM plannerConfigs")]
        stored = db.execute(
            "SELECT solved, solution_length, simplification_time, time_parameterisation_time "
            "FROM runs ORDER BY id"
        ).fetchall()
    assert planners == ["RRTConnect", "RRT"]
    assert len(stored) == 4
    for row, (solved, length, simplify, parameterise) in zip(rows, stored, strict=True):
        assert bool(solved) == row["success"]
        if row["success"]:
            assert length == pytest.approx(row["path_length"])
            assert simplify == pytest.approx(row["simplify_time_s"])
            assert parameterise == pytest.approx(row["parameterise_time_s"])
        else:
            assert length is None


def test_a_log_of_mixed_problems_is_refused(problems):
    rows = run_benchmark(["RRTConnect"], problems, runs=1, timeout_s=5.0, seed=3)
    with pytest.raises(ValueError, match="other problems"):
        write_ompl_log(
            rows, "unused.log", problem=problems[0].name, timeout_s=5, seed=3, total_time_s=1
        )
