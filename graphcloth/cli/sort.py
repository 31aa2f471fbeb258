"""``graphcloth experiment sorting`` and ``graphcloth sim sort``: the laundry-sorting study."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from graphcloth.cli.trials import add_trial_options, trial_runner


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
    parser.add_argument(
        "--profile",
        action="store_true",
        help="add f5-f10: the hanging profile (item medians of the width, the median row width, "
        "the lower fill, the aspect and the middle widening, the inscribed width's 75th "
        "percentile, graphcloth.sorting.profile) with its combinations' rows",
    )
    parser.add_argument(
        "--database",
        type=Path,
        nargs="+",
        default=None,
        help="with --silhouettes: classify those items against these stored views (other "
        "captures, e.g. tuning seeds; several files form one database) instead of the study's "
        "protocols",
    )
    parser.add_argument(
        "--fit",
        type=float,
        default=None,
        help="zoom each photograph onto the item, its bounding box filling this share of the "
        "image (0-1; default: the fixed framing)",
    )
    parser.add_argument(
        "--edges-across",
        type=int,
        default=None,
        help="mesh each item with at least this many triangle sides across (small items "
        "finer, 4 cm at the finest; default: 8 cm for every item)",
    )
    add_trial_options(parser)
    parser.set_defaults(func=run_sorting)


def run_sorting(args: argparse.Namespace) -> int:
    from graphcloth.sorting.capture import capture_silhouettes
    from graphcloth.sorting.experiment import FULL, QUICK, SilhouetteSet, sorting_experiment

    if args.database is not None and (args.silhouettes is None or args.mvgrl):
        raise SystemExit("--database needs --silhouettes (and takes no --mvgrl)")
    size = QUICK if args.quick else FULL
    if args.train_items is not None and args.silhouettes is None:
        # refused before the capture (minutes), not after it
        size = dataclasses.replace(size, train_items=args.train_items)
    if args.fit is not None or args.edges_across is not None:
        size = dataclasses.replace(size, fit=args.fit, edges_across=args.edges_across)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.silhouettes is not None:
        silhouettes = SilhouetteSet.load(args.silhouettes)
    else:
        # one trial per item under OUT (resumed by a rerun), serially or on Ray
        silhouettes = capture_silhouettes(
            size, seed=args.seed, out=args.out, runner=trial_runner(args)
        )
        silhouettes.save(args.out / "silhouettes.npz")
    train_items = size.train_items if args.train_items is None else args.train_items
    if args.database is not None:
        from graphcloth.sorting.held_out import database_experiment, merged_database

        database = merged_database([SilhouetteSet.load(path) for path in args.database])
        result = database_experiment(silhouettes, database, profile=args.profile)
        return _write_tables(args, result, silhouettes.seconds_per_item)
    embeddings = None
    if args.mvgrl:
        import torch

        from graphcloth.sorting.embedding import contour_embeddings

        torch.set_num_threads(1)
        embeddings = contour_embeddings(silhouettes.masks, epochs=args.epochs, rng=args.seed)
    result = sorting_experiment(
        silhouettes, train_items=train_items, embeddings=embeddings, profile=args.profile
    )
    return _write_tables(args, result, silhouettes.seconds_per_item)


def _write_tables(args: argparse.Namespace, result, seconds_per_item: float) -> int:
    """``sorting.md`` and ``result.json`` under ``args.out``; the tables printed."""
    from graphcloth.sorting.tables import confusions_as_json, markdown_tables, rows_as_dicts

    title = f"# Laundry sorting ({'quick' if args.quick else 'full'}, seed {args.seed})\n\n"
    tables = markdown_tables(result, seconds_per_item=seconds_per_item)
    (args.out / "sorting.md").write_text(title + tables)
    summary = {
        "seed": args.seed,
        "quick": args.quick,
        "items": result.items,
        "views": result.views,
        "seconds_per_item_capture": seconds_per_item,
        "database": None if args.database is None else [str(p) for p in args.database],
        "seconds_features_and_1nn": result.feature_seconds,
        "rows": rows_as_dicts(result.rows),
        "confusions": confusions_as_json(result),
    }
    (args.out / "result.json").write_text(json.dumps(summary, indent=2))
    print(tables, end="")
    return 0


def register_sim(commands: argparse._SubParsersAction) -> None:
    """Add ``sim sort`` to the ``sim`` sub-commands."""
    parser = commands.add_parser(
        "sort", help="take items from a pile, hang each, classify it by its silhouettes"
    )
    parser.add_argument("--seed", type=int, default=0, help="categories, pile; planning seed + 1")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--items", type=int, default=None, help="items in the pile (1-6)")
    parser.add_argument("--grasps", type=int, default=None, help="grasps per item (2 views each)")
    parser.add_argument(
        "--quick", action="store_true",
        help="2 items, 2 grasps, 4 cm mesh, 96 px silhouettes, a 12-view database",
    )  # fmt: skip
    parser.add_argument(
        "--database", type=Path, default=None,
        help="labelled silhouettes (.npz of `experiment sorting`, same image size); default: "
        "captured here in the hanging rig (2 items per category, 3 grasps; other shapes)",
    )  # fmt: skip
    parser.add_argument("--combination", default=None, help="feature combination (Combo D)")
    parser.add_argument(
        "--rule", default=None, help="all-views rule: closest, summed (default), vote, rescaled"
    )
    parser.add_argument("--no-video", action="store_true", help="skip the MP4 video")
    parser.set_defaults(func=run_sim_sort)


def sort_config(args: argparse.Namespace):
    """The :class:`SortConfig` of ``sim sort``'s arguments."""
    from graphcloth.cli import UsageError
    from graphcloth.sorting.episode_config import PILE_SCALE, SortConfig
    from robots.silhouette_framing import SilhouetteFraming

    values: dict = {"seed": args.seed}
    if args.quick:
        values.update(
            items=2, grasps=2, edge_length=0.04, video_size=(160, 120),
            framing=SilhouetteFraming(scale=PILE_SCALE, image_size=96),
        )  # fmt: skip
    overrides = {
        "items": args.items, "grasps": args.grasps, "combination": args.combination,
        "rule": args.rule,
    }  # fmt: skip
    values.update({key: value for key, value in overrides.items() if value is not None})
    try:
        return SortConfig(**values)
    except (TypeError, ValueError) as error:
        raise UsageError(str(error)) from error


