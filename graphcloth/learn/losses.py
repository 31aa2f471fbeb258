"""Contrastive losses: MVGRL's local-global Jensen-Shannon estimator and SimCLR's NT-Xent."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from robots.checks import ArgumentValueError

LOG2 = math.log(2.0)


def local_global_jsd(
    node_repr: torch.Tensor, graph_repr: torch.Tensor, batch: torch.Tensor
) -> torch.Tensor:
    """Jensen-Shannon MI lower bound between nodes and graphs, as a loss (lower is better).

    Positive pairs are (node, its own graph), negatives (node, every other graph of the batch):
    ``loss = E_neg[softplus(-s) + s - log 2] - E_pos[log 2 - softplus(-s)]`` with ``s`` the dot
    products; each expectation is a mean over its pairs.

    Parameters
    ----------
    node_repr : Tensor (N, D)
    graph_repr : Tensor (B, D), B >= 2
    batch : Tensor long (N,)
        Graph index of each node.
    """
    num_graphs = graph_repr.shape[0]
    if num_graphs < 2:
        raise ArgumentValueError(
            "the local-global loss needs at least 2 graphs per batch (negatives)"
        )
    scores = node_repr @ graph_repr.t()
    num_nodes = scores.shape[0]
    # softplus(-s) + s = softplus(s), so the negative term summed over every (node, graph) pair
    # is one softplus over the score matrix minus the positive pairs' share: no (N, B) masks.
    positive = scores.gather(1, batch[:, None]).squeeze(1)
    softplus_positive = F.softplus(positive)
    expected_positive = LOG2 - (softplus_positive - positive).mean()
    negative_sum = F.softplus(scores).sum() - softplus_positive.sum()
    expected_negative = negative_sum / (num_nodes * (num_graphs - 1)) - LOG2
    return expected_negative - expected_positive


def symmetric_local_global_jsd(
    nodes_a: torch.Tensor,
    graphs_a: torch.Tensor,
    nodes_b: torch.Tensor,
    graphs_b: torch.Tensor,
    batch: torch.Tensor,
) -> torch.Tensor:
    """MVGRL's cross-view loss: nodes of view a against graphs of view b, and vice versa."""
    return local_global_jsd(nodes_a, graphs_b, batch) + local_global_jsd(nodes_b, graphs_a, batch)


def nt_xent(z_a: torch.Tensor, z_b: torch.Tensor, *, temperature: float = 0.5) -> torch.Tensor:
    """Normalised temperature-scaled cross entropy (SimCLR) over 2B views.

    ``z_a[i]`` and ``z_b[i]`` are two views of sample ``i``; every other view is a negative.
    """
    if z_a.shape != z_b.shape or z_a.shape[0] < 2:
        raise ArgumentValueError("NT-Xent needs two (B, D) view batches with B >= 2")
    if not temperature > 0:
        raise ArgumentValueError(f"temperature must be positive, got {temperature}")
    z = F.normalize(torch.cat([z_a, z_b]), dim=1)
    similarity = z @ z.t() / temperature
    similarity.fill_diagonal_(float("-inf"))
    size = z_a.shape[0]
    targets = torch.cat([torch.arange(size, 2 * size), torch.arange(size)]).to(z.device)
    return F.cross_entropy(similarity, targets)
