"""``graphcloth dataset piles``: render a dataset of cloth piles with per-item ground truth."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graphcloth.cli import UsageError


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
        "--workers", type=int, default=1,
        help="processes generating scenes at once (the scenes do not depend on it)",
    )  # fmt: skip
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
    check_integer(args.workers, "--workers", minimum=1, maximum=256)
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

    check_piles_arguments(args)
    size = DATASET_SIZES["quick" if args.quick else "reference"]
    scenes = sum(size) if args.scenes is None else args.scenes
    config = PileConfig()
    if args.items is not None:
        config = replace(config, items=tuple(args.items))
    if args.size is not None:
        config = replace(config, image_size=tuple(args.size))
    manifest = write_pile_dataset(
        args.out,
        scenes=scenes,
        seed=args.seed,
        config=config,
        workers=args.workers,
        progress=not args.no_progress,
    )
    print(json.dumps({"out": str(args.out), "scenes": manifest["scenes"], **manifest["split"]}))
    return 0
