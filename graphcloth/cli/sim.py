"""``graphcloth sim fold|flatten|store|bin-pick|sort``: one simulated episode of Baxter
folding, flattening, storing a pile of cloth in the basket, picking garments out of a cart, or
sorting a pile by hanging silhouettes."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

from graphcloth.cli import UsageError
from graphcloth.garments import CATEGORIES


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sim fold``, ``sim flatten`` and ``sim store``."""
    sim = subparsers.add_parser("sim", help="fold, flatten or store simulated garments with Baxter")
    commands = sim.add_subparsers(dest="sim_command", required=True, metavar="TASK")
    fold = commands.add_parser("fold", help="fold a flat garment by its skeleton graph")
    _common(fold, default_state="flat")
    fold.add_argument(
        "--no-reperceive", action="store_true", help="ground every step in the first view only"
    )
    fold.set_defaults(func=run_fold)
    flatten = commands.add_parser("flatten", help="flatten a disturbed garment by its contour")
    _common(flatten, default_state="displaced")
    flatten.add_argument("--steps", type=int, help="most pick-and-place steps (default 4)")
    flatten.set_defaults(func=run_flatten)
    store = commands.add_parser("store", help="put a pile of garments into the basket")
    store.add_argument("--items", type=int, default=7, help="items in the pile (1-7)")
    store.add_argument(
        "--seed", type=int, default=0, help="draws the pile; the motion planning uses seed + 1"
    )
    store.add_argument("--out", type=Path, required=True, help="output folder")
    store.add_argument(
        "--segmentation", choices=("felzenszwalb", "oracle"), default=None,
        help="cloth areas from Felzenszwalb (default) or the renderer's labels (an upper bound)",
    )  # fmt: skip
    store.add_argument(
        "--model", type=Path, default=None,
        help="a trained segmenter (NetworkSegmenter .safetensors, e.g. OUT/models/ours."
        "safetensors of `experiment storage --train-scenes`) instead of --segmentation",
    )  # fmt: skip
    store.add_argument("--strategy", default=None, help="grasp strategy (default wrinkles)")
    store.add_argument("--attempts", type=int, default=None, help="budget (default 2 x items)")
    store.add_argument(
        "--config", type=Path, default=None,
        help="TOML or JSON file of StoreConfig fields to change (graphcloth.pipeline.store_config)",
    )  # fmt: skip
    store.add_argument("--no-video", action="store_true", help="skip the MP4 video")
    store.set_defaults(func=run_store)
    from graphcloth.cli.bin_pick import register_bin_pick

    register_bin_pick(commands)

    from graphcloth.cli.sort import register_sim

    register_sim(commands)


def add_config_option(parser: argparse.ArgumentParser) -> None:
    """``--config FILE``: episode settings from a TOML or JSON file."""
    parser.add_argument(
        "--config", type=Path, default=None,
        help="TOML or JSON file of FoldConfig / FlattenConfig fields to change "
        "(graphcloth.pipeline.config)",
    )  # fmt: skip


def _common(parser: argparse.ArgumentParser, *, default_state: str) -> None:
    parser.add_argument("--garment", default="short-sleeve-top", help="garment category")
    parser.add_argument("--seed", type=int, default=0, help="garment shape and disturbance")
    parser.add_argument("--state", choices=("flat", "displaced", "crumpled"), default=default_state)
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    add_config_option(parser)
    parser.add_argument(
        "--on-failure", choices=("continue", "stop"), default=None,
        help="after a failed step (default: the config's, continue)",
    )  # fmt: skip
    parser.add_argument("--no-video", action="store_true", help="skip the MP4 video")
    parser.add_argument(
        "--no-self-collision", action="store_true",
        help="let the cloth pass through itself (faster; folded layers interpenetrate)",
    )  # fmt: skip


def episode_config(kind: type, path: Path | None, **overrides):
    """``kind``'s config from ``path`` (or its defaults), with the ``overrides`` not None."""
    from graphcloth.pipeline.config import load_config

    config = kind() if path is None else load_config(path, kind)
    changes = {name: value for name, value in overrides.items() if value is not None}
    return dataclasses.replace(config, **changes)


