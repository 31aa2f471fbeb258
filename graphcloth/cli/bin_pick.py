"""``graphcloth sim bin-pick``: one simulated episode of Baxter picking garments out of a cart."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

__all__ = ["add_bin_pick_options", "bin_pick_config", "register_bin_pick"]


def add_bin_pick_options(parser: argparse.ArgumentParser) -> None:
    """The options that change a :class:`BinPickConfig` (sim and experiment alike)."""
    parser.add_argument("--items", type=int, default=None, help="garments in the cart (default 8)")
    parser.add_argument(
        "--detection", choices=("felzenszwalb", "oracle"), default=None,
        help="boxes from Felzenszwalb segments (default) or the renderer's labels (upper bound)",
    )  # fmt: skip
    parser.add_argument(
        "--motion", choices=("waypoints", "planner"), default=None,
        help="the study's in-cart waypoints (default) or the motion planner alone",
    )  # fmt: skip
    parser.add_argument("--picks", type=int, default=None, help="pick budget (default 2 x items)")
    parser.add_argument(
        "--config", type=Path, default=None,
        help="TOML or JSON file of BinPickConfig fields (graphcloth.pipeline.bin_config)",
    )  # fmt: skip


def register_bin_pick(commands: argparse._SubParsersAction) -> None:
    """Add ``bin-pick`` to the ``graphcloth sim`` tasks."""
    parser = commands.add_parser("bin-pick", help="pick garments out of a cart one at a time")
    parser.add_argument(
        "--seed", type=int, default=0, help="draws the cart's garments; planning uses seed + 1"
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    add_bin_pick_options(parser)
    parser.add_argument("--no-video", action="store_true", help="skip the MP4 video")
    parser.set_defaults(func=run_bin_pick)


def bin_pick_config(args: argparse.Namespace, **fixed):
    """The :class:`BinPickConfig` of the arguments (file, then the options given, then
    ``fixed``)."""
    from graphcloth.cli import UsageError
    from graphcloth.pipeline.bin_config import BinPickConfig
    from graphcloth.pipeline.config import read_config_file

    values: dict = {} if args.config is None else read_config_file(args.config)
    overrides = {
        "items": args.items, "detection": args.detection, "motion": args.motion,
        "max_picks": args.picks, **fixed,
    }  # fmt: skip
    values.update({key: value for key, value in overrides.items() if value is not None})
    try:
        return BinPickConfig.from_mapping(values)
    except (TypeError, ValueError) as error:
        raise UsageError(str(error)) from error


def run_bin_pick(args: argparse.Namespace) -> int:
    from graphcloth.pipeline.bin_picking import BinPickRecorder, run_bin_pick_episode
    from graphcloth.pipeline.bin_scene import BinScene

    config = bin_pick_config(args, seed=args.seed)
    recorder = BinPickRecorder(args.out)
    with BinScene(config) as scene:
        if not args.no_video:
            recorder.watch(scene.video_frame)
        result = run_bin_pick_episode(
            scene, rng=args.seed + 1, on_frame=recorder.frame, recorder=recorder
        )
    written = recorder.finish(result)
    summary = {"items": result.items, "items_left": result.items_left, **result.scores()}
    summary.pop("study")
    summary["wall_time_s"] = round(result.episode.wall_time_s, 1)
    summary["stopped"] = result.episode.stopped
    print(json.dumps(summary))
    print("wrote " + ", ".join(str(path) for path in written.values()))
    return 0
