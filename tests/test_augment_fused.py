"""The fused CPU kernels (graphcloth.augment.fused) give exactly the torch path's results."""

import numpy as np
import pytest
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment import HorizontalFlip, PerturbNodes, VerticalFlip, fused
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.graphs import contour_graph, skeleton_graph, to_pyg


def garment_graphs(kind: str, seed: int) -> list[Data]:
    """Six graphs of ``kind`` from random garments, on two image sizes and, for contours,
    three node counts."""
    rng = np.random.default_rng(seed)
    graphs = []
    for i in range(6):
        category = REP_FASHION_CATEGORIES[int(rng.integers(len(REP_FASHION_CATEGORIES)))]
        size = (160, 160) if i % 2 else (200, 120)
        mask = sample_garment(category, rng=int(rng.integers(2**31)), image_size=size).mask
        if kind == "contour":
            graph = contour_graph(mask, n_nodes=(24, 32, 40)[i % 3], category=category)
        else:
            graph = skeleton_graph(mask, category=category)
        data = to_pyg(graph)
        if kind == "bare skeleton":
            del data.path_points, data.path_sizes
        graphs.append(data)
    return graphs


@pytest.fixture(scope="module", params=["contour", "skeleton", "bare skeleton"])
def graphs(request):
    return garment_graphs(request.param, seed=len(request.param))


def both_paths(make, data: Data, monkeypatch) -> tuple[Data, Data]:
    """``make()`` applied to ``data`` with the fused kernels and with the torch path."""
    monkeypatch.setattr(fused, "ENABLED", True)
    kernel = make()(data)
    monkeypatch.setattr(fused, "ENABLED", False)
    reference = make()(data)
    return kernel, reference


def assert_identical(a: Data, b: Data) -> None:
    assert sorted(a.keys()) == sorted(b.keys())
    if isinstance(a, Batch):
        # The slice tables too: they tell the graphs apart in to_data_list.
        for table in ("_slice_dict", "_inc_dict"):
            left, right = getattr(a, table), getattr(b, table)
            assert sorted(left) == sorted(right), table
            for key, value in left.items():
                assert (value is None) == (right[key] is None), key
                assert value is None or torch.equal(value, right[key]), (table, key)
    for key in a.keys():
        if isinstance(a[key], torch.Tensor):
            assert a[key].dtype == b[key].dtype, key
            assert torch.equal(a[key], b[key]), key
        else:
            assert a[key] == b[key], key


def random_batch(graphs: list[Data], seed: int, dtype: torch.dtype) -> Batch:
    """A random subset of ``graphs`` in random order, positions in ``dtype``."""
    rng = np.random.default_rng(seed)
    chosen = rng.permutation(len(graphs))[: int(rng.integers(3, len(graphs) + 1))]
    members = []
    for i in chosen:
        graph = graphs[i].clone()
        graph.pos = graph.pos.to(dtype)
        members.append(graph)
    return Batch.from_data_list(members)


@pytest.mark.parametrize("flip", [HorizontalFlip, VerticalFlip])
@pytest.mark.parametrize("p", [0.3, 0.5, 1.0])
@pytest.mark.parametrize("seed", range(3))
def test_fused_flip_equals_the_torch_path(graphs, flip, p, seed, monkeypatch):
    dtype = torch.float64 if seed == 2 else torch.float32
    batch = random_batch(graphs, seed, dtype)
    make = lambda: flip(p, rng=seed) if p < 1 else flip()  # noqa: E731
    kernel, reference = both_paths(make, batch, monkeypatch)
    assert_identical(kernel, reference)
    if p == 1:
        assert not torch.equal(kernel.pos, batch.pos)
    # A lone graph, and a graph without x, take the same kernel.
    lone = graphs[seed].clone()
    del lone.x
    assert_identical(*both_paths(make, lone, monkeypatch))
    assert_identical(*both_paths(make, graphs[seed], monkeypatch))


@pytest.mark.parametrize("symmetric", [True, False])
@pytest.mark.parametrize("seed", range(3))
def test_fused_perturbation_equals_the_torch_path(graphs, symmetric, seed, monkeypatch):
    dtype = torch.float64 if seed == 2 else torch.float32
    batch = random_batch(graphs, seed, dtype)
    make = lambda: PerturbNodes(rng=seed, symmetric=symmetric)  # noqa: E731
    kernel, reference = both_paths(make, batch, monkeypatch)
    assert_identical(kernel, reference)
    assert not torch.equal(kernel.pos, batch.pos)
    # A lone graph; one without x and edge_attr (its lengths are all new).
    assert_identical(*both_paths(make, graphs[seed], monkeypatch))
    bare = graphs[seed].clone()
    del bare.x, bare.edge_attr
    assert_identical(*both_paths(make, bare, monkeypatch))


def test_fused_perturbation_of_some_graphs_equals_the_torch_path(graphs, monkeypatch):
    # Only the graphs a RandomChoice branch picks move: x and lengths kept for the others.
    batch = random_batch(graphs, 5, torch.float32)
    where = torch.tensor([i % 2 == 0 for i in range(batch.num_graphs)])
    make = lambda: lambda data: PerturbNodes(rng=4)._apply(data.clone(), where)  # noqa: E731
    kernel, reference = both_paths(make, batch, monkeypatch)
    assert_identical(kernel, reference)
    moved = ~torch.isclose(kernel.pos, batch.pos).all(dim=1)
    assert moved.any() and not moved[~where[batch.batch]].any()


def test_fused_path_is_taken_only_for_plain_cpu_tensors(graphs):
    pos = graphs[0].pos
    assert fused.fused_for(pos) == fused.ENABLED
    assert not fused.fused_for(pos.clone().requires_grad_())