def _run(args: argparse.Namespace, episode, layout: dict[str, object]) -> int:
    """Run ``episode`` on a scene laid with the task's ``layout`` (SceneConfig fields)."""
    from graphcloth.pipeline.artifacts import EpisodeRecorder
    from graphcloth.pipeline.scene import make_scene

    if args.garment not in CATEGORIES:
        raise UsageError(f"unknown garment {args.garment!r}; expected one of {sorted(CATEGORIES)}")
    recorder = EpisodeRecorder(args.out)
    with make_scene(
        args.garment, seed=args.seed, state=args.state,
        self_collision=not args.no_self_collision, **layout,
    ) as scene:  # fmt: skip
        if not args.no_video:
            recorder.watch(scene)
        result = episode(scene, recorder)
    written = recorder.finish(result)
    summary = {
        key: value
        for key, value in result.to_json().items()
        if key in ("correct_fraction", "score", "errors", "wall_time_s", "stopped", "unstable")
    }
    print(json.dumps(summary))
    print("wrote " + ", ".join(str(path) for path in written.values()))
    return 0


def run_fold(args: argparse.Namespace) -> int:
    from graphcloth.pipeline.config import FoldConfig
    from graphcloth.pipeline.folding import run_fold_episode
    from graphcloth.pipeline.scene import fold_scene_fields

    config = episode_config(
        FoldConfig, args.config, on_failure=args.on_failure,
        reperceive=False if args.no_reperceive else None,
    )  # fmt: skip
    return _run(
        args,
        lambda scene, recorder: run_fold_episode(
            scene, config, category=args.garment, on_frame=recorder.frame,
            on_perception=recorder.perceived,
        ),
        fold_scene_fields(args.garment),
    )  # fmt: skip


def run_flatten(args: argparse.Namespace) -> int:
    from graphcloth.pipeline.flatten_config import FlattenConfig
    from graphcloth.pipeline.flattening import run_flatten_episode

    if args.steps is not None and args.steps < 1:
        raise UsageError(f"--steps must be >= 1, got {args.steps}")
    config = episode_config(
        FlattenConfig, args.config, on_failure=args.on_failure, max_steps=args.steps
    )
    return _run(
        args,
        lambda scene, recorder: run_flatten_episode(
            scene, config, on_frame=recorder.frame, on_perception=recorder.perceived
        ),
        {},
    )  # fmt: skip


def store_config(args: argparse.Namespace):
    """The :class:`StoreConfig` of ``sim store``'s arguments (file, then the options given)."""
    from graphcloth.grasp import STRATEGIES
    from graphcloth.pipeline.config import read_config_file
    from graphcloth.pipeline.store_config import StoreConfig

    values: dict = {}
    if args.config is not None:
        values = read_config_file(args.config)
    if args.strategy is not None and args.strategy not in STRATEGIES:
        raise UsageError(
            f"unknown strategy {args.strategy!r}; expected one of {sorted(STRATEGIES)}"
        )
    overrides = {
        "items": args.items, "seed": args.seed, "segmentation": args.segmentation,
        "strategy": args.strategy, "max_attempts": args.attempts,
    }  # fmt: skip
    values.update({key: value for key, value in overrides.items() if value is not None})
    try:
        return StoreConfig.from_mapping(values)
    except (TypeError, ValueError) as error:
        raise UsageError(str(error)) from error


def run_store(args: argparse.Namespace) -> int:
    from graphcloth.pipeline.store_results import StoreRecorder
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.pipeline.storing import run_store_episode

    config = store_config(args)
    segmenter = None
    if args.model is not None:
        from graphcloth.segment.methods import NetworkSegmenter

        if args.segmentation is not None:
            raise UsageError("give --model or --segmentation, not both")
        segmenter = NetworkSegmenter.load(args.model).eval()
    recorder = StoreRecorder(args.out)
    with StoreScene(config) as scene:
        if not args.no_video:
            recorder.watch(scene.video_frame)
        result = run_store_episode(
            scene, segmenter=segmenter, rng=args.seed + 1, on_frame=recorder.frame,
            on_view=recorder.viewed,
        )  # fmt: skip
    written = recorder.finish(result)
    document = result.to_json()
    summary = {key: document[key] for key in ("success", "items_stored", "items", "wall_time_s")}
    summary["grasps"] = len(result.grasps)
    print(json.dumps(summary))
    print("wrote " + ", ".join(str(path) for path in written.values()))
    return 0
