"""``graphcloth bench motion``: the Baxter motion-planning suite as a benchmark."""

from __future__ import annotations

import argparse
from datetime import UTC, datetime
from pathlib import Path

from graphcloth.cli.trials import add_trial_options


def _bench_motion(args: argparse.Namespace) -> int:
    # Imported here: OMPL and Pinocchio are heavy and only this command needs them.
    from graphcloth.cli.trials import trial_runner
    from graphcloth.motion_trials import motion_rows, motion_trials
    from planners.motion.ompl_planning import check_planner_name
    from planners.problems.generate import random_problems
    from planners.problems.library import load_problem_set
    from planners.testing.benchmark import benchmark_trial, format_summary, summarise, write_csv

    planners = [check_planner_name(name) for name in args.planner]
    if args.problems == "random":
        problems = random_problems(args.random_count, rng=args.seed)
    else:
        problems = load_problem_set(args.problems)
    trials = motion_trials(
        planners, problems, runs=args.runs, timeout_s=args.timeout, seed=args.seed
    )
    started = datetime.now(UTC).isoformat(timespec="seconds")
    run = trial_runner(args).run(benchmark_trial, trials, args.records)
    rows = motion_rows(run)
    print(f"{len(problems)} problems ({args.problems}), {args.runs} run(s) each")
    for record in run.failed:
        print(f"failed: {record.key}: {record.failure}")
    print(format_summary(summarise(rows)))
    if args.out is not None:
        print(f"wrote {write_csv(rows, args.out)}")
    if args.ompl_log is not None:
        _write_ompl_logs(rows, run, args, started=started)
    return 0


def _write_ompl_logs(rows: list[dict], run, args: argparse.Namespace, *, started: str) -> None:
    import platform

    from planners.testing.benchmark import write_ompl_log

    args.ompl_log.mkdir(parents=True, exist_ok=True)
    seconds = {}
    for record in run.finished:
        name = record.config["problem"]["name"]
        seconds[name] = seconds.get(name, 0.0) + record.wall_time_s
    for problem, total in seconds.items():
        path = args.ompl_log / f"{problem.replace('/', '.')}.log"
        write_ompl_log(
            [row for row in rows if row["problem"] == problem], path, problem=problem,
            timeout_s=args.timeout, seed=args.seed, total_time_s=total, host=platform.node(),
            started=started,
        )  # fmt: skip
    print(f"wrote {len(seconds)} OMPL benchmark logs under {args.ompl_log}")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bench`` (with its ``motion`` sub-command) to the CLI's sub-commands."""
    bench = subparsers.add_parser("bench", help="benchmarks")
    commands = bench.add_subparsers(dest="bench_command", required=True)
    motion = commands.add_parser(
        "motion",
        help="plan the Baxter problem suite: success rate, planning / simplification times",
    )
    motion.add_argument(
        "--planner",
        action="append",
        default=None,
        help="OMPL planner name (repeat for several; default RRTConnect)",
    )
    motion.add_argument(
        "--problems",
        default="all",
        help="problem set: a stored set name, 'all', or 'random' (seeded generator)",
    )
    motion.add_argument("--random-count", type=int, default=20, help="problems for 'random'")
    motion.add_argument("--runs", type=int, default=1, help="runs per (planner, problem)")
    motion.add_argument("--timeout", type=float, default=1.0, help="planning time limit, s")
    motion.add_argument("--seed", type=int, default=1, help="seed of the first run")
    motion.add_argument("--out", default=None, help="CSV file: one row per planner/problem/run")
    motion.add_argument(
        "--records", type=Path, default=None,
        help="folder of one JSON record per (planner, problem): a rerun resumes from it",
    )  # fmt: skip
    motion.add_argument(
        "--ompl-log", type=Path, default=None,
        help="folder of OMPL benchmark logs, one per problem (ompl_benchmark_statistics.py)",
    )  # fmt: skip
    add_trial_options(motion)
    motion.set_defaults(func=_run_with_default_planner)


def _run_with_default_planner(args: argparse.Namespace) -> int:
    if args.planner is None:
        args.planner = ["RRTConnect"]
    return _bench_motion(args)
