"""Contrastive losses against hand-written formulas."""

import math

import pytest
import torch

from graphcloth.learn.losses import local_global_jsd, nt_xent, symmetric_local_global_jsd


def softplus(v: float) -> float:
    return math.log1p(math.exp(v))


def test_local_global_jsd_by_hand():
    nodes = torch.tensor([[1.0, 0.0], [0.5, 0.5], [0.0, 2.0]])
    graphs = torch.tensor([[1.0, 1.0], [-1.0, 0.5]])
    batch = torch.tensor([0, 0, 1])
    scores = [[1.0, -1.0], [1.0, -0.25], [2.0, 1.0]]
    positives = [scores[0][0], scores[1][0], scores[2][1]]
    negatives = [scores[0][1], scores[1][1], scores[2][0]]
    e_pos = sum(math.log(2) - softplus(-s) for s in positives) / 3
    e_neg = sum(softplus(-s) + s - math.log(2) for s in negatives) / 3
    assert float(local_global_jsd(nodes, graphs, batch)) == pytest.approx(e_neg - e_pos, abs=1e-6)
    both = symmetric_local_global_jsd(nodes, graphs, nodes, graphs, batch)
    assert float(both) == pytest.approx(2 * (e_neg - e_pos), abs=1e-6)


def test_local_global_needs_negatives():
    with pytest.raises(ValueError, match="at least 2 graphs"):
        local_global_jsd(torch.ones(3, 2), torch.ones(1, 2), torch.zeros(3, dtype=torch.long))


def test_nt_xent_by_hand():
    generator = torch.Generator().manual_seed(0)
    z_a = torch.randn(3, 4, generator=generator)
    z_b = torch.randn(3, 4, generator=generator)
    z = torch.nn.functional.normalize(torch.cat([z_a, z_b]), dim=1).tolist()
    tau = 0.5
    total = 0.0
    for i in range(6):
        partner = (i + 3) % 6
        sims = [sum(a * b for a, b in zip(z[i], z[j], strict=True)) / tau for j in range(6)]
        denominator = sum(math.exp(sims[j]) for j in range(6) if j != i)
        total += -math.log(math.exp(sims[partner]) / denominator)
    assert float(nt_xent(z_a, z_b, temperature=tau)) == pytest.approx(total / 6, abs=1e-5)
    # Identical views of distinct samples score better than unrelated views.
    assert float(nt_xent(z_a, z_a, temperature=tau)) < float(nt_xent(z_a, z_b, temperature=tau))
