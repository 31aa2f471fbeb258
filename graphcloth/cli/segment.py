"""Segmentation commands: ``train encoder``, ``experiment segmentation`` and ``segment IMAGE``.

``segment IMAGE`` writes the label image and draws every cloth area's contour and skeleton
graphs (:mod:`graphcloth.segment.areas`); ``experiment segmentation`` is registered under
``experiment`` by :mod:`graphcloth.cli.experiment`; ``train encoder`` lives in
:mod:`graphcloth.cli.train` (with the other trainings on the shared loop) and takes its scene
options from here.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graphcloth.cli.train import add_threads_option, set_threads
from graphcloth.cli.trials import add_trial_options


def _scene_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--data",
        type=Path,
        default=None,
        help="rendered pile dataset (graphcloth dataset piles); default: synthetic stand-in "
        "piles (garments composited in 2-D)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="minutes on 2 CPU cores")
    add_threads_option(parser)


def _scenes(args: argparse.Namespace, size) -> tuple[list, list, str]:
    from graphcloth.segment.data import load_piles
    from graphcloth.segment.synthetic import synthetic_split

    if args.data is not None:
        train = load_piles(args.data, split="train", limit=size.train_scenes)
        val = load_piles(args.data, split="val", limit=size.val_scenes)
        return train, val, f"rendered piles {args.data}"
    train, val = synthetic_split(size.train_scenes, size.val_scenes, rng=args.seed)
    return train, val, "synthetic stand-in piles (2-D composited garments)"


def register_experiment(commands: argparse._SubParsersAction) -> None:
    """Add ``experiment segmentation`` to the ``experiment`` sub-commands."""
    parser = commands.add_parser(
        "segmentation", help="segmentation table: mFDR, coverage, mIoU, PA per method"
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--encoder",
        type=Path,
        default=None,
        help="pretrained encoder (safetensors, or a DINO ViT checkpoint); "
        "default: pretrain one on the training scenes",
    )
    parser.add_argument(
        "--working-size",
        type=int,
        nargs=2,
        default=(320, 240),
        metavar=("W", "H"),
        help="network input size, multiples of 16 (default 320 240)",
    )
    parser.add_argument(
        "--roi",
        type=int,
        nargs=4,
        default=None,
        metavar=("X", "Y", "W", "H"),
        help="workspace box of the input images that is segmented (default: all of it)",
    )
    parser.add_argument(
        "--encoder-lr",
        type=float,
        default=None,
        help="encoder fine-tuning rate while the decoders train (default: the size's, 1e-4 as "
        "in the study; 0 freezes the encoder, about 5 times cheaper a step)",
    )
    parser.add_argument(
        "--tune-data",
        type=Path,
        nargs="+",
        default=None,
        help="more pile datasets (each another seed) whose scenes are tuning scenes too, with "
        "the tuning share of --data's training scenes (default: none)",
    )
    parser.add_argument(
        "--holdout-data",
        type=Path,
        default=None,
        help="a third pile dataset (another seed) whose scenes, both splits, are scored as a "
        "second held-out set beside --data's validation scenes (default: none)",
    )
    _scene_options(parser)
    add_trial_options(parser)
    parser.set_defaults(func=run_experiment)


def run_experiment(args: argparse.Namespace) -> int:
    from graphcloth.cli.trials import sized, trial_runner
    from graphcloth.segment.experiment import FULL, QUICK, markdown_table
    from graphcloth.segment.methods import SegmenterConfig
    from graphcloth.segment.runs import SceneSource, segmentation_experiment

    set_threads(args)
    runner = trial_runner(args)
    # the sizes are refused before the scenes are made
    SegmenterConfig(working_size=tuple(args.working_size), roi=tuple(args.roi or ()) or None)
    size = sized(QUICK if args.quick else FULL, encoder_lr=args.encoder_lr)
    source = SceneSource(
        data=None if args.data is None else str(args.data.resolve()),
        train_scenes=size.train_scenes,
        val_scenes=size.val_scenes,
        seed=args.seed,
        tune_data=None
        if args.tune_data is None
        else tuple(str(folder.resolve()) for folder in args.tune_data),
        holdout_data=None if args.holdout_data is None else str(args.holdout_data.resolve()),
    )
    rows = segmentation_experiment(
        source,
        args.out,
        size=size,
        seed=args.seed,
        encoder_path=args.encoder,
        working_size=tuple(args.working_size),
        roi=tuple(args.roi) if args.roi else None,
        progress=True,
        runner=runner,
    )
    print(markdown_table(rows, source=source.describe()))
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``segment IMAGE``."""
    parser = subparsers.add_parser(
        "segment", help="cloth areas of a pile image and every area's contour/skeleton graphs"
    )
    parser.add_argument("image", help="RGB image of a pile")
    parser.add_argument(
        "--model",
        type=Path,
        default=None,
        help="trained segmenter (.safetensors from experiment segmentation); "
        "default: Felzenszwalb with the table removed",
    )
    parser.add_argument(
        "--depth",
        type=Path,
        default=None,
        help="depth image, metres (.npy float, or a 16-bit PNG in millimetres)",
    )
    parser.add_argument("--out", type=Path, required=True, help="label image PNG to write")
    parser.add_argument("--graphs", type=Path, default=None, help="areas' graphs as JSON")
    parser.add_argument("--viz", type=Path, default=None, help="PNG with every area's graphs")
    add_threads_option(parser)
    parser.set_defaults(func=run_segment)


