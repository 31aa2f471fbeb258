"""``graphcloth experiment representations|augmentations|fold|flatten``: the study's tables.

``representations`` and ``augmentations`` re-run the learning tables on the synthetic
Rep-fashion dataset (markdown + CSV, + a heatmap PNG for the grid); ``fold`` and ``flatten``
re-run the robot tables in simulation (:mod:`graphcloth.pipeline.experiments`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from graphcloth.cli.sim_experiments import register_experiments
from graphcloth.cli.train import add_threads_option, default_data_root, set_threads
from graphcloth.cli.trials import add_trial_options, trial_runner

TABLE_COLUMNS = (
    "representation",
    "method",
    "linear_top1",
    "linear_top5",
    "knn_top1",
    "knn_top5",
)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``experiment representations``, ``augmentations``, ``fold`` and ``flatten``."""
    experiment = subparsers.add_parser("experiment", help="re-run the study's experiments")
    commands = experiment.add_subparsers(dest="experiment_command", required=True, metavar="NAME")
    representations = commands.add_parser(
        "representations", help="5 representations: SimCLR on images, MVGRL on graphs"
    )
    _common(representations)
    representations.set_defaults(func=run_representations)
    augmentations = commands.add_parser(
        "augmentations", help="MVGRL structure x feature augmentation grid"
    )
    augmentations.add_argument("--graph", choices=("skeleton", "contour"), required=True)
    _common(augmentations)
    augmentations.set_defaults(func=run_augmentations)
    register_experiments(commands)
    from graphcloth.cli.segment import register_experiment

    register_experiment(commands)
    from graphcloth.cli.sort import register_experiment as register_sorting

    register_sorting(commands)
    from graphcloth.pipeline.store_cli import register_storage_experiment

    register_storage_experiment(commands)
    from graphcloth.pipeline.bin_experiment import register_bin_experiment

    register_bin_experiment(commands)


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--data", type=Path, default=None, help="dataset cache folder")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="minutes on 2 CPU cores")
    add_threads_option(parser)
    add_trial_options(parser)


def run_representations(args: argparse.Namespace) -> int:
    from graphcloth.learn.experiments import FULL, QUICK, representations_experiment
    from graphcloth.learn.reports import markdown_table, write_csv

    set_threads(args)
    size = QUICK if args.quick else FULL
    rows = representations_experiment(
        args.data or default_data_root(), size, rng=args.seed, out=args.out,
        runner=trial_runner(args),
    )  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, args.out / "representations.csv")
    title = f"# Representations ({'quick' if args.quick else 'full'}, seed {args.seed})\n\n"
    table = markdown_table(rows, TABLE_COLUMNS)
    (args.out / "representations.md").write_text(title + table)
    print(table, end="")
    return 0


def run_augmentations(args: argparse.Namespace) -> int:
    from graphcloth.learn.experiments import FULL, QUICK, augmentations_experiment
    from graphcloth.learn.reports import draw_heatmap, grid_markdown, write_csv

    set_threads(args)
    size = QUICK if args.quick else FULL
    rows = augmentations_experiment(
        args.data or default_data_root(), args.graph, size, rng=args.seed, out=args.out,
        runner=trial_runner(args),
    )  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    stem = f"augmentations_{args.graph}"
    write_csv(rows, args.out / f"{stem}.csv")
    label = "quick" if args.quick else "full"
    text = f"# MVGRL augmentations on {args.graph} graphs ({label}, seed {args.seed})\n\n"
    text += "Linear evaluation top-1 (%):\n\n" + grid_markdown(rows, "linear_top1")
    text += "\nk-NN top-1 (%):\n\n" + grid_markdown(rows, "knn_top1")
    (args.out / f"{stem}.md").write_text(text)
    draw_heatmap(
        rows,
        "linear_top1",
        args.out / f"{stem}.png",
        title=f"MVGRL linear top-1 (%), {args.graph} graphs",
    )
    print(text, end="")
    return 0
