"""Learning benchmarks.

1. Diffusion precompute per graph: graphcloth's exact PPR (stacked Cholesky inverses) against
   PyTorch Geometric's ``GDC`` (exact) and a per-graph dense inverse, on garment contour graphs
   of 30-150 nodes, with the correctness of each against the dense inverse.
2. MVGRL epoch time: graphcloth's sparse batching against a dense padded-batch implementation
   in the style of the original MVGRL code (every graph padded to the largest, ``bmm``).

Run: ``python benchmarks/bench_learning.py [--quick]``.
"""

from __future__ import annotations

import argparse
import os
import time

# Every peer runs on one thread: numpy's BLAS pool would otherwise oversubscribe the 2 cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn
from torch_geometric.transforms import GDC

from graphcloth.augment import PPRDiffusion, adjacency_matrix, top_k_sparsify
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.graphs import contour_graph, to_pyg
from graphcloth.learn.losses import LOG2
from graphcloth.learn.mvgrl_training import MVGRLConfig, graph_views, train_mvgrl
from graphcloth.learn.views import ViewSpec

ALPHA, TOP_K = 0.2, 16


def contour_graphs(count: int, *, rng: int) -> list:
    """Garment contour graphs with node counts drawn in 30..150 (64 always included)."""
    rng = np.random.default_rng(rng)
    sizes = rng.integers(30, 151, size=count)
    sizes[: max(1, count // 50)] = 64
    graphs = []
    for i, size in enumerate(sizes):
        category = REP_FASHION_CATEGORIES[i % len(REP_FASHION_CATEGORIES)]
        mask = sample_garment(category, rng=int(rng.integers(2**31)), image_size=(160, 160)).mask
        graphs.append(to_pyg(contour_graph(mask, n_nodes=int(size), category=category)))
    return graphs


def dense_inverse_ppr(graph) -> np.ndarray:
    """Peer: one graph, ``a (I - (1 - a) D^-1/2 A D^-1/2)^-1`` by a numpy dense inverse, top-k."""
    adjacency = adjacency_matrix(graph.edge_index.numpy(), int(graph.num_nodes))
    inv_sqrt = 1.0 / np.sqrt(adjacency.sum(1))
    transition = inv_sqrt[:, None] * adjacency * inv_sqrt[None, :]
    inverse = ALPHA * np.linalg.inv(np.eye(len(adjacency)) - (1 - ALPHA) * transition)
    return top_k_sparsify(inverse, TOP_K)  # row i: what node i receives, as in our transform


def exact_ppr(graph) -> np.ndarray:
    adjacency = adjacency_matrix(graph.edge_index.numpy(), int(graph.num_nodes))
    inv_sqrt = 1.0 / np.sqrt(adjacency.sum(1))
    transition = inv_sqrt[:, None] * adjacency * inv_sqrt[None, :]
    return ALPHA * np.linalg.inv(np.eye(len(adjacency)) - (1 - ALPHA) * transition)


def kept_error(diffused, graph) -> float:
    """Largest error of the kept entries against the exact matrix (inf if a row does not keep
    k entries); rings have tied PPR values, so kept sets may differ among ties."""
    dense = as_dense(diffused)
    kept = dense != 0
    if not np.all(kept.sum(1) == min(TOP_K, len(dense))):
        return float("inf")
    return float(np.abs(dense[kept] - exact_ppr(graph)[kept]).max())


def as_dense(graph) -> np.ndarray:
    dense = np.zeros((graph.num_nodes, graph.num_nodes))
    dense[graph.edge_index[1].numpy(), graph.edge_index[0].numpy()] = graph.edge_weight.numpy()
    return dense


def without_lengths(graph):
    """A copy of ``graph`` without its edge lengths (``edge_attr``)."""
    copy = graph.clone()
    del copy.edge_attr
    return copy


def bench_diffusion(graphs: list) -> None:
    n = len(graphs)
    print(
        f"== diffusion precompute: {n} contour graphs, "
        f"{min(g.num_nodes for g in graphs)}-{max(g.num_nodes for g in graphs)} nodes"
    )
    ours = PPRDiffusion(ALPHA, top_k=TOP_K)
    start = time.perf_counter()
    batched = ours.diffuse_many(graphs)
    ours_ms = (time.perf_counter() - start) * 1e3 / n
    start = time.perf_counter()
    single = [ours(g) for g in graphs]
    ours_single_ms = (time.perf_counter() - start) * 1e3 / n
    start = time.perf_counter()
    reference = [dense_inverse_ppr(g) for g in graphs]
    dense_ms = (time.perf_counter() - start) * 1e3 / n
    error = max(kept_error(b, g) for b, g in zip(batched, graphs, strict=True))
    error_single = max(kept_error(s, g) for s, g in zip(single, graphs, strict=True))
    error_dense = max(
        float(np.abs(r[r != 0] - exact_ppr(g)[r != 0]).max())
        for r, g in zip(reference, graphs, strict=True)
    )
    # GDC reads edge_attr as edge weights; ours diffuses the unweighted adjacency (edge_attr
    # holds lengths in pixels), so the peer gets the graphs without it.
    peer_graphs = [without_lengths(g) for g in graphs]
    gdc_exact = GDC(
        diffusion_kwargs={"method": "ppr", "alpha": ALPHA},
        sparsification_kwargs={"method": "topk", "k": TOP_K, "dim": 0},
        exact=True,
    )
    start = time.perf_counter()
    for g in peer_graphs:
        gdc_exact(g.clone())
    gdc_ms = (time.perf_counter() - start) * 1e3 / n
    gdc_default = GDC(exact=True)
    failures, failed_sizes = 0, set()
    start = time.perf_counter()
    for g in peer_graphs:
        try:
            gdc_default(g.clone())
        except IndexError:
            failures += 1
            failed_sizes.add(int(g.num_nodes))
    gdc_default_ms = (time.perf_counter() - start) * 1e3 / n
    print(f"graphcloth PPRDiffusion.diffuse_many : {ours_ms:7.3f} ms/graph (max |err| {error:.1e})")
    print(
        f"graphcloth PPRDiffusion per graph    : {ours_single_ms:7.3f} ms/graph "
        f"(max |err| {error_single:.1e})"
    )
    print(
        f"dense inverse per graph (peer)       : {dense_ms:7.3f} ms/graph "
        f"(max |err| {error_dense:.1e})"
    )
    print(f"PyG GDC exact, top-k (peer)          : {gdc_ms:7.3f} ms/graph")
    print(
        f"PyG GDC exact, default threshold     : {gdc_default_ms:7.3f} ms/graph, "
        f"IndexError on {failures} graphs (sizes {sorted(failed_sizes)})"
    )
    print(f"ratio GDC / graphcloth batched       : {gdc_ms / ours_ms:6.1f}x  (target >= 3x)")
    print(f"ratio GDC / graphcloth per graph     : {gdc_ms / ours_single_ms:6.1f}x")
    print(f"ratio dense inverse / graphcloth     : {dense_ms / ours_ms:6.1f}x")


class PaddedGCN(nn.Module):
    """Original-style GCN: dense (B, Nmax, Nmax) propagation, sum readout over all Nmax rows."""

    def __init__(self, in_features: int, hidden: int, num_layers: int) -> None:
        super().__init__()
        widths = [in_features] + [hidden] * num_layers
        self.linears = nn.ModuleList(
            nn.Linear(widths[i], widths[i + 1], bias=False) for i in range(num_layers)
        )
        self.biases = nn.ParameterList(nn.Parameter(torch.zeros(hidden)) for _ in range(num_layers))
        self.activations = nn.ModuleList(nn.PReLU() for _ in range(num_layers))

    def forward(self, features, adjacency):
        h, readouts = features, []
        for linear, bias, activation in zip(
            self.linears, self.biases, self.activations, strict=True
        ):
            h = activation(torch.bmm(adjacency, linear(h)) + bias)
            readouts.append(h.sum(1))
        return h, torch.cat(readouts, -1)


class PaddedMVGRL(nn.Module):
    def __init__(self, in_features: int, hidden: int, num_layers: int) -> None:
        super().__init__()
        from graphcloth.learn.gcn import ProjectionMLP

        self.gnn1 = PaddedGCN(in_features, hidden, num_layers)
        self.gnn2 = PaddedGCN(in_features, hidden, num_layers)
        self.mlp1 = ProjectionMLP(hidden, hidden)
        self.mlp2 = ProjectionMLP(num_layers * hidden, hidden)

    def loss(self, features, adjacency, diffusion, node_mask):
        lv1, gv1 = self.gnn1(features, adjacency)
        lv2, gv2 = self.gnn2(features, diffusion)
        lv1, lv2 = self.mlp1(lv1), self.mlp1(lv2)
        gv1, gv2 = self.mlp2(gv1), self.mlp2(gv2)
        return padded_jsd(lv1, gv2, node_mask) + padded_jsd(lv2, gv1, node_mask)


def padded_jsd(nodes, graphs, node_mask):
    """Original-style local-global JSD over all B * Nmax rows, masks by multiplication."""
    batch, nmax, dim = nodes.shape
    flat = nodes.reshape(batch * nmax, dim)
    positive = torch.zeros(batch * nmax, batch)
    positive[torch.arange(batch * nmax), torch.arange(batch).repeat_interleave(nmax)] = 1.0
    scores = flat @ graphs.t()
    e_pos = ((LOG2 - F.softplus(-scores * positive)) * positive).sum() / (batch * nmax)
    negative = 1.0 - positive
    q = scores * negative
    e_neg = ((F.softplus(-q) + q - LOG2) * negative).sum() / (batch * nmax * (batch - 1))
    del node_mask  # the original style counts padded rows too
    return e_neg - e_pos


def padded_tensors(views, graphs):
    """Dense padded features, adjacency, diffusion and node mask, as the original code builds."""
    nmax = max(int(g.num_nodes) for g in graphs)
    count = len(graphs)
    features = torch.zeros(count, nmax, 2)
    adjacency = torch.zeros(count, nmax, nmax)
    diffusion = torch.zeros(count, nmax, nmax)
    mask = torch.zeros(count, nmax)
    for i, g in enumerate(graphs):
        n = int(g.num_nodes)
        single = views.batch([i])
        features[i, :n] = single.x_a
        adjacency[i, :n, :n] = single.propagation_a.to_dense()
        diffusion[i, :n, :n] = single.propagation_b.to_dense()
        mask[i, :n] = 1.0
    return features, adjacency, diffusion, mask


def bench_mvgrl(graphs: list, epochs: int) -> None:
    config = MVGRLConfig(
        epochs=epochs, batch_size=64, hidden=64, num_layers=3, views=ViewSpec("ppr")
    )
    print(f"== MVGRL, {len(graphs)} graphs, {epochs} epochs, batch 64, hidden 64, 3 layers")
    views = graph_views(graphs, config, progress=False)
    start = time.perf_counter()
    trained = train_mvgrl(views, config, rng=0, progress=False)
    sparse_s = (time.perf_counter() - start) / epochs
    features, adjacency, diffusion, mask = padded_tensors(views, graphs)
    torch.manual_seed(0)
    model = PaddedMVGRL(2, 64, 3)
    optimizer = torch.optim.Adam(model.parameters(), lr=config.lr)
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    padded_losses = []
    for _ in range(epochs):
        order = torch.from_numpy(rng.permutation(len(graphs)))
        total = 0.0
        for first in range(0, len(order), 64):
            idx = order[first : first + 64]
            if len(idx) < 2:
                continue
            loss = model.loss(features[idx], adjacency[idx], diffusion[idx], mask[idx])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(idx)
        padded_losses.append(total / len(graphs))
    padded_s = (time.perf_counter() - start) / epochs
    print(
        f"graphcloth sparse batches : {sparse_s:7.3f} s/epoch, final loss {trained.losses[-1]:.4f}"
    )
    print(
        f"dense padded (original)   : {padded_s:7.3f} s/epoch, final loss {padded_losses[-1]:.4f}"
    )
    print(f"ratio padded / sparse     : {padded_s / sparse_s:6.1f}x  (target >= 3x)")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="200 graphs, 2 epochs")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    graphs = contour_graphs(200 if args.quick else 1000, rng=0)
    bench_diffusion(graphs)
    bench_mvgrl(graphs, epochs=2 if args.quick else 5)


if __name__ == "__main__":
    main()
