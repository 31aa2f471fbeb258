"""``graphcloth dataset piles``: render a dataset of cloth piles with per-item ground truth."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graphcloth.cli import UsageError
from graphcloth.trials import LOCAL_RAY


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``dataset piles``."""
    dataset = subparsers.add_parser("dataset", help="generate datasets")
    commands = dataset.add_subparsers(dest="dataset_command", required=True, metavar="KIND")
    piles = commands.add_parser(
        "piles",
        help="rendered cloth piles: RGB, depth, instance masks, cameras, manifest (resumes)",
    )
    piles.add_argument("--out", type=Path, required=True, help="dataset folder")
    piles.add_argument(
        "--scenes", type=int, default=None,
        help="number of scenes (default 1080: 640 train + 440 val; --quick: 24)",
    )  # fmt: skip
    piles.add_argument("--seed", type=int, default=0, help="dataset seed")
    piles.add_argument(
        "--items", nargs="+", default=None, metavar="CATEGORY",
        help="category of each item, 'towel' or a garment category (default: a towel, "
        "three tops and three shorts)",
    )  # fmt: skip
    piles.add_argument(
        "--size", type=int, nargs=2, default=None, metavar=("WIDTH", "HEIGHT"),
        help="image size in pixels (default 640 480)",
    )  # fmt: skip
    piles.add_argument("--quick", action="store_true", help="the quick size (24 scenes)")
    piles.add_argument(
        "--workers", type=int, default=None,
        help="scenes made at once: processes on this machine (default 1), or with --ray "
        "alone the local Ray's CPUs (default all); the scenes do not depend on it",
    )  # fmt: skip
    piles.add_argument(
        "--ray", nargs="?", const=LOCAL_RAY, default=None, metavar="ADDRESS",
        help="make the scenes as Ray tasks: on a Ray started here (no ADDRESS) or on the "
        "cluster at ADDRESS ('auto'), whose workers must see --out; needs graphcloth[ray]",
    )  # fmt: skip
    piles.add_argument(
        "--fresh", action="store_true",
        help="remove the scenes and records under --out and start over (default: resume)",
    )  # fmt: skip
    piles.add_argument("-v", "--verbose", action="store_true", help="let scenes print")
    piles.add_argument("--no-progress", action="store_true", help="no progress bar")
    piles.set_defaults(func=run_piles)


def check_piles_arguments(args: argparse.Namespace) -> None:
    """Refuse out-of-range options before any scene is drawn (one-line errors)."""
    from graphcloth.datasets.piles import TOWEL
    from graphcloth.garments.categories import CATEGORIES
    from robots.checks import check_integer

    if args.scenes is not None:
        check_integer(args.scenes, "--scenes", minimum=1)
    check_integer(args.seed, "--seed", minimum=0)
    if args.workers is not None:
        check_integer(args.workers, "--workers", minimum=1, maximum=256)
        if args.ray not in (None, LOCAL_RAY):
            raise UsageError("--workers sets the CPUs of a local Ray: give it with --ray alone")
    if args.size is not None:
        for side, name in zip(args.size, ("WIDTH", "HEIGHT"), strict=True):
            check_integer(side, f"--size {name}", minimum=16, maximum=8192)
    for item in args.items or ():
        if item != TOWEL and item not in CATEGORIES:
            raise UsageError(
                f"--items: unknown category {item!r}; valid: {TOWEL}, {', '.join(CATEGORIES)}"
            )


def run_piles(args: argparse.Namespace) -> int:
    """Generate (or resume) the dataset; print a one-line summary."""
    from dataclasses import replace

    from graphcloth.datasets.piles import DATASET_SIZES, PileConfig, write_pile_dataset
    from graphcloth.trials import TrialRunner

    check_piles_arguments(args)
    size = DATASET_SIZES["quick" if args.quick else "reference"]
    scenes = sum(size) if args.scenes is None else args.scenes
    config = PileConfig()
    if args.items is not None:
        config = replace(config, items=tuple(args.items))
    if args.size is not None:
        config = replace(config, image_size=tuple(args.size))
    runner = TrialRunner(
        ray=args.ray,
        workers=args.workers if args.ray else None,
        processes=1 if args.ray else args.workers or 1,
        verbose=args.verbose,
        progress=not args.no_progress,
    )
    manifest = write_pile_dataset(
        args.out, scenes=scenes, seed=args.seed, config=config, runner=runner, fresh=args.fresh
    )
    print(json.dumps({"out": str(args.out), "scenes": manifest["scenes"], **manifest["split"]}))
    return 0
