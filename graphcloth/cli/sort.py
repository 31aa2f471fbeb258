"""``graphcloth experiment sorting``: the laundry-sorting study's classification tables."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path


def register_experiment(commands: argparse._SubParsersAction) -> None:
    """Add ``experiment sorting`` to the ``experiment`` sub-commands."""
    parser = commands.add_parser(
        "sorting", help="laundry sorting: 1-NN on hanging silhouettes, single view vs all views"
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="items' shapes and grasp points")
    parser.add_argument("--quick", action="store_true", help="2 items x 4 views per category")
    parser.add_argument(
        "--silhouettes",
        type=Path,
        default=None,
        help="reuse captured silhouettes (.npz written by an earlier run) instead of simulating",
    )
    parser.add_argument(
        "--train-items",
        type=int,
        default=None,
        help="items per category in the train-test database (default: the size's, 3 or 1)",
    )
    parser.add_argument(
        "--mvgrl",
        action="store_true",
        help="add f5: MVGRL embeddings of the contour graphs (trained here, without labels)",
    )
    parser.add_argument("--epochs", type=int, default=20, help="MVGRL epochs (with --mvgrl)")
    parser.set_defaults(func=run_sorting)


def run_sorting(args: argparse.Namespace) -> int:
    from graphcloth.sorting.experiment import (
        FULL,
        QUICK,
        SilhouetteSet,
        capture_silhouettes,
        markdown_tables,
        rows_as_dicts,
        sorting_experiment,
    )

    size = QUICK if args.quick else FULL
    if args.train_items is not None and args.silhouettes is None:
        # refused before the capture (minutes), not after it
        size = dataclasses.replace(size, train_items=args.train_items)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.silhouettes is not None:
        silhouettes = SilhouetteSet.load(args.silhouettes)
    else:
        silhouettes = capture_silhouettes(size, rng=args.seed, progress=print)
        silhouettes.save(args.out / "silhouettes.npz")
    train_items = size.train_items if args.train_items is None else args.train_items
    embeddings = None
    if args.mvgrl:
        import torch

        from graphcloth.sorting.embedding import contour_embeddings

        torch.set_num_threads(1)
        embeddings = contour_embeddings(silhouettes.masks, epochs=args.epochs, rng=args.seed)
    result = sorting_experiment(silhouettes, train_items=train_items, embeddings=embeddings)
    title = f"# Laundry sorting ({'quick' if args.quick else 'full'}, seed {args.seed})\n\n"
    tables = markdown_tables(result, seconds_per_item=silhouettes.seconds_per_item)
    (args.out / "sorting.md").write_text(title + tables)
    summary = {
        "seed": args.seed,
        "quick": args.quick,
        "items": result.items,
        "views": result.views,
        "seconds_per_item_capture": silhouettes.seconds_per_item,
        "seconds_features_and_1nn": result.feature_seconds,
        "rows": rows_as_dicts(result.rows),
    }
    (args.out / "result.json").write_text(json.dumps(summary, indent=2))
    print(tables, end="")
    return 0
