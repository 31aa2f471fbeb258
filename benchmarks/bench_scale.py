"""Trials per minute on Ray against the number of workers, and Ray's overhead for one worker.

The trials are the motion benchmark's (``graphcloth.motion_trials``: one stored Baxter
problem planned ``--runs`` times by RRT-Connect per trial): real, CPU-bound and seeded, and
long enough (400 plans of a few ms: 1 to 8 s per trial) that Ray's cost per task (a few ms)
is small beside them. The same trials run through the same :class:`graphcloth.trials.TrialRunner`
writing the same JSON records: (a) in this process, (b) on a local Ray with 1 CPU (one task at
a time), (c) with 2 CPUs; each round runs all three, ``--rounds`` rounds, medians compared.

Serial and Ray do the same work: every trial runs with one BLAS / OpenMP / torch thread (the
trial function pins them, in this process as in Ray's workers), and each trial's CPU time is
measured inside it beside its wall time, so that a difference in wall time can be told apart
from a difference in work. Paid once per experiment and reported apart: Ray's start-up
(``ray.init``) and the workers' warm-up (an untimed pass that starts them and imports
graphcloth, OMPL and Pinocchio). Ray's cost per task is measured apart too, on empty trials.
The machine's load average is printed before and after: other processes share its cores.

Goals (issue 17): 2 workers >= 1.7x the trials per minute of 1 worker, on 2 cores; Ray with
1 worker within 10% of the serial run's wall time.

Usage: ``python benchmarks/bench_scale.py [--quick] [--rounds 2] [--runs 400]`` (31 trials,
about 4 minutes a round on 2 idle cores; ``--quick``: 16 problems, 120 plans per trial, one
round, about a minute).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from graphcloth.motion_trials import motion_rows, motion_trials
from graphcloth.trials import LOCAL_RAY, Trial, TrialRun, TrialRunner, init_local_ray
from planners.problems.library import load_problem_set
from planners.testing.benchmark import benchmark_trial

SEEDED = ("planner", "problem", "run", "success", "path_length")
SPEEDUP_GOAL = 1.7
OVERHEAD_GOAL = 0.10
#: Empty trials timed for Ray's cost per task.
EMPTY_TRIALS = 200


def pinned_trial(config: dict, seed: int) -> dict:
    """``benchmark_trial`` on one thread, with its own CPU and wall time (s) in the outcome."""
    from threadpoolctl import threadpool_limits

    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)
    with threadpool_limits(limits=1):
        wall, cpu = time.perf_counter(), time.process_time()
        outcome = benchmark_trial(config, seed)
        outcome["trial_cpu_s"] = time.process_time() - cpu
        outcome["trial_wall_s"] = time.perf_counter() - wall
    return outcome


def empty_trial(config: dict, seed: int) -> dict:
    """A trial that does nothing: what is left of its time is the runner's and Ray's."""
    return {"seed": seed}


def _timed(runner: TrialRunner, function, trials, out: Path | None) -> tuple[TrialRun, float]:
    start = time.perf_counter()
    run = runner.run(function, trials, out)
    return run, time.perf_counter() - start


def _seeded_rows(run: TrialRun) -> list[dict]:
    return [{key: row[key] for key in SEEDED} for row in motion_rows(run)]


def _per_trial(run: TrialRun, name: str) -> float:
    return statistics.mean(record.outcome[name] for record in run.finished)


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "short"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="16 problems, 120 plans, 1 round")
    parser.add_argument("--rounds", type=int, default=None, help="rounds (default 2; quick 1)")
    parser.add_argument("--runs", type=int, default=None, help="plans per trial (400; quick 120)")
    # Far above any plan's time (ms to 0.5 s): a plan cut short by a busy core would differ.
    parser.add_argument("--timeout", type=float, default=10.0, help="planning limit per plan, s")
    args = parser.parse_args(argv)
    rounds = args.rounds or (1 if args.quick else 2)
    runs = args.runs or (120 if args.quick else 400)
    import ray

    # The trial functions of this script travel to Ray's workers by value (no package).
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    problems = load_problem_set("all")
    if args.quick:
        problems = problems[::2]
    trials = motion_trials(["RRTConnect"], problems, runs=runs, timeout_s=args.timeout, seed=1)
    # Warm-up: one plan per trial, enough to start the workers and import what they need.
    warm = motion_trials(["RRTConnect"], problems[:4], runs=1, timeout_s=args.timeout, seed=1)
    empty = [Trial(key=f"empty{i}", seed=i) for i in range(EMPTY_TRIALS)]
    print(f"{len(trials)} trials (stored problems x RRT-Connect, {runs} plans each)")
    print(f"cores: {os.cpu_count()}, load average before: {os.getloadavg()}")
    names = ("serial", "ray x1", "ray x2")
    wall: dict[str, list[float]] = {name: [] for name in names}
    cpu: dict[str, list[float]] = {name: [] for name in names}
    trial_wall: dict[str, list[float]] = {name: [] for name in names}
    startup: list[float] = []
    warmup: list[float] = []
    empty_wall: dict[str, list[float]] = {"serial": [], "ray x1": []}
    with tempfile.TemporaryDirectory() as folder:
        for round_ in range(rounds):
            serial = TrialRunner(progress=False)
            run, seconds = _timed(serial, pinned_trial, trials, Path(folder) / f"s{round_}")
            if run.failed:
                raise SystemExit(f"serial: {run.failed[0].key} failed: {run.failed[0].failure}")
            reference = _seeded_rows(run)
            wall["serial"].append(seconds)
            cpu["serial"].append(_per_trial(run, "trial_cpu_s"))
            trial_wall["serial"].append(_per_trial(run, "trial_wall_s"))
            empty_wall["serial"].append(_timed(serial, empty_trial, empty, None)[1])
            for workers in (1, 2):
                name = f"ray x{workers}"
                start = time.perf_counter()
                init_local_ray(workers=workers)
                startup.append(time.perf_counter() - start)
                runner = TrialRunner(ray=LOCAL_RAY, progress=False)
                warmup.append(_timed(runner, pinned_trial, warm, None)[1])
                records = Path(folder) / f"r{workers}-{round_}"
                run, seconds = _timed(runner, pinned_trial, trials, records)
                if workers == 1:
                    empty_wall[name].append(_timed(runner, empty_trial, empty, None)[1])
                ray.shutdown()
                differ = [(a, b) for a, b in zip(_seeded_rows(run), reference, strict=True)]
                differ = [pair for pair in differ if pair[0] != pair[1]]
                if differ or run.failed:
                    raise SystemExit(f"{name}: results differ from the serial run: {differ}")
                wall[name].append(seconds)
                cpu[name].append(_per_trial(run, "trial_cpu_s"))
                trial_wall[name].append(_per_trial(run, "trial_wall_s"))
    print(f"load average after: {os.getloadavg()}")
    median = {name: statistics.median(values) for name, values in wall.items()}
    print(
        f"{'runner':8s} {'wall s':>7s} {'trials/min':>10s} {'trial wall s':>12s} "
        f"{'trial CPU s':>11s}   rounds (s)"
    )
    for name in names:
        print(
            f"{name:8s} {median[name]:7.1f} {60 * len(trials) / median[name]:10.1f} "
            f"{statistics.median(trial_wall[name]):12.3f} {statistics.median(cpu[name]):11.3f}"
            f"   {' '.join(f'{v:.1f}' for v in wall[name])}"
        )
    per_task = (
        statistics.median(empty_wall["ray x1"]) - statistics.median(empty_wall["serial"])
    ) / EMPTY_TRIALS
    print(
        f"paid once per experiment: ray start-up (ray.init) {statistics.median(startup):.1f} s, "
        f"worker warm-up {statistics.median(warmup):.1f} s (median), not in the times above"
    )
    print(
        f"Ray's cost per task (1 worker, {EMPTY_TRIALS} empty trials, beside serial): "
        f"{1000 * per_task:.1f} ms; the trials above take "
        f"{statistics.median(trial_wall['serial']):.2f} s each"
    )
    speedup = median["ray x1"] / median["ray x2"]
    overhead = median["ray x1"] / median["serial"] - 1
    work = statistics.median(cpu["ray x1"]) / statistics.median(cpu["serial"]) - 1
    print(
        f"2 workers / 1 worker: {speedup:.2f}x (goal >= {SPEEDUP_GOAL}x): "
        f"{_verdict(speedup >= SPEEDUP_GOAL)}"
    )
    print(
        f"Ray 1 worker vs serial, wall: {overhead:+.1%} (goal <= +{OVERHEAD_GOAL:.0%}): "
        f"{_verdict(overhead <= OVERHEAD_GOAL)}; CPU time per trial: {work:+.1%}"
    )
    print("results at the same seeds: identical to the serial run in every round")


if __name__ == "__main__":
    main()
