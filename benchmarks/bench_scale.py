"""Trials per minute on Ray against the number of workers, and Ray's overhead for one worker.

The trials are the motion benchmark's (``graphcloth.motion_trials``: one stored Baxter
problem planned ``--runs`` times by RRT-Connect per trial): real, CPU-bound and seeded. The
same trials run, through the same :class:`graphcloth.trials.TrialRunner` writing the same
JSON records, (a) in this process, (b) on a local Ray with 1 worker, (c) with 2 workers;
each round runs all three, ``--rounds`` rounds, and the medians are compared. Ray's start-up
(``ray.init``) is timed apart, and the workers are warmed up (started, imports done) by an
untimed pass over a few trials first: both are paid once per experiment, not per trial. The
machine's load average is printed before and after, since other processes share its cores.

Goals (issue 17): 2 workers >= 1.7x the trials per minute of 1 worker, on 2 cores; Ray with
1 worker within 10% of the serial run.

Usage: ``python benchmarks/bench_scale.py [--rounds 2] [--runs 3]``.
"""

from __future__ import annotations

import argparse
import os

# Ray runs a 1-CPU task with OMP_NUM_THREADS=1; the serial run gets the same, before numpy and
# OMPL load, or the comparison would time thread contention on a busy machine instead of Ray.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from graphcloth.motion_trials import motion_rows, motion_trials  # noqa: E402
from graphcloth.trials import LOCAL_RAY, TrialRunner, init_local_ray  # noqa: E402
from planners.problems.library import load_problem_set  # noqa: E402
from planners.testing.benchmark import benchmark_trial  # noqa: E402

SEEDED = ("planner", "problem", "run", "success", "path_length")


def _timed_run(runner: TrialRunner, trials, out: Path):
    start = time.perf_counter()
    run = runner.run(benchmark_trial, trials, out)
    return run, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2, help="rounds of serial, 1, 2 workers")
    parser.add_argument("--runs", type=int, default=3, help="plans per trial")
    # Far above any plan's time (ms to 0.5 s): a plan cut short by a busy core would differ.
    parser.add_argument("--timeout", type=float, default=10.0, help="planning limit per plan, s")
    args = parser.parse_args()
    import ray

    trials = motion_trials(
        ["RRTConnect"], load_problem_set("all"), runs=args.runs, timeout_s=args.timeout, seed=1
    )
    print(f"{len(trials)} trials (stored problems x RRT-Connect, {args.runs} plans each)")
    print(f"cores: {os.cpu_count()}, load average before: {os.getloadavg()}")
    seconds: dict[str, list[float]] = {"serial": [], "ray x1": [], "ray x2": []}
    startup: list[float] = []
    reference = None
    with tempfile.TemporaryDirectory() as folder:
        for round_ in range(args.rounds):
            run, wall = _timed_run(TrialRunner(progress=False), trials, Path(folder) / f"s{round_}")
            seconds["serial"].append(wall)
            reference = [{k: r[k] for k in SEEDED} for r in motion_rows(run)]
            for workers in (1, 2):
                start = time.perf_counter()
                init_local_ray(workers=workers)
                startup.append(time.perf_counter() - start)
                runner = TrialRunner(ray=LOCAL_RAY, progress=False)
                # Warm-up, untimed: each worker process starts and imports graphcloth, OMPL
                # and Pinocchio once per experiment, a cost apart from the trials' rate.
                runner.run(benchmark_trial, trials[: 2 * workers], None)
                run, wall = _timed_run(runner, trials, Path(folder) / f"r{workers}-{round_}")
                ray.shutdown()
                seconds[f"ray x{workers}"].append(wall)
                rows = [{k: r[k] for k in SEEDED} for r in motion_rows(run)]
                differ = [(a, b) for a, b in zip(rows, reference, strict=True) if a != b]
                if differ or run.failed:
                    raise SystemExit(
                        f"ray x{workers}: results differ from the serial run: {differ}"
                    )
    print(f"load average after: {os.getloadavg()}")
    median = {name: statistics.median(values) for name, values in seconds.items()}
    print(f"{'runner':10s} {'median s':>9s} {'trials/min':>11s}   rounds (s)")
    for name, value in median.items():
        rounds = " ".join(f"{v:.1f}" for v in seconds[name])
        print(f"{name:10s} {value:9.1f} {60 * len(trials) / value:11.1f}   {rounds}")
    print(
        f"ray start-up (ray.init), median: {statistics.median(startup):.1f} s, apart from the above"
    )
    speedup = median["ray x1"] / median["ray x2"]
    overhead = median["ray x1"] / median["serial"] - 1
    print(f"2 workers / 1 worker: {speedup:.2f}x (goal >= 1.7x)")
    print(f"Ray 1 worker vs serial: {overhead:+.1%} (goal <= +10%)")
    print("results at the same seeds: identical to the serial run in every round")


if __name__ == "__main__":
    main()
