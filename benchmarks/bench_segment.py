"""Segmentation inference per 640x480 frame: the reference method beside Felzenszwalb (k = 500).

Times ``segment(rgb, depth)`` of the reference segmenter (ViT patch encoder + CNN decoder on
the 320x320 workspace box, classes brought back to input pixels, fragments between colour
edges and depth steps, joined by their patch embeddings when the model's settings say so,
depth-step cuts) and of ``FelzenszwalbSegmenter`` on the same frames —
rendered piles with ``--data`` (their validation frames), stand-in piles otherwise — with torch
on ``--threads`` threads, and prints wall and process CPU time (median / p90), the ratios and
whether the 200 ms goal is met (on CPU time: on a machine shared with other jobs, wall time is
an upper bound). The segmenter's weights do not change its speed, so it is timed untrained
unless ``--model`` gives a trained one; ``--arch vit-s16`` times the full ViT-S/16 encoder.
``--piece-off`` also times the model with its piece test off (``fragment_piece_px`` None),
``--between-px N`` with the edge fill between one area's parts on (``fragment_between_px`` N),
``--period-delta-e E`` with the period joins on (``fragment_period_delta_e`` E).
The methods are timed in turn on each frame, in an order that rotates from frame to frame,
so that a change in the machine's load falls on all of them alike. Also the area -> graphs
step (contour + skeleton graph per area, depth on nodes).

Run: ``python benchmarks/bench_segment.py [--quick] [--data DIR] [--model M.safetensors]
[--piece-off] [--between-px N] [--period-delta-e E] [--rounds R] [--arch vit-s16] [--threads N]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np
import torch

from graphcloth.segment.areas import area_graphs
from graphcloth.segment.data import load_piles
from graphcloth.segment.decoder import Decoder
from graphcloth.segment.encoder import VIT_CONFIGS, PatchEncoder
from graphcloth.segment.methods import FelzenszwalbSegmenter, NetworkSegmenter, SegmenterConfig
from graphcloth.segment.synthetic import synthetic_pile


def _times(functions: list, n: int, rounds: int = 1) -> list[tuple[np.ndarray, np.ndarray]]:
    """Wall and process CPU milliseconds (all of the process's threads) of each of
    ``functions`` on frames ``0..n-1``, ``rounds`` times over: each frame is given to every
    function in turn, the order rotating by one from call to call."""
    for function in functions:
        function(0)  # warm-up (allocations, first-call set-up)
    wall = np.zeros((len(functions), n * rounds))
    cpu = np.zeros((len(functions), n * rounds))
    for i in range(n * rounds):
        for k in np.roll(np.arange(len(functions)), -i):
            start, start_cpu = time.perf_counter(), time.process_time()
            functions[k](i % n)
            wall[k, i] = time.perf_counter() - start
            cpu[k, i] = time.process_time() - start_cpu
    return [(wall[k] * 1e3, cpu[k] * 1e3) for k in range(len(functions))]


def _line(name: str, ms: tuple[np.ndarray, np.ndarray]) -> str:
    wall, cpu = ms
    return (
        f"{name:34s} wall median {np.median(wall):7.1f} ms  p90 {np.percentile(wall, 90):7.1f}"
        f" | CPU median {np.median(cpu):7.1f} ms  p90 {np.percentile(cpu, 90):7.1f}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 frames instead of 16")
    parser.add_argument("--model", default=None, help="trained segmenter (.safetensors)")
    parser.add_argument(
        "--piece-off",
        action="store_true",
        help="also time --model with its piece test off (fragment_piece_px None)",
    )
    parser.add_argument(
        "--between-px",
        type=int,
        default=None,
        help="also time --model with fragment_between_px set to this (the edge fill)",
    )
    parser.add_argument(
        "--period-delta-e",
        type=float,
        default=None,
        help="also time --model with fragment_period_delta_e set to this (the period joins)",
    )
    parser.add_argument(
        "--rounds", type=int, default=1, help="time every frame this many times (default 1)"
    )
    parser.add_argument("--arch", choices=tuple(VIT_CONFIGS), default="quick")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--data", default=None, help="rendered pile dataset: time its validation frames"
    )
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds must be >= 1, got {args.rounds}")
    if args.between_px is not None and (args.between_px < 1 or not args.model):
        parser.error(f"--between-px needs a --model and a value >= 1, got {args.between_px}")
    if args.period_delta_e is not None and (args.period_delta_e <= 0 or not args.model):
        parser.error(f"--period-delta-e needs a --model and a value > 0, got {args.period_delta_e}")
    torch.set_num_threads(args.threads)
    n = 4 if args.quick else 16
    if args.data:
        scenes = load_piles(args.data, split="val", limit=n)
    else:
        scenes = [synthetic_pile(rng=90_000 + i, image_size=(640, 480)) for i in range(n)]
    frames = [scene.rgb for scene in scenes]
    pairs = [(scene.rgb, scene.depth) for scene in scenes]
    if args.model:
        ours = NetworkSegmenter.load(args.model)
    else:
        encoder = PatchEncoder(VIT_CONFIGS[args.arch])
        area_classes = np.ones(12, dtype=bool)
        area_classes[0] = False
        ours = NetworkSegmenter(
            "ours",
            encoder,
            Decoder(encoder.config.embed_dim, 12),
            area_classes,
            SegmenterConfig(threshold=0.0, roi=(32, 64, 320, 320), working_size=(320, 320)),
        )
    felzenszwalb = FelzenszwalbSegmenter()
    functions = [lambda i: ours.segment(*pairs[i]), lambda i: felzenszwalb.segment(frames[i])]
    labels = ["ours (encoder + decoder + votes)", "felzenszwalb k=500"]

    def variant(**change) -> NetworkSegmenter:
        # the same weights and settings but ``change`` (a second module, one set of weights)
        return NetworkSegmenter(
            "ours",
            ours.encoder,
            ours.decoder,
            ours.area_classes,
            dataclasses.replace(ours.config, **change),
            ours.cloth_classes,
        ).eval()

    if args.piece_off:
        if ours.config.fragment_piece_px is None:
            parser.error("--piece-off needs a --model whose piece test is on (fragment_piece_px)")
        plain = variant(fragment_piece_px=None)
        functions.append(lambda i: plain.segment(*pairs[i]))
        labels.append("ours, piece test off")
    if args.between_px is not None:
        between = variant(fragment_between_px=args.between_px)
        functions.append(lambda i: between.segment(*pairs[i]))
        labels.append(f"ours, fragment_between_px {args.between_px}")
    if args.period_delta_e is not None:
        period = variant(fragment_period_delta_e=args.period_delta_e)
        functions.append(lambda i: period.segment(*pairs[i]))
        labels.append(f"ours, fragment_period_delta_e {args.period_delta_e:g}")
    print(
        f"{len(pairs)} frames 640x480 x {args.rounds} rounds, torch threads {args.threads}, "
        f"encoder {ours.encoder!r}"
    )
    if args.model:
        print(
            f"fragment_piece_px {ours.config.fragment_piece_px}, "
            f"fragment_between_px {ours.config.fragment_between_px}"
        )
    load = os.getloadavg()[0]
    timed = _times(functions, len(pairs), args.rounds)
    print(f"load average (1 min) {load:.1f} before, {os.getloadavg()[0]:.1f} after the timing")
    for label, ms in zip(labels, timed, strict=True):
        print(_line(label, ms))
    ours_ms, felz_ms = timed[:2]
    for label, k in (("wall", 0), ("CPU", 1)):
        ratio = np.median(ours_ms[k]) / np.median(felz_ms[k])
        print(f"ratio ours / felzenszwalb ({label}, median): {ratio:.2f}")
    for label, ms in zip(labels[2:], timed[2:], strict=True):
        ratio = np.median(ms[1]) / np.median(ours_ms[1])
        print(f"ratio {label} / ours (CPU, median): {ratio:.2f}")
    for label, ms in [(labels[0], ours_ms), *zip(labels[2:], timed[2:], strict=True)]:
        verdict = "PASS" if np.median(ms[1]) <= 200.0 else "short"
        print(f"goal <= 200 ms per 640x480 frame (CPU time, median), {label}: {verdict}")
    found = [ours.segment(*pair) for pair in pairs]
    wall, cpu = [], []
    for scene, segmentation in zip(scenes, found, strict=True):
        start, start_cpu = time.perf_counter(), time.process_time()
        areas = area_graphs(segmentation, scene.depth)
        per_area = 1e3 / max(len(areas), 1)
        wall.append((time.perf_counter() - start) * per_area)
        cpu.append((time.process_time() - start_cpu) * per_area)
    print(_line("graphs per area (ours' areas)", (np.asarray(wall), np.asarray(cpu))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