def sort_database(config, path: Path | None, *, items: int, grasps: int):
    """The labelled silhouettes ``sim sort`` classifies against: read from ``path``, or
    captured in the hanging rig at the episode's scale, ``items`` per category of other shapes
    than the pile's (drawn from ``[seed, 17]``), ``grasps`` grasps each."""
    import numpy as np

    from graphcloth.cli import UsageError
    from graphcloth.sorting.capture import capture_silhouettes
    from graphcloth.sorting.experiment import SilhouetteSet, SortingSize

    side = config.framing.image_size
    if path is not None:
        database = SilhouetteSet.load(path)
        if database.masks.shape[1:] != (side, side):
            raise UsageError(
                f"the database's silhouettes are {database.masks.shape[1:]}, the episode's "
                f"{side} x {side}"
            )
        return database
    size = SortingSize(
        items_per_category=max(items, 2), grasps=grasps, train_items=1, image_size=side,
        edge_length=config.edge_length, scale=config.scale,
    )  # fmt: skip
    # the database's items are drawn at another seed than the pile's
    seed = int(np.random.default_rng([config.seed, 17]).integers(2**31))
    return capture_silhouettes(size, seed=seed, items_per_category=items)


def run_sim_sort(args: argparse.Namespace) -> int:
    import json

    from graphcloth.sorting.episode import run_sort_episode
    from graphcloth.sorting.episode_results import SortRecorder
    from graphcloth.sorting.episode_scene import SortScene

    config = sort_config(args)
    database = sort_database(
        config, args.database, items=1 if args.quick else 2, grasps=1 if args.quick else 3
    )
    recorder = SortRecorder(args.out)
    with SortScene(config) as scene:
        if not args.no_video:
            recorder.watch(scene.video_frame)
        result = run_sort_episode(
            scene, database, rng=args.seed + 1, on_frame=recorder.frame,
            on_look=recorder.looked, on_views=recorder.viewed, on_plan=recorder.planned,
        )  # fmt: skip
    written = recorder.finish(result)
    document = result.to_json()
    print(json.dumps({key: document[key] for key in ("accuracy", "scores", "seconds_per_item")}))
    print("wrote " + ", ".join(str(path) for path in written.values()))
    return 0
