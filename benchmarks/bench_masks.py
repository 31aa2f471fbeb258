"""Photograph-mask IoU under each photographic corruption, per image.

For garments of every category at 160x160 (``--size WIDTH HEIGHT``: another size, the
corruptions applied at that size) this prints, for each corruption of
:mod:`graphcloth.garments.photo` and for all of them together, the IoU of
:func:`graphcloth.photo_mask.estimate_garment_mask` with the true mask (min, p5, mean, share
>= 0.9 and >= 0.97, share doubtful) and the seeds of the worst images. Held-out seeds
5000-5099 by default; the mask was tuned on seeds 0-39 and 200-299
(``--seeds 0 40``, ``--seeds 200 300``).

Each table is printed twice in one run: for the distance thresholds alone
(``learned=False``) and for the default (under strong JPEG, where the thresholds' mask is
doubtful or refused, joined with the learned mask network's of :mod:`graphcloth.mask_model`),
with the refusals and the median thread CPU time a mask (ms; torch on one thread);
``--learned-everywhere`` adds the join on every image (``learned=True``: the network's ms a
mask beside the thresholds').

Run: ``python benchmarks/bench_masks.py [--quick] [--seeds FIRST STOP]`` (``--quick``: the
first 20 held-out seeds).

``--plain``: instead, the plain mask of rendered views (:func:`graphcloth.masks.garment_mask`)
on the clean 640x480 renderings of every category's garment ``--seeds`` (default the held-out
9100000-9100039; tuned on 8000000-8000039 and 200-299): how many were refused, refused as
doubtful, and returned wrong without a word (IoU < 0.9), with the worst returned, and the
thread CPU time a call (the fastest of ``--repeats``, default 3).
"""

from __future__ import annotations

import argparse

import numpy as np

from graphcloth.mask_evaluation import evaluate_masks, evaluate_plain_masks


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", nargs=2, type=int, default=None, metavar=("FIRST", "STOP"))
    parser.add_argument("--quick", action="store_true", help="the first 20 seeds only")
    parser.add_argument("--kinds", nargs="+", default=None, help="corruptions (default: all)")
    parser.add_argument("--plain", action="store_true", help="the plain mask of renderings")
    parser.add_argument(
        "--size",
        nargs=2,
        type=int,
        default=(160, 160),
        metavar=("WIDTH", "HEIGHT"),
        help="photographs: the rendering's size, corrupted at that size (default 160 160)",
    )
    parser.add_argument(
        "--learned-everywhere",
        action="store_true",
        help="also the learned mask on every image (learned=True)",
    )
    parser.add_argument(
        "--repeats", type=int, default=3, help="--plain: calls an image, the fastest timed"
    )
    args = parser.parse_args(argv)
    import torch

    # The learned mask's network on one thread (the CPU time a mask is the calling thread's).
    torch.set_num_threads(1)
    default = (9100000, 9100040) if args.plain else (5000, 5100)
    seeds = range(*(default if args.seeds is None else args.seeds))
    if args.quick:
        seeds = seeds[:20]
    if args.plain:
        return _plain(seeds, args.repeats)
    width, height = args.size
    print(
        f"mask IoU under photographic corruptions, seeds {seeds.start}-{seeds.stop - 1},"
        f" {width}x{height}"
    )
    kwargs = {"image_size": (width, height)}
    if args.kinds is not None:
        kwargs["kinds"] = tuple(args.kinds)
    modes = {"thresholds": False, "default": None}
    if args.learned_everywhere:
        modes["learned"] = True
    for name, learned in modes.items():
        print(f"{name}: estimate_garment_mask(learned={learned})")
        print(
            f"{'corruption':14s} {'min':>6s} {'p5':>6s} {'mean':>6s} {'>=0.9':>6s} {'>=0.97':>6s}"
            f" {'doubtful':>8s} {'refused':>7s} {'ms':>6s}  worst seeds (IoU)"
        )
        for scores in evaluate_masks(seeds, learned=learned, **kwargs):
            ious = scores.ious
            worst = np.argsort(ious)[:4]
            listed = " ".join(f"{scores.seeds[i]}({ious[i]:.3f})" for i in worst)
            print(
                f"{scores.kind:14s} {ious.min():6.3f} {np.percentile(ious, 5):6.3f}"
                f" {ious.mean():6.3f} {scores.share_at_least(0.9):6.1%}"
                f" {scores.share_at_least(0.97):6.1%} {scores.doubtful.mean():8.1%}"
                f" {scores.refused.sum():7d} {np.median(scores.cpu_seconds) * 1e3:6.1f}  {listed}"
            )
    return 0


def _plain(seeds: range, repeats: int) -> int:
    """Print the plain mask's refusals, doubts, silent errors and CPU time on ``seeds``."""
    scores = evaluate_plain_masks(seeds, repeats=repeats)
    n = len(scores.outcomes)
    wrong = scores.silently_wrong()
    returned = scores.outcomes == "mask"
    print(
        f"plain mask (garment_mask) on clean 640x480 renderings, seeds {seeds.start}-"
        f"{seeds.stop - 1}, every category ({n} images): refused "
        f"{np.sum(scores.outcomes == 'refused')}, refused as doubtful "
        f"{np.sum(scores.outcomes == 'doubtful')}, silently wrong (IoU < 0.9) {wrong.sum()}"
    )
    ious = scores.ious[returned]
    worst = np.flatnonzero(returned)[np.argsort(ious)[:4]]
    listed = " ".join(
        f"{scores.seeds[i]} {scores.categories[i]} ({scores.ious[i]:.3f})" for i in worst
    )
    print(f"returned masks: IoU min {ious.min():.3f}, mean {ious.mean():.4f}; worst: {listed}")
    cpu = scores.cpu_seconds * 1e3
    print(
        f"CPU a mask (thread time, fastest of {repeats} calls): median {np.median(cpu):.2f} ms,"
        f" mean {cpu.mean():.2f} ms, p99 {np.percentile(cpu, 99):.2f} ms"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
