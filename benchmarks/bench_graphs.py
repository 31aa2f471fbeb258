"""Image -> mask -> skeleton graph -> fold plan on 640x480 images, against skeletonize + skan.

For synthetic garments of every category at 640x480 (width x height) this times each stage of
two paths (median and p90, ms of thread CPU time, one thread): the whole photograph path
with orientation and category found (:func:`graphcloth.planning.fold_plan_from_image` with
neither up nor category: the photograph mask, the frame, the plan in that frame; the shipped
category classifier read once, as a caller planning on many images does), and the plain path with up
and category given (the plain mask, the skeleton, :func:`planners.task.fold_plan`); and, on
the same masks, scikit-image's ``skeletonize`` followed by skan's ``Skeleton`` +
``summarize`` -- the usual skeleton-graph route -- and prints both ratios. Faithfulness of
both graphs is measured the same way: the share of the garment's
extremity keypoints (sleeve ends, hem corners, leg ends, toe) with a leaf within 15% of the
square root of the garment area, and the number of leaves near no keypoint at all (spurs).

Flatten plans: for pairs of garments of one category (two seeds: another shape and pose), the
contour graphs (64 nodes), the error ``e`` and the plan with each node match -- the
order-keeping warp that plans use by default against the best cyclic shift that ``e`` uses.

Garments whose plain mask is refused (:class:`~graphcloth.masks.MaskError`: the plain mask
was made for rendered episodes, not every sampled garment) are counted, and left out of the
plain path and the peer; the photograph path still times them.

Run: ``python benchmarks/bench_graphs.py [--quick] [--first-seed N]``: the garment seeds
``N..N+7`` (``N..N+1`` with ``--quick``); 0, the default, gives the tuning seeds 0-7, any
other start a range nobody tuned on (the flatten pairs take ``seed`` and ``seed + 100``).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import skan
from skimage.morphology import skeletonize
from threadpoolctl import threadpool_limits

from graphcloth.category import load_classifier
from graphcloth.framed_fold import plan_in_frame
from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.graphs import GraphError, contour_graph, leaves
from graphcloth.masks import MaskError, garment_mask
from graphcloth.orientation import estimate_frame
from graphcloth.photo_mask import estimate_garment_mask
from graphcloth.planning import fold_plan_from_image, fold_skeleton
from planners.task import PlanError, flatten_error, flatten_plan, fold_plan

EXTREMITIES = ("sleeve_end", "hem_", "leg_end", "toe")


def _stats(samples: list[float]) -> str:
    values = np.asarray(samples) * 1e3
    return f"median {np.median(values):7.2f} ms   p90 {np.percentile(values, 90):7.2f} ms"


def _timed(function, *args, **kwargs):
    # Thread CPU time: the machine is shared, and every stage runs on this one thread.
    start = time.thread_time()
    result = function(*args, **kwargs)
    return result, time.thread_time() - start


def _faithfulness(tips: np.ndarray, keypoints: dict[str, np.ndarray], radius: float):
    """(extremities found, extremities, spur leaves) for leaf positions ``tips`` (K, 2)."""
    if len(tips) == 0:
        return 0, 0, 0
    all_points = np.array(list(keypoints.values()))
    extremity = np.array([p for name, p in keypoints.items() if name.startswith(EXTREMITIES)])
    found = sum(np.min(np.linalg.norm(tips - p, axis=1)) < radius for p in extremity)
    spurs = sum(np.min(np.linalg.norm(all_points - t, axis=1)) >= radius for t in tips)
    return int(found), len(extremity), int(spurs)


def garment_seeds(first_seed: int, quick: bool) -> range:
    """The garment seeds timed: ``first_seed`` and the next 7 (the next 1 when ``quick``)."""
    if first_seed < 0:
        raise ValueError(f"--first-seed must be >= 0, got {first_seed}")
    return range(first_seed, first_seed + (2 if quick else 8))


def _photo_path(image: np.ndarray, classifier) -> tuple[str, tuple[float, ...]] | None:
    """The found category and the photograph path's stage times (s; NaN for the plan stages
    where no plan is made), or ``None`` where no mask or frame comes out at all."""
    try:
        estimate, t_photo = _timed(estimate_garment_mask, image)
        frame, t_frame = _timed(estimate_frame, estimate.mask, classifier=classifier)
    except (MaskError, GraphError):
        return None
    up, found_category = frame.orientation.up, frame.category.category
    try:
        _, t_framed = _timed(plan_in_frame, estimate.mask, found_category, up)
        _, t_whole = _timed(
            fold_plan_from_image, image, accept_doubtful_mask=True, classifier=classifier
        )
    except (MaskError, PlanError, GraphError):
        t_framed = t_whole = float("nan")
    return found_category, (t_photo, t_frame, t_framed, t_whole)


def _plain_path(image: np.ndarray, category: str):
    """(skeleton graph, skan's graph, our stage times, the peer's stage times) on the plain
    mask, or ``None`` where the plain mask is refused or no plain plan is made."""
    try:
        mask, t_mask = _timed(garment_mask, image)
        skeleton, t_skel = _timed(fold_skeleton, mask, category=category)
        _, t_plan = _timed(fold_plan, skeleton)
    except (MaskError, PlanError, GraphError):
        return None
    thin, t_thin = _timed(skeletonize, mask)
    start = time.thread_time()
    graph = skan.Skeleton(thin)
    skan.summarize(graph, separator="_")
    t_skan = time.thread_time() - start
    timings = (t_mask, t_skel, t_plan, t_mask + t_skel + t_plan)
    return skeleton, graph, timings, (t_thin, t_skan, t_thin + t_skan)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 garments per category")
    parser.add_argument(
        "--first-seed",
        type=int,
        default=0,
        help="first garment seed (default 0: the tuning seeds 0-7; another start: held out)",
    )
    args = parser.parse_args(argv)
    seeds = garment_seeds(args.first_seed, args.quick)
    with threadpool_limits(1):
        return _main(seeds)


def _main(seeds: range) -> int:
    found = {
        "photograph mask": [],
        "frame (up, category)": [],
        "plan in the frame": [],
        "whole path (fold_plan_from_image)": [],
    }
    stages = {"mask": [], "skeleton graph": [], "fold plan": [], "whole path": []}
    peer = {"skeletonize": [], "skan Skeleton + summarize": [], "skeletonize + skan": []}
    ours_fit = np.zeros(3, int)
    peer_fit = np.zeros(3, int)
    classifier = load_classifier()
    right_category = failed = refused = 0
    for category in CATEGORIES:
        for seed in seeds:
            garment = sample_garment(category, rng=seed, image_size=(640, 480))
            for _ in range(2):  # the first pass warms caches; keep the second
                photo = _photo_path(garment.image, classifier)
                plain = _plain_path(garment.image, category)
            if photo is None:
                failed += 1
            else:
                found_category, photo_timings = photo
                right_category += found_category == category
                failed += bool(np.isnan(photo_timings[-1]))
                for name, t in zip(found, photo_timings, strict=True):
                    if not np.isnan(t):
                        found[name].append(t)
            if plain is None:
                refused += 1
                continue
            skeleton, graph, timings, peer_timings = plain
            for name, t in zip(stages, timings, strict=True):
                stages[name].append(t)
            for name, t in zip(peer, peer_timings, strict=True):
                peer[name].append(t)
            radius = 0.15 * np.sqrt(garment.mask.sum())
            ours = np.array([skeleton.nodes[n]["pos"] for n in leaves(skeleton)])
            ends = graph.coordinates[graph.degrees == 1][:, ::-1]
            ours_fit += _faithfulness(ours, garment.keypoints, radius)
            peer_fit += _faithfulness(ends, garment.keypoints, radius)
    n_all = len(CATEGORIES) * len(seeds)
    n = len(stages["mask"])
    print(
        f"{n_all} garments ({len(CATEGORIES)} categories, seeds {seeds.start}-{seeds.stop - 1}),"
        " 640x480 images, thread CPU time"
    )
    print(
        f"ours, orientation and category found ({right_category}/{n_all} categories right,"
        f" {failed} without a plan):"
    )
    for name, samples in found.items():
        print(f"  {name:36s} {_stats(samples)}")
    print(
        f"ours, up and category given ({n} garments; {refused} left out: the plain mask"
        " refused, or no plain plan):"
    )
    for name, samples in stages.items():
        print(f"  {name:36s} {_stats(samples)}")
    print("peer (on the plain masks):")
    for name, samples in peer.items():
        print(f"  {name:36s} {_stats(samples)}")
    reference = np.median(peer["skeletonize + skan"])
    whole = np.median(found["whole path (fold_plan_from_image)"])
    print(
        f"ratio: skeletonize + skan alone / our whole path, frame found = {reference / whole:.1f}x"
    )
    given = np.median(stages["whole path"])
    print(
        f"ratio: skeletonize + skan alone / our whole path, frame given = {reference / given:.1f}x"
    )
    for label, fit in (("ours", ours_fit), ("skeletonize + skan", peer_fit)):
        print(
            f"faithfulness {label:20s} extremities with a leaf {fit[0]}/{fit[1]}"
            f" ({fit[0] / fit[1]:.0%}), spur leaves {fit[2]} ({fit[2] / n:.1f} per garment)"
        )
    bench_flatten(seeds)
    return 0


def bench_flatten(seeds: range) -> None:
    """Time contour graphs, the error and flatten plans (warp and shift) on garment pairs."""
    stages = {"contour graphs (both)": [], "flatten_error": [], "plan, warp": [], "plan, shift": []}
    refused = 0
    for category in CATEGORIES:
        for seed in seeds:
            try:
                masks = [
                    garment_mask(sample_garment(category, rng=s, image_size=(640, 480)).image)
                    for s in (seed, seed + 100)
                ]
                for _ in range(2):  # the first pass warms caches; keep the second
                    start = time.thread_time()
                    current, target = (contour_graph(m, n_nodes=64) for m in masks)
                    t_graphs = time.thread_time() - start
                    _, t_error = _timed(flatten_error, current, target)
                    _, t_warp = _timed(flatten_plan, current, target, max_steps=3)
                    _, t_shift = _timed(flatten_plan, current, target, max_steps=3, match="shift")
            except (MaskError, GraphError, PlanError):  # a mask refused, several regions: not timed
                refused += 1
                continue
            for name, t in zip(stages, (t_graphs, t_error, t_warp, t_shift), strict=True):
                stages[name].append(t)
    print(
        f"flatten plans, {len(stages['plan, warp'])} garment pairs, 64-node contours"
        f" ({refused} pairs left out: a mask refused or of several regions):"
    )
    for name, samples in stages.items():
        print(f"  {name:28s} {_stats(samples)}")
    ratio = np.median(stages["plan, warp"]) / np.median(stages["plan, shift"])
    print(f"ratio: plan with the warp / plan with the cyclic shift = {ratio:.1f}x")


if __name__ == "__main__":
    raise SystemExit(main())
