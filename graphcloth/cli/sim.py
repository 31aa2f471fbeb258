"""``graphcloth sim fold|flatten``: one simulated episode of Baxter folding or flattening."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``sim fold`` and ``sim flatten``."""
    sim = subparsers.add_parser("sim", help="fold or flatten a simulated garment with Baxter")
    commands = sim.add_subparsers(dest="sim_command", required=True, metavar="TASK")
    fold = commands.add_parser("fold", help="fold a flat garment by its skeleton graph")
    _common(fold, default_state="flat")
    fold.add_argument(
        "--no-reperceive", action="store_true", help="ground every step in the first view only"
    )
    fold.set_defaults(func=run_fold)
    flatten = commands.add_parser("flatten", help="flatten a disturbed garment by its contour")
    _common(flatten, default_state="displaced")
    flatten.add_argument("--steps", type=int, default=4, help="most pick-and-place steps")
    flatten.set_defaults(func=run_flatten)


def _common(parser: argparse.ArgumentParser, *, default_state: str) -> None:
    parser.add_argument("--garment", default="short-sleeve-top", help="garment category")
    parser.add_argument("--seed", type=int, default=0, help="garment shape and disturbance")
    parser.add_argument("--state", choices=("flat", "displaced", "crumpled"), default=default_state)
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument(
        "--on-failure", choices=("continue", "stop"), default="continue",
        help="after a failed step",
    )  # fmt: skip
    parser.add_argument("--no-video", action="store_true", help="skip the MP4 video")
    parser.add_argument(
        "--no-self-collision", action="store_true",
        help="let the cloth pass through itself (faster; folded layers interpenetrate)",
    )  # fmt: skip


def _run(args: argparse.Namespace, episode) -> int:
    from graphcloth.pipeline.artifacts import EpisodeRecorder
    from graphcloth.pipeline.scene import make_scene

    recorder = EpisodeRecorder(args.out)
    with make_scene(
        args.garment, seed=args.seed, state=args.state,
        self_collision=not args.no_self_collision,
    ) as scene:  # fmt: skip
        if not args.no_video:
            recorder.watch(scene.video_frame)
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
    from graphcloth.pipeline.episodes import fold

    return _run(
        args,
        lambda scene, recorder: fold(
            scene, args.garment, reperceive=not args.no_reperceive, on_failure=args.on_failure,
            on_frame=recorder.frame, on_perception=recorder.perceived,
        ),
    )  # fmt: skip


def run_flatten(args: argparse.Namespace) -> int:
    from graphcloth.pipeline.episodes import flatten

    if args.steps < 1:
        raise ValueError(f"--steps must be >= 1, got {args.steps}")
    return _run(
        args,
        lambda scene, recorder: flatten(
            scene, max_steps=args.steps, on_failure=args.on_failure, on_frame=recorder.frame,
            on_perception=recorder.perceived,
        ),
    )  # fmt: skip
