"""Photograph-mask IoU under each photographic corruption, per image.

For garments of every category at 160x160 this prints, for each corruption of
:mod:`graphcloth.garments.photo` and for all of them together, the IoU of
:func:`graphcloth.photo_mask.estimate_garment_mask` with the true mask (min, p5, mean, share
>= 0.9 and >= 0.97, share doubtful) and the seeds of the worst images. Held-out seeds
5000-5099 by default; the mask was tuned on seeds 0-39 and 200-299
(``--seeds 0 40``, ``--seeds 200 300``).

Run: ``python benchmarks/bench_masks.py [--quick] [--seeds FIRST STOP]`` (``--quick``: the
first 20 held-out seeds).
"""

from __future__ import annotations

import argparse

import numpy as np

from graphcloth.mask_evaluation import evaluate_masks


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--seeds", nargs=2, type=int, default=(5000, 5100), metavar=("FIRST", "STOP")
    )
    parser.add_argument("--quick", action="store_true", help="the first 20 seeds only")
    parser.add_argument("--kinds", nargs="+", default=None, help="corruptions (default: all)")
    args = parser.parse_args(argv)
    seeds = range(*args.seeds)
    if args.quick:
        seeds = seeds[:20]
    print(f"mask IoU under photographic corruptions, seeds {seeds.start}-{seeds.stop - 1}, 160x160")
    print(
        f"{'corruption':14s} {'min':>6s} {'p5':>6s} {'mean':>6s} {'>=0.9':>6s} {'>=0.97':>6s}"
        f" {'doubtful':>8s}  worst seeds (IoU)"
    )
    kwargs = {} if args.kinds is None else {"kinds": tuple(args.kinds)}
    for scores in evaluate_masks(seeds, **kwargs):
        ious = scores.ious
        worst = np.argsort(ious)[:4]
        listed = " ".join(f"{scores.seeds[i]}({ious[i]:.3f})" for i in worst)
        print(
            f"{scores.kind:14s} {ious.min():6.3f} {np.percentile(ious, 5):6.3f} {ious.mean():6.3f}"
            f" {scores.share_at_least(0.9):6.1%} {scores.share_at_least(0.97):6.1%}"
            f" {scores.doubtful.mean():8.1%}  {listed}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
