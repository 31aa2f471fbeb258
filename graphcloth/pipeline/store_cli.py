"""``graphcloth experiment storage``: both storage tables from the command line
(:mod:`graphcloth.pipeline.storage_experiment`), with the trained rows' models read from a
folder or trained first (:mod:`graphcloth.pipeline.store_segmenters`), and the trials run here
or on Ray (:mod:`graphcloth.trials`)."""

from __future__ import annotations

import argparse
from dataclasses import asdict
from pathlib import Path

from graphcloth.pipeline.storage_experiment import (
    FULL_STORAGE,
    NETWORK_ROWS,
    QUICK_STORAGE,
    SEGMENTATION_ROWS,
    STORAGE_COLUMNS,
    STRATEGY_ROWS,
    StorageSize,
    storage_experiment,
    storage_markdown,
)

__all__ = ["register_storage_experiment"]

#: What ``storage.json`` keeps of each trial.
_TRIAL_KEYS = ("success", "items_stored", "items", "grasps", "wall_time_s", "stopped")


def register_storage_experiment(experiment_subparsers: argparse._SubParsersAction) -> None:
    """Add ``storage`` to the ``graphcloth experiment`` sub-commands."""
    from graphcloth.cli.trials import add_trial_options

    parser = experiment_subparsers.add_parser(
        "storage", help="storage tables: segmentation and grasp strategy x storage success"
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="first trial's pile seed")
    parser.add_argument("--quick", action="store_true", help="minutes on 2 CPU cores")
    parser.add_argument("--trials", type=int, help="trials per row (overrides the size)")
    parser.add_argument("--items", type=int, help="items per pile (overrides the size)")
    parser.add_argument(
        "--segmentations", nargs="*", default=list(SEGMENTATION_ROWS),
        help=f"Table 1's rows (default all: {' '.join(SEGMENTATION_ROWS)})",
    )  # fmt: skip
    parser.add_argument(
        "--strategies", nargs="*", default=list(STRATEGY_ROWS),
        help=f"Table 2's rows (default all: {' '.join(STRATEGY_ROWS)})",
    )  # fmt: skip
    parser.add_argument(
        "--strategy-segmentation", default="felzenszwalb",
        help="segmentation of Table 2's rows (a Table 1 row name)",
    )  # fmt: skip
    parser.add_argument(
        "--models", type=Path, default=None,
        help="folder of trained segmenters <row>.safetensors (ours, unweighted, supervised: "
        "what `experiment segmentation --out` writes)",
    )  # fmt: skip
    parser.add_argument(
        "--train-scenes", type=int, default=None,
        help="train the network rows in the experiment on this many storage-workcell piles "
        "(seeds from 1000000, apart from the trials'), saved under OUT/models",
    )  # fmt: skip
    parser.add_argument(
        "--config", type=Path, default=None,
        help="TOML or JSON file of StoreConfig fields every trial changes (items, mesh and "
        "images come from the size, the pile seed from the trial)",
    )  # fmt: skip
    add_trial_options(parser)
    parser.set_defaults(func=_run_storage)


def _models(args: argparse.Namespace, size: StorageSize) -> dict[str, Path]:
    """The trained segmenters the command line names or trains, by row name."""
    from graphcloth.cli import UsageError

    if args.models is not None and args.train_scenes is not None:
        raise UsageError("give --models or --train-scenes, not both")
    folder = args.models
    if args.train_scenes is not None:
        from graphcloth.pipeline.store_segmenters import train_storage_segmenters

        if args.train_scenes < 1:
            raise UsageError(f"--train-scenes must be >= 1, got {args.train_scenes}")
        folder = args.out / "models"
        train_storage_segmenters(
            folder, scenes=args.train_scenes, items=size.items, edge_length=size.edge_length,
            image_size=size.image_size, quick=args.quick,
        )  # fmt: skip
    if folder is None:
        return {}
    return {
        name: folder / f"{name}.safetensors"
        for name in NETWORK_ROWS
        if (folder / f"{name}.safetensors").is_file()
    }


def _run_storage(args: argparse.Namespace) -> int:
    import json

    from graphcloth.cli import UsageError
    from graphcloth.cli.trials import sized, trial_runner
    from graphcloth.learn.reports import write_csv
    from graphcloth.pipeline.provenance import provenance

    size = QUICK_STORAGE if args.quick else FULL_STORAGE
    size = sized(size, trials=args.trials, items=args.items)
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    for name in args.segmentations:
        if name not in SEGMENTATION_ROWS:
            raise UsageError(f"unknown segmentation row {name!r}; expected {SEGMENTATION_ROWS}")
    for name in args.strategies:
        if name not in STRATEGY_ROWS:
            raise UsageError(f"unknown strategy row {name!r}; expected {STRATEGY_ROWS}")
    config = None
    if args.config is not None:
        from graphcloth.pipeline.config import read_config_file
        from graphcloth.pipeline.store_config import StoreConfig

        try:
            config = StoreConfig.from_mapping(read_config_file(args.config))
        except (TypeError, ValueError) as error:
            raise UsageError(f"--config {args.config}: {error}") from error
    runner = trial_runner(args)
    models = _models(args, size)
    rows_spec = {
        "strategy_segmentation": args.strategy_segmentation,
        "segmentation_rows": tuple(args.segmentations),
        "strategy_rows": tuple(args.strategies),
    }
    try:
        rows, run = storage_experiment(
            size,
            rng=args.seed,
            models=models,
            out=args.out,
            runner=runner,
            config=config,
            **rows_spec,
        )
    except ValueError as error:
        raise UsageError(str(error)) from error
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, args.out / "storage.csv", columns=STORAGE_COLUMNS)
    text = storage_markdown(rows, size=size, seed=args.seed)
    (args.out / "storage.md").write_text(text)
    trials = [
        {"key": r.key, **{k: r.outcome[k] for k in _TRIAL_KEYS}}
        for r in run.records
        if not r.failed
    ]
    record = {
        "rows": rows,
        "trials": trials,
        "failed": {r.key: r.failure for r in run.failed},
        "size": asdict(size),
        "models": {name: str(path) for name, path in models.items()},
        "provenance": provenance(config=asdict(size), seeds={"experiment": args.seed}),
    }
    (args.out / "storage.json").write_text(json.dumps(record, indent=1, default=str))
    print(text, end="")
    return 0