def run_segment(args: argparse.Namespace) -> int:
    import numpy as np

    from graphcloth.cli import UsageError
    from graphcloth.cli.plan_pick import load_npy
    from graphcloth.graphs import graph_to_json
    from graphcloth.io import (
        ImageReadError,
        OutputPathError,
        check_output_path,
        read_image,
        read_pixels,
        write_image,
    )
    from graphcloth.segment.areas import area_graphs, draw_area_graphs
    from graphcloth.segment.methods import FelzenszwalbSegmenter, NetworkSegmenter

    set_threads(args)
    if args.out.suffix.lower() != ".png":
        raise UsageError(f"--out {args.out}: the label image is a 16-bit PNG, name it .png")
    if args.model is not None and not args.model.is_file():
        raise UsageError(f"--model: no segmenter file at {args.model}")
    out = check_output_path(args.out, name="--out", image=True)
    graphs = None if args.graphs is None else check_output_path(args.graphs, name="--graphs")
    viz = None if args.viz is None else check_output_path(args.viz, name="--viz", image=True)
    rgb = read_image(args.image)
    depth = None
    if args.depth is not None:
        if args.depth.suffix == ".npy":
            depth = load_npy(args.depth)
            if depth.ndim != 2 or not np.issubdtype(depth.dtype, np.floating):
                raise ImageReadError(f"{args.depth}: depth .npy must be a 2-D float array")
            depth = depth.astype(np.float32)
        else:
            pixels = read_pixels(args.depth)
            if pixels.ndim != 2 or pixels.dtype != np.uint16:
                raise ImageReadError(f"{args.depth}: a depth PNG must be 16-bit single-channel")
            depth = pixels.astype(np.float32) / 1000.0
        if depth.shape != rgb.shape[:2]:
            raise UsageError(f"depth {depth.shape} and image {rgb.shape[:2]} differ in size")
    segmenter = NetworkSegmenter.load(args.model) if args.model else FelzenszwalbSegmenter()
    found = segmenter.segment(rgb, depth)
    if found.labels.max(initial=0) > 65535:
        raise UsageError(f"{found.n_areas} areas do not fit a 16-bit label PNG")
    import cv2

    if not cv2.imwrite(str(out), found.labels.astype(np.uint16)):
        raise OutputPathError(f"could not write {out}")
    areas = area_graphs(found, depth)
    if graphs is not None:
        document = [
            {
                "area": a.area,
                "confidence": a.confidence,
                "depth": a.depth,
                "contour": graph_to_json(a.contour),
                "skeleton": graph_to_json(a.skeleton),
                # graph JSON keeps pos and kind only: the depths by node id beside it
                "contour_depth": dict(a.contour.nodes(data="depth")),
                "skeleton_depth": dict(a.skeleton.nodes(data="depth")),
            }
            for a in areas
        ]
        graphs.write_text(json.dumps(document) + "\n")
    if viz is not None:
        write_image(draw_area_graphs(rgb, areas), viz)
    print(f"{segmenter.name}: {found.n_areas} areas, {len(areas)} with graphs")
    return 0
