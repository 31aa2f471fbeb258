"""``graphcloth experiment fold`` and ``graphcloth experiment flatten``: the study's simulated
folding and flattening tables (:mod:`graphcloth.pipeline.experiments`) from the command line,
written as CSV, markdown and JSON with their provenance."""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

from graphcloth.learn.reports import markdown_table, write_csv
from graphcloth.pipeline.config import FoldConfig
from graphcloth.pipeline.experiments import (
    FLATTEN_COLUMNS,
    FOLD_COLUMNS,
    FULL_TRIALS,
    QUICK_TRIALS,
    STUDY_CATEGORIES,
    ExperimentTable,
    SimulationTrials,
    flatten_experiment,
    fold_experiment,
)
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.pipeline.provenance import provenance

__all__ = ["register_experiments", "write_provenance", "write_table"]


def write_table(
    rows: list[dict[str, object]], columns: Sequence[str], out: Path, stem: str, title: str
) -> str:
    """Write ``stem.csv`` and ``stem.md`` under ``out``; returns the markdown."""
    out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out / f"{stem}.csv")
    text = f"# {title}\n\n" + markdown_table(rows, columns)
    (out / f"{stem}.md").write_text(text)
    return text


def write_provenance(rows: list[dict[str, object]], out: Path, stem: str, **record) -> Path:
    """Write ``stem.json``: the table's rows and how they were made (:func:`provenance`)."""
    path = out / f"{stem}.json"
    path.write_text(json.dumps({"rows": rows, "provenance": provenance(**record)}, indent=1))
    return path


def register_experiments(experiment_subparsers: argparse._SubParsersAction) -> None:
    """Add ``fold`` and ``flatten`` to the ``graphcloth experiment`` sub-commands."""
    from graphcloth.cli.sim import add_config_option
    from graphcloth.cli.trials import add_trial_options

    for name, help_text in (
        ("fold", "simulated folding table: correctly placed nodes per garment"),
        ("flatten", "simulated flattening table: score mean +- sd and max per garment"),
    ):
        parser = experiment_subparsers.add_parser(name, help=help_text)
        parser.add_argument("--out", type=Path, required=True, help="output folder")
        parser.add_argument("--seed", type=int, default=0, help="first trial's garment seed")
        parser.add_argument("--quick", action="store_true", help="minutes on 2 CPU cores")
        parser.add_argument(
            "--garments", nargs="+", default=list(STUDY_CATEGORIES), help="categories"
        )
        parser.add_argument("--trials", type=int, help="trials per garment (overrides the size)")
        add_config_option(parser)
        add_trial_options(parser)
        parser.add_argument(
            "--scene", type=Path, default=None,
            help="TOML or JSON file of SceneConfig fields to change (e.g. far_edge_x)",
        )  # fmt: skip
        if name == "flatten":
            parser.add_argument("--steps", type=int, help="most steps per trial (overrides)")
        else:
            parser.add_argument(
                "--state", default="flat", help="how garments start: flat, displaced or crumpled"
            )
        parser.set_defaults(func=_run_fold if name == "fold" else _run_flatten)


def _size(args: argparse.Namespace) -> SimulationTrials:
    """The quick or full size, with the trials and steps the command line overrides."""
    from graphcloth.cli import UsageError

    size = QUICK_TRIALS if args.quick else FULL_TRIALS
    trials = size.trials if args.trials is None else args.trials
    steps = size.flatten_steps if getattr(args, "steps", None) is None else args.steps
    if trials < 1 or steps < 1:
        raise UsageError(f"--trials and --steps must be >= 1, got {trials} and {steps}")
    return SimulationTrials(trials=trials, flatten_steps=steps)


def _config(kind: type, args: argparse.Namespace):
    from graphcloth.pipeline.config import load_config

    return kind() if args.config is None else load_config(args.config, kind)


def _title(task: str, args: argparse.Namespace, size: SimulationTrials, table: ExperimentTable):
    label = "quick" if args.quick else "full"
    failed = len(table.run.failed)
    note = f", {failed} failed (see trials/)" if failed else ""
    return f"Simulated {task} ({label}, {size.trials} trials, seed {args.seed}{note})"


def _run_fold(args: argparse.Namespace) -> int:
    from graphcloth.cli.trials import trial_runner
    from graphcloth.pipeline.config import read_config_file
    from graphcloth.pipeline.scene import fold_scene_fields

    size = _size(args)
    config = _config(FoldConfig, args)
    scene = {} if args.scene is None else read_config_file(args.scene)
    table = fold_experiment(
        args.garments, size, config=config, rng=args.seed, out=args.out,
        runner=trial_runner(args), state=args.state, scene=scene,
    )  # fmt: skip
    title = _title("folding", args, size, table)
    print(write_table(table.rows, FOLD_COLUMNS, args.out, "fold", title), end="")
    write_provenance(
        table.rows, args.out, "fold", config=config, seeds={"first_garment": args.seed},
        scene={
            "garments": args.garments, "trials": size.trials, "state": args.state, **scene,
            "laid": {garment: fold_scene_fields(garment, scene) for garment in args.garments},
        },
    )  # fmt: skip
    return 0


def _run_flatten(args: argparse.Namespace) -> int:
    from graphcloth.cli.trials import trial_runner
    from graphcloth.pipeline.config import read_config_file

    size = _size(args)
    config = replace(_config(FlattenConfig, args), max_steps=size.flatten_steps)
    scene = {} if args.scene is None else read_config_file(args.scene)
    table = flatten_experiment(
        args.garments, size, config=config, rng=args.seed, out=args.out,
        runner=trial_runner(args), scene=scene,
    )  # fmt: skip
    title = _title("flattening", args, size, table)
    print(write_table(table.rows, FLATTEN_COLUMNS, args.out, "flatten", title), end="")
    write_provenance(
        table.rows, args.out, "flatten", config=config, seeds={"first_garment": args.seed},
        scene={"garments": args.garments, "trials": size.trials, "state": "displaced", **scene},
    )  # fmt: skip
    return 0
