"""Fold plans with neither up nor category given; orientation and category figures.

On held-out garments (seeds from 100000; the classifier was trained on seed 0's stream) at
uniformly random rotations, half of them back side up, and in the real states of
:mod:`graphcloth.garments.states`, this prints for short sleeve tops, long sleeve tops,
trousers, shorts and towels the share of plans whose every pick lies within 0.2 sqrt(area)
of its keypoint, the orientation error (median, p90) and the category top-1; then category
top-1 over every category and state, by the mask classifier and by the SimCLR encoder
classifier side by side; then the time of the frame estimate beside scikit-image's
``skeletonize`` + skan's graph on the same masks, one BLAS thread. The photograph mask's IoU
under each corruption is ``benchmarks/bench_masks.py``'s.

Run: ``python benchmarks/bench_orientation.py [--quick] [--n N] [--plans-only]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import skan
import torch
from skimage.morphology import skeletonize
from threadpoolctl import threadpool_limits

from graphcloth.category import load_classifier
from graphcloth.frame_evaluation import evaluate_categories, evaluate_frames
from graphcloth.garments.states import LYING_CATEGORIES, STATES, sample_lying_garment
from graphcloth.orientation import estimate_frame


def _table(n: int) -> None:
    print(f"plans with neither up nor category given ({n} held-out garments per row)")
    print(
        f"{'state':15s} {'category':17s} {'plans right':>11s} {'up err med':>10s}"
        f" {'p90':>6s} {'top-1':>6s} {'doubtful':>8s} {'folded':>6s} {'failed':>6s}"
    )
    seeds = range(100_000, 100_000 + n)
    for from_image in (False, True):
        # A ragged outline is a segmentation's mask: it has no image of its own.
        states = tuple(s for s in STATES if s != "ragged_outline") if from_image else STATES
        if from_image:
            print("  ... from the rendered image (mask found by estimate_garment_mask):")
        for row in evaluate_frames(states=states, seeds=seeds, from_image=from_image):
            print(
                f"{row.state:15s} {row.category:17s} {row.plans_right:11.1%}"
                f" {row.orientation_median_deg:9.1f}° {row.orientation_p90_deg:5.1f}°"
                f" {row.category_top1:6.1%} {row.doubtful:8.1%} {row.folded_found:6.1%}"
                f" {row.failed:6d}"
            )


def _categories(n: int) -> None:
    print(f"\ncategory top-1, every category and state ({n} held-out garments per row)")
    print(f"{'state':15s} {'category':20s} {'mask MLP':>8s} {'SimCLR':>7s} {'doubtful':>8s}")
    rows = evaluate_categories(seeds=range(100_000, 100_000 + n))
    for row in rows:
        print(
            f"{row.state:15s} {row.category:20s} {row.mask_top1:8.1%} {row.encoder_top1:7.1%}"
            f" {row.encoder_doubtful:8.1%}"
        )
    for name in ("mask_top1", "encoder_top1"):
        values = [getattr(row, name) for row in rows]
        print(f"  {name:14s} mean {np.mean(values):6.1%}   worst row {min(values):6.1%}")


def _timing(n: int) -> None:
    classifier = load_classifier()
    print(f"\nframe estimate beside skeletonize + skan on the same masks ({n} masks, 640x480)")
    ours, peer = [], []
    for seed in range(n):
        category = LYING_CATEGORIES[seed % len(LYING_CATEGORIES)]
        mask = sample_lying_garment(category, rng=seed, image_size=(640, 480)).garment.mask
        # Thread CPU time: the machine is shared.
        start = time.thread_time()
        estimate_frame(mask, classifier=classifier)
        ours.append(time.thread_time() - start)
        start = time.thread_time()
        skan.summarize(skan.Skeleton(skeletonize(mask)), separator="_")
        peer.append(time.thread_time() - start)
    a, b = np.median(ours) * 1e3, np.median(peer) * 1e3
    print(f"  estimate_frame            median {a:7.2f} ms")
    print(f"  skeletonize + skan graph  median {b:7.2f} ms   (frame / skan = {a / b:.2f})")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="10 garments per row")
    parser.add_argument("--n", type=int, default=None, help="garments per row (default 100)")
    parser.add_argument(
        "--plans-only", action="store_true", help="only the plans table (seeds from 100000)"
    )
    args = parser.parse_args(argv)
    n = args.n if args.n is not None else 10 if args.quick else 100
    if n < 1:
        parser.error(f"--n must be at least 1, got {n}")
    # One BLAS thread, as the other benchmarks use one torch thread: the classifier's small
    # matrix products only lose to thread start-up, badly so on a busy machine.
    torch.set_num_threads(1)
    with threadpool_limits(1):
        _table(n)
        if args.plans_only:
            return 0
        _categories(n // 2)
        _timing(max(n // 5, 5))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
