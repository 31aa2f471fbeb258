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
Also the area -> graphs step (contour + skeleton graph per area, depth on nodes).

Run: ``python benchmarks/bench_segment.py [--quick] [--data DIR] [--model M.safetensors]
[--arch vit-s16] [--threads N]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from graphcloth.segment.areas import area_graphs
from graphcloth.segment.data import load_piles
from graphcloth.segment.decoder import Decoder
from graphcloth.segment.encoder import VIT_CONFIGS, PatchEncoder
from graphcloth.segment.methods import FelzenszwalbSegmenter, NetworkSegmenter, SegmenterConfig
from graphcloth.segment.synthetic import synthetic_pile


def _times(function, frames: list) -> tuple[np.ndarray, np.ndarray]:
    """Wall and process CPU milliseconds per call (CPU: all of the process's threads)."""
    function(frames[0])  # warm-up (allocations, first-call set-up)
    wall, cpu = [], []
    for frame in frames:
        start, start_cpu = time.perf_counter(), time.process_time()
        function(frame)
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return np.asarray(wall) * 1e3, np.asarray(cpu) * 1e3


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
    parser.add_argument("--arch", choices=tuple(VIT_CONFIGS), default="quick")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--data", default=None, help="rendered pile dataset: time its validation frames"
    )
    args = parser.parse_args(argv)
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
    print(f"{n} frames 640x480, torch threads {args.threads}, encoder {ours.encoder!r}")
    ours_ms = _times(lambda pair: ours.segment(*pair), pairs)
    felz_ms = _times(felzenszwalb.segment, frames)
    print(_line("ours (encoder + decoder + votes)", ours_ms))
    print(_line("felzenszwalb k=500", felz_ms))
    for label, k in (("wall", 0), ("CPU", 1)):
        ratio = np.median(ours_ms[k]) / np.median(felz_ms[k])
        print(f"ratio ours / felzenszwalb ({label}, median): {ratio:.2f}")
    verdict = "PASS" if np.median(ours_ms[1]) <= 200.0 else "short"
    print(f"goal <= 200 ms per 640x480 frame (CPU time, median): {verdict}")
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
