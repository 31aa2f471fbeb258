"""Augmentation benchmarks: graphs per second on whole batches, against PyG's own transforms.

1. Every graphcloth augmentation on batches of 64 and 256 garment graphs (contour graphs of 64
   nodes, and skeleton graphs), applied to the batch at once, beside the same transform applied
   graph by graph through ``to_data_list`` / ``from_data_list`` (what every transform did
   before batching; its cost is per graph, so it stands for "before" in the same run) and
   PyG's ``RandomFlip`` and ``RandomJitter`` on the same batch; skeleton graphs also without
   their edge paths (``path_points``, 38 pixels per node here; a flip toggles their
   ``path_mirror`` flags and a perturbation stores a moved edge's path by its ends,
   :mod:`graphcloth.augment.edges`; MVGRL's views drop them).
2. The share of an MVGRL training step (loss, backward, Adam step on a batch of 64 contour
   graphs) spent in on-the-fly feature augmentation, graph by graph (before) and on the batch
   (after).

Run: ``python benchmarks/bench_augment.py [--quick] [--seeds CONTOUR SKELETON]`` (the garments'
seeds; 0 and 1, the defaults, are the ones the code was tuned on). One thread throughout;
times are the thread's CPU time (the machine may be shared: on an idle one it is the wall
time), the median of rounds of repeated calls, every ratio between figures of the same run.
A feature augmentation's ratios to PyG's ``RandomFlip(p=1)`` (its fused and its torch path)
and to PyG's default ``RandomFlip(0)`` (p = 0.5, which flips the whole batch or nothing: half
its calls only copy the batch) are medians of per-round ratios, the four timed in turn within
each of 15 rounds (:func:`interleaved`); a structure augmentation's speed-up over graph by
graph is the median of per-round ratios too (the two timed in turn within each of 7 rounds).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
import torch
import torch_geometric.transforms as T
from torch_geometric.data import Batch, Data

from graphcloth.augment import (
    Compose,
    HeatDiffusion,
    HorizontalFlip,
    LeafDiffusion,
    PerturbNodes,
    PPRDiffusion,
    RandomChoice,
    VerticalFlip,
    fused,
)
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.graphs import contour_graph, skeleton_graph, to_pyg
from graphcloth.learn.mvgrl_training import MVGRLConfig, mvgrl_model
from graphcloth.learn.views import TwoViewGraphs, ViewSpec


def lengths_in_edge_attr(data: Data) -> Data:
    """Edge lengths in ``edge_attr`` (E, 1), whether ``to_pyg`` writes them there or in
    ``edge_weight``."""
    if "edge_attr" not in data:
        data.edge_attr = data.edge_weight[:, None]
        del data.edge_weight
    return data


def garment_graphs(kind: str, count: int, seed: int) -> list[Data]:
    """``count`` garment graphs of the 9 categories: contour (64 nodes) or skeleton."""
    rng = np.random.default_rng(seed)
    graphs = []
    for i in range(count):
        category = REP_FASHION_CATEGORIES[i % len(REP_FASHION_CATEGORIES)]
        mask = sample_garment(category, rng=int(rng.integers(2**31)), image_size=(160, 160)).mask
        if kind == "contour":
            graph = contour_graph(mask, n_nodes=64, category=category)
        else:
            graph = skeleton_graph(mask, category=category)
        data = lengths_in_edge_attr(to_pyg(graph))
        data.graph_id = torch.tensor([i])
        graphs.append(data)
    return graphs


def without_paths(data: Data) -> Data:
    """A copy of a skeleton graph without its edge paths."""
    bare = data.clone()
    del bare.path_points, bare.path_sizes, bare.path_mirror
    return bare


def seconds_per_call(function, argument, *, repeats: int, rounds: int = 5) -> float:
    """Median over ``rounds`` of the mean CPU time of ``repeats`` calls (the machine is
    shared: the thread's CPU time leaves out the time other processes hold the cores)."""
    function(argument)
    times = []
    for _ in range(rounds):
        start = time.thread_time()
        for _ in range(repeats):
            function(argument)
        times.append((time.thread_time() - start) / repeats)
    return statistics.median(times)


def interleaved(
    functions: list, argument, *, repeats: int, rounds: int
) -> tuple[list[tuple[float, float]], list[list[float]]]:
    """(median seconds per call, median ratio to ``functions[0]``) of each function, timed in
    turn within every round (as :func:`seconds_per_call`), and each function's seconds per
    call of every round: the machine's load moves between rounds, and a ratio of two figures
    taken in the same round moves far less than a ratio of figures taken seconds apart."""
    for function in functions:
        function(argument)
    times = [[] for _ in functions]
    for _ in range(rounds):
        for column, function in zip(times, functions, strict=True):
            start = time.thread_time()
            for _ in range(repeats):
                function(argument)
            column.append((time.thread_time() - start) / repeats)
    summary = [
        (statistics.median(column), interleaved_ratio(times, index, 0))
        for index, column in enumerate(times)
    ]
    return summary, times


def interleaved_ratio(times: list[list[float]], top: int, bottom: int) -> float:
    """Median over the rounds of an :func:`interleaved` run (its ``times``) of the ratio of
    function ``top``'s time to function ``bottom``'s in the same round."""
    return statistics.median(a / b for a, b in zip(times[top], times[bottom], strict=True))


def torch_path(transform):
    """The transform on the torch path (what the CPU ran before the fused kernels)."""

    def call(batch):
        fused.ENABLED = False
        try:
            return transform(batch)
        finally:
            fused.ENABLED = True

    return call


def graph_by_graph(transform):
    """The transform applied to each graph of a batch on its own, then re-batched."""
    return lambda batch: Batch.from_data_list([transform(g) for g in batch.to_data_list()])


def augmentations(kind: str, *, features_only: bool = False) -> list:
    chosen = [
        HorizontalFlip(),
        HorizontalFlip(0.5, rng=1),
        VerticalFlip(0.5, rng=2),
        PerturbNodes(rng=3),
        Compose([PerturbNodes(rng=5), HorizontalFlip(0.5, rng=6)]),
    ]
    if kind == "skeleton without paths" or features_only:
        return chosen
    chosen += [PPRDiffusion(), HeatDiffusion()]
    if kind == "skeleton":
        chosen += [LeafDiffusion(), RandomChoice([LeafDiffusion(), PPRDiffusion()], rng=4)]
    return chosen


def bench_transforms(
    kind: str, graphs: list[Data], size: int, *, quick: bool, features_only: bool = False
) -> None:
    batch = Batch.from_data_list(graphs[:size])
    fast = 10 if quick else 50
    peers = {
        "PyG RandomFlip(0) (p=0.5)": T.RandomFlip(0),
        "PyG RandomFlip(0, p=1)": T.RandomFlip(0, p=1.0),
        "PyG RandomJitter(0.01)": T.RandomJitter(0.01),
    }
    peer = {name: seconds_per_call(peer, batch, repeats=fast * 4) for name, peer in peers.items()}
    flip_half, flip_all, jitter = peer.values()
    print(f"\n{kind} graphs, batch of {size} ({batch.num_nodes} nodes)")
    print(
        f"{'transform':52s} {'batched ms':>10s} {'graphs/s':>9s} {'per-graph ms':>12s} "
        f"{'speed-up':>8s} {'/ Flip p=.5':>11s} {'/ Flip p=1':>10s} {'/ Jitter':>8s}"
    )
    # speed-up: the graph-by-graph path's time over the batched one's, in this run.
    structure_speedups, feature_ratios = [], []
    for name, seconds in peer.items():
        print(f"{name:52s} {seconds * 1e3:10.3f} {size / seconds:9.0f}")
    torch_times = []
    for transform in augmentations(kind, features_only=features_only):
        structure = "Diffusion" in repr(transform) or "Choice" in repr(transform)
        if structure:
            # The batched call and the graph-by-graph one timed in turn in every round (the
            # speed-up the median of per-round ratios, as the feature rows' ratios).
            timed, times = interleaved(
                [graph_by_graph(transform), transform],
                batch,
                repeats=1,
                rounds=3 if quick else 7,
            )
            (single, _), (batched, _) = timed
            speedup = 1.0 / interleaved_ratio(times, 1, 0)
            to_flip = batched / flip_all
        else:
            # PyG's two flips, the fused path and the torch path of the transform timed in
            # turn in every round (ratios to each flip the median of per-round ratios); the
            # first calls are the warm-up (they compile, or load from numba's cache, the fused
            # kernels).
            timed, times = interleaved(
                [
                    peers["PyG RandomFlip(0, p=1)"],
                    transform,
                    torch_path(transform),
                    peers["PyG RandomFlip(0) (p=0.5)"],
                ],
                batch,
                repeats=fast,
                rounds=5 if quick else 15,
            )
            (_, _), (batched, to_flip), (reference, torch_to_flip), _ = timed
            to_half = interleaved_ratio(times, 1, 3)
            torch_times.append(
                (repr(transform), reference, torch_to_flip, batched, to_flip, to_half)
            )
            single = seconds_per_call(graph_by_graph(transform), batch, repeats=1, rounds=3)
            speedup = single / batched
        to_half = batched / flip_half if structure else torch_times[-1][-1]
        print(
            f"{repr(transform)[:52]:52s} {batched * 1e3:10.3f} {size / batched:9.0f} "
            f"{single * 1e3:12.2f} {speedup:7.1f}x {to_half:10.1f}x "
            f"{to_flip:9.1f}x {batched / jitter:7.1f}x"
        )
        if structure:
            structure_speedups.append(speedup)
        else:
            feature_ratios.append((to_half, to_flip))
    print(f"{'fused CPU kernels against the torch path (same run)':52s}")
    for name, reference, torch_to_flip, batched, to_flip, to_half in torch_times:
        print(
            f"  {name[:50]:50s} torch {reference * 1e3:7.3f} ms ({torch_to_flip:5.1f}x "
            f"Flip p=1) -> fused {batched * 1e3:7.3f} ms ({to_flip:5.1f}x p=1, "
            f"{to_half:5.1f}x p=.5)"
        )
    print(
        f"feature augmentations, worst ratio to PyG RandomFlip (goal <= 5x): "
        f"{max(r[0] for r in feature_ratios):.1f}x of p=.5, "
        f"{max(r[1] for r in feature_ratios):.1f}x of p=1"
    )
    if structure_speedups:
        print(
            f"structure augmentations, smallest speed-up over graph by graph (goal >= 10x): "
            f"{min(structure_speedups):.1f}x"
        )


def bench_training_step(graphs: list[Data], *, quick: bool) -> None:
    """Share of an MVGRL step spent in feature augmentation, graph by graph and batched."""
    config = MVGRLConfig(views=ViewSpec(structure="ppr", features=("perturb", "hflip")))
    views = TwoViewGraphs(graphs, config.views, top_k=config.top_k)
    model = mvgrl_model(config, in_features=2, rng=0)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    indices = list(range(min(64, len(graphs))))
    plain = views.batch(indices)
    batch = Batch.from_data_list([views.graphs[i] for i in indices])
    feature = Compose([PerturbNodes(rng=0), HorizontalFlip(0.5, rng=1)])

    def step(pairs) -> None:
        loss = model.loss(pairs)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    def before(_) -> torch.Tensor:
        return torch.cat([feature(views.graphs[i]).x for i in indices])

    def after(_) -> torch.Tensor:
        return feature(batch).x

    repeats = 3 if quick else 10
    step_seconds = seconds_per_call(
        lambda _: step(dataclasses.replace(plain, x_a=after(None))), None, repeats=repeats
    )
    before_seconds = seconds_per_call(before, None, repeats=repeats)
    after_seconds = seconds_per_call(after, None, repeats=repeats * 5)
    collate_seconds = seconds_per_call(
        lambda _: Batch.from_data_list([views.graphs[i] for i in indices]), None, repeats=repeats
    )
    print(f"\nMVGRL step on {len(indices)} contour graphs (PPR view, perturb + hflip features)")
    print(f"training step without augmentation : {step_seconds * 1e3:8.2f} ms")
    for name, seconds in (
        ("graph by graph (before)", before_seconds),
        ("batched (after)", after_seconds),
    ):
        share = seconds / (seconds + step_seconds)
        print(f"augmentation {name:23s}: {seconds * 1e3:8.2f} ms = {share:5.1%} of the step")
    print(f"ratio before / after               : {before_seconds / after_seconds:8.1f}x")
    print(f"(collating the batch once, if not already a Batch: {collate_seconds * 1e3:.2f} ms)")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="batches of 64 only, fewer repeats")
    parser.add_argument(
        "--seeds",
        type=int,
        nargs=2,
        default=(0, 1),
        metavar=("CONTOUR", "SKELETON"),
        help="seeds of the contour and skeleton garments (default 0 1, the tuning ones)",
    )
    parser.add_argument(
        "--features-only",
        action="store_true",
        help="the feature augmentations only (no structure rows, no MVGRL step): a quicker "
        "measurement of the rows the 5x goal is about",
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    sizes = [64] if args.quick else [64, 256]
    print(f"garment seeds: contour {args.seeds[0]}, skeleton {args.seeds[1]}")
    contours = garment_graphs("contour", max(sizes), seed=args.seeds[0])
    skeletons = garment_graphs("skeleton", max(sizes), seed=args.seeds[1])
    bare = [without_paths(graph) for graph in skeletons]
    for size in sizes:
        for kind, graphs in (
            ("contour", contours),
            ("skeleton", skeletons),
            ("skeleton without paths", bare),
        ):
            bench_transforms(kind, graphs, size, quick=args.quick, features_only=args.features_only)
    if not args.features_only:
        bench_training_step(contours, quick=args.quick)


if __name__ == "__main__":
    main()
