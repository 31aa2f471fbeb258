"""Augmentation parameters: diffusion times and sparsification, RandomChoice weights and
branches, Compose members, seeds, and graphs that refer to nodes they do not have."""

from __future__ import annotations

import math

import pytest
import torch
from hypothesis import given
from hypothesis import strategies as st
from test_validation_support import ODD_NUMBERS, ODD_TYPES, PROPERTY, refused_naming, within
from torch_geometric.data import Data

from graphcloth.augment import (
    Compose,
    HeatDiffusion,
    HorizontalFlip,
    LeafDiffusion,
    PPRDiffusion,
    RandomChoice,
)


@given(t=ODD_NUMBERS)
@PROPERTY
def test_heat_time_is_in_range_or_refused(t):
    transform, error = within(HeatDiffusion, t=t)
    if error is not None:
        refused_naming(error, "t")
        return
    graph = Data(edge_index=torch.tensor([[0, 1, 1, 2], [1, 0, 2, 1]]), num_nodes=3)
    out = transform(graph)
    assert torch.isfinite(out.edge_weight).all()


def test_heat_time_inf_is_refused():
    with pytest.raises(ValueError, match="t must be"):
        HeatDiffusion(t=math.inf)


def test_exclusive_sparsifications_are_refused():
    with pytest.raises(ValueError, match="not both"):
        PPRDiffusion(top_k=3, eps=0.1)
    assert PPRDiffusion(eps=0.1).top_k is None and PPRDiffusion().top_k == 16


@given(
    weights=st.one_of(
        st.lists(st.sampled_from([math.nan, -1.0, 0.0, 1.0, math.inf, 2]), min_size=1, max_size=3),
        ODD_TYPES,
    )
)
@PROPERTY
def test_random_choice_weights(weights):
    result, error = within(RandomChoice, [HorizontalFlip(), PPRDiffusion()], rng=0, weights=weights)
    if error is not None:
        refused_naming(error, "weights")
    else:
        assert abs(result.probabilities.sum() - 1) < 1e-9
        assert (result.probabilities >= 0).all()


@pytest.mark.parametrize("member", [1, "flip", None])
def test_compose_and_random_choice_refuse_non_transforms(member):
    with pytest.raises(TypeError, match=r"transforms\[1\]"):
        Compose([HorizontalFlip(), member])
    with pytest.raises(TypeError, match=r"transforms\[1\]"):
        RandomChoice([HorizontalFlip(), member], rng=0)
    with pytest.raises(TypeError, match="list of transforms"):
        Compose(HorizontalFlip())


@pytest.mark.parametrize("rng", [None, 1.5, -1, "3"])
def test_random_transforms_refuse_bad_seeds(rng):
    with pytest.raises((TypeError, ValueError), match="rng"):
        RandomChoice([HorizontalFlip()], rng=rng)


def test_leaf_diffusion_refuses_edges_to_missing_nodes():
    graph = Data(
        pos=torch.zeros(3, 2),
        edge_index=torch.tensor([[0, 1, 1, 5], [1, 0, 5, 1]]),
        node_kind=torch.tensor([0, 1, 0]),
        num_nodes=3,
    )
    with pytest.raises(ValueError, match="node 5"):
        LeafDiffusion()(graph)
    graph.edge_index = torch.tensor([[0, 1, 1, 2], [1, 0, 2, 1]])
    graph.node_kind = torch.tensor([0, 1])
    with pytest.raises(ValueError, match="node_kind"):
        LeafDiffusion()(graph)
    graph.node_kind = torch.tensor([0, 1, 0])
    out = LeafDiffusion()(graph)
    assert int(out.edge_index.max()) < 3 and out.edge_index.shape[1] == 6
