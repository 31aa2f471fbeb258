"""Grasp strategies: accuracy on synthetic ridges at random orientations, and time per area.

Accuracy: depth maps of one Gaussian ridge (a wrinkle) at a uniformly random orientation on a
randomly tilted, noisy surface (seeds 1000.., kept out of the tests and of every default's
choice); a grasp counts as on the wrinkle when it lies within k px of the crest line. The study's
horizontal window is measured beside windows in four orientations (0/45/90/135 deg), each with
the study's plain cosine and with the centred cosine; the highest point and the area's centroid
are peers measured on the same maps.

Time: each strategy on one 200 x 150 px area of a 640 x 480 depth image, beside the chamfer
(distance transform) as the peer.

Grid search (with ``--piles DIR``, a rendered pile dataset, FORMAT.md there): (sigma, D)
fitted on the train split's ground-truth areas, maximising the mean best-window similarity as
the study did; the fitted and the study's (0.25, 0.1) are then scored on the val split.

Run: ``python benchmarks/bench_grasp.py [--quick] [--piles DIR]``.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
from PIL import Image

from graphcloth.grasp import (
    STRATEGIES,
    fit_wrinkle_model,
    grasp_centroid,
    grasp_highest,
    grasp_wrinkles,
)
from graphcloth.grasp.synthetic import synthetic_ridge

FOUR = (0.0, 45.0, 90.0, 135.0)
METHODS = {
    "wrinkles, horizontal, cosine (study)": {"orientations_deg": (0.0,)},
    "wrinkles, horizontal, centred": {"orientations_deg": (0.0,), "centred": True},
    "wrinkles, 4 orientations, cosine": {"orientations_deg": FOUR},
    "wrinkles, 4 orientations, centred": {"orientations_deg": FOUR, "centred": True},
}


def accuracy(n_maps: int, ks: tuple[float, ...] = (2.0, 3.0, 5.0)) -> None:
    print(f"ridges at random orientations: {n_maps} maps of 96 x 96 px (seeds 1000..)")
    rng = np.random.default_rng(1000)
    maps = []
    for seed in range(1000, 1000 + n_maps):
        maps.append(
            synthetic_ridge(
                (96, 96),
                angle_deg=float(rng.uniform(0.0, 180.0)),
                width_px=float(rng.uniform(2.0, 5.0)),
                height=float(rng.uniform(0.01, 0.03)),
                tilt=float(rng.uniform(-3e-4, 3e-4)),
                noise=0.0005,
                rng=seed,
            )
        )
    area = np.ones((96, 96), bool)
    methods = {name: (grasp_wrinkles, options) for name, options in METHODS.items()}
    methods["highest point"] = (grasp_highest, {})
    methods["centroid"] = (grasp_centroid, {})
    header = "  ".join(f"<= {k:g} px" for k in ks)
    bins = ((0, 30), (30, 60), (60, 90))
    by_angle = "  ".join(f"{lo:>2}-{hi:<2} deg" for lo, hi in bins)
    print(f"  {'method':<38} {header}   median   <= {ks[0]:g} px by crest angle from horizontal")
    print(f"  {'':<38} {'':<{len(header)}}   px       {by_angle}")
    # A crest's angle from the horizontal, 0..90 deg: near 0 a horizontal window sees no bump.
    from_horizontal = np.array([min(r.angle_deg % 180, 180 - r.angle_deg % 180) for r in maps])
    for name, (function, options) in methods.items():
        distances = np.array(
            [r.distance_to_crest(function(area, r.depth, **options).best.xy) for r in maps]
        )
        shares = "  ".join(f"{np.mean(distances <= k):7.1%}" for k in ks)
        per_bin = "  ".join(
            f"{np.mean(distances[(from_horizontal >= lo) & (from_horizontal < hi)] <= ks[0]):9.0%}"
            for lo, hi in bins
        )
        print(f"  {name:<38} {shares}   {np.median(distances):5.1f}   {per_bin}")


def timing(repeats: int) -> None:
    rng = np.random.default_rng(7)
    depth = (1.0 + 0.002 * rng.standard_normal((480, 640))).astype(np.float32)
    ridge = synthetic_ridge((150, 200), angle_deg=70.0, rng=7).depth - 1.0
    depth[150:300, 200:400] += ridge
    area = np.zeros((480, 640), bool)
    area[150:300, 200:400] = True
    print(f"time per area: 200 x 150 px area in a 640 x 480 depth image, {repeats} repeats")
    medians = {}
    for name, function in {**STRATEGIES, "wrinkles, 4 orientations": grasp_wrinkles}.items():
        options = {"orientations_deg": FOUR} if name == "wrinkles, 4 orientations" else {}
        if name == "filter_chain":
            options = {"edge_margin": 0.1}
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            function(area, depth, **options)
            times.append(time.perf_counter() - start)
        medians[name] = 1e3 * float(np.median(times))
    for name, ms in medians.items():
        print(f"  {name:<28} median {ms:8.2f} ms   x{ms / medians['chamfer']:6.2f} of chamfer")


def _pile_areas(root: Path, split: str, min_pixels: int) -> tuple[list, list]:
    manifest = json.loads((root / "manifest.json").read_text())
    depths, areas = [], []
    for entry in manifest["entries"]:
        if entry["split"] != split:
            continue
        folder = root / entry["path"]
        depth = np.load(folder / "depth.npy")
        labels = np.asarray(Image.open(folder / "labels.png"))
        for k in np.unique(labels[labels > 0]):
            if np.sum(labels == k) >= min_pixels:
                depths.append(depth)
                areas.append(labels == k)
    return depths, areas


def grid_search(root: Path, min_pixels: int = 200) -> None:
    train_depths, train_areas = _pile_areas(root, "train", min_pixels)
    val_depths, val_areas = _pile_areas(root, "val", min_pixels)
    print(f"grid search on {root}: {len(train_areas)} train areas, {len(val_areas)} val areas")
    for centred in (False, True):
        fit = fit_wrinkle_model(train_depths, train_areas, centred=centred)
        print(
            f"  {'centred' if centred else 'cosine (study)'}: best sigma={fit.sigma}, D={fit.step}"
            f" ({fit.areas_used} areas with a window)"
        )
        print(
            f"    mean similarity: rows sigma {fit.sigmas.tolist()}, columns D {fit.steps.tolist()}"
        )
        for row in fit.mean_similarity:
            print("     " + " ".join(f"{value:.4f}" for value in row))
        for name, (sigma, step) in {"fitted": (fit.sigma, fit.step), "study": (0.25, 0.1)}.items():
            val = fit_wrinkle_model(
                val_depths, val_areas, sigmas=(sigma,), steps=(step,), centred=centred
            )
            print(
                f"    val mean similarity, {name} ({sigma}, {step}): "
                f"{val.mean_similarity[0, 0]:.4f}"
            )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few maps and repeats")
    parser.add_argument("--piles", type=Path, help="pile dataset: run the (sigma, D) search")
    args = parser.parse_args(argv)
    if args.piles is not None:
        grid_search(args.piles)
    accuracy(40 if args.quick else 200)
    timing(3 if args.quick else 10)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
