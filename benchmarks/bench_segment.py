"""Segmentation inference per 640x480 frame: the reference method beside Felzenszwalb (k = 500).

Times ``segment(rgb, depth)`` of the reference segmenter (ViT patch encoder + CNN decoder,
working at 320x240, classes resized back to 640x480 and cut at depth steps) and of
``FelzenszwalbSegmenter`` on the same frames (stand-in piles rendered at 640x480), with torch on
2 threads, and prints median / p90 and the ratio. The segmenter's weights do not change its
speed, so it is timed untrained unless ``--model`` gives a trained one; ``--arch vit-s16`` times
the full ViT-S/16 encoder. Also the area -> graphs step (contour + skeleton graph per area,
depth on nodes).

Run: ``python benchmarks/bench_segment.py [--quick] [--model M.safetensors] [--arch vit-s16]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from graphcloth.segment.areas import area_graphs
from graphcloth.segment.decoder import Decoder
from graphcloth.segment.encoder import VIT_CONFIGS, PatchEncoder
from graphcloth.segment.methods import FelzenszwalbSegmenter, NetworkSegmenter, SegmenterConfig
from graphcloth.segment.synthetic import synthetic_pile


def _times(function, frames: list) -> np.ndarray:
    function(frames[0])  # warm-up (allocations, first-call set-up)
    samples = []
    for frame in frames:
        start = time.perf_counter()
        function(frame)
        samples.append(time.perf_counter() - start)
    return np.asarray(samples) * 1e3


def _line(name: str, ms: np.ndarray) -> str:
    return f"{name:28s} median {np.median(ms):7.1f} ms   p90 {np.percentile(ms, 90):7.1f} ms"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 frames instead of 16")
    parser.add_argument("--model", default=None, help="trained segmenter (.safetensors)")
    parser.add_argument("--arch", choices=tuple(VIT_CONFIGS), default="quick")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    n = 4 if args.quick else 16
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
            SegmenterConfig(threshold=0.0),
        )
    felzenszwalb = FelzenszwalbSegmenter()
    print(f"{n} frames 640x480, torch threads {args.threads}, encoder {ours.encoder!r}")
    ours_ms = _times(lambda pair: ours.segment(*pair), pairs)
    felz_ms = _times(felzenszwalb.segment, frames)
    print(_line("ours (encoder + decoder)", ours_ms))
    print(_line("felzenszwalb k=500", felz_ms))
    print(f"ratio ours / felzenszwalb (median): {np.median(ours_ms) / np.median(felz_ms):.2f}")
    found = [felzenszwalb.segment(frame) for frame in frames]
    graphs_ms = []
    for scene, segmentation in zip(scenes, found, strict=True):
        start = time.perf_counter()
        areas = area_graphs(segmentation, scene.depth)
        graphs_ms.append((time.perf_counter() - start) * 1e3 / max(len(areas), 1))
    print(_line("graphs per area", np.asarray(graphs_ms)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
