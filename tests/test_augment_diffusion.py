"""Diffusion augmentations: exactness, sparsification, batches, isolated nodes, bad input."""

import networkx as nx
import numpy as np
import pytest
import scipy.linalg
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment import (
    HeatDiffusion,
    PPRDiffusion,
    adjacency_matrix,
    adjacency_of_graph,
    heat_matrix,
    ppr_matrix,
    sparse_edges,
    threshold_sparsify,
    top_k_edges,
    top_k_sparsify,
)


def random_graph(num_nodes: int, seed: int, *, isolated: int = 0) -> Data:
    """A connected random graph plus ``isolated`` nodes without edges, in the graphs' format."""
    graph = nx.connected_watts_strogatz_graph(num_nodes, 4, 0.3, seed=seed)
    pairs = sorted((min(u, v), max(u, v)) for u, v in graph.edges)
    directed = sorted(pairs + [(v, u) for u, v in pairs])
    total = num_nodes + isolated
    pos = torch.from_numpy(np.random.default_rng(seed).uniform(0, 160, (total, 2))).float()
    return Data(
        x=pos / 160.0,
        pos=pos,
        edge_index=torch.tensor(directed).t().contiguous(),
        edge_attr=torch.ones(len(directed), 1),
        node_kind=torch.full((total,), 3),
        image_size=torch.tensor([[160, 160]]),
        graph_kind="contour",
        num_nodes=total,
    )


def dense_from_edges(data: Data) -> np.ndarray:
    dense = np.zeros((data.num_nodes, data.num_nodes))
    source, target = data.edge_index.numpy()
    dense[target, source] = data.edge_weight.numpy()
    return dense


def normalised(adjacency: np.ndarray) -> np.ndarray:
    degree = adjacency.sum(1)
    inv = np.where(degree > 0, 1 / np.sqrt(np.where(degree > 0, degree, 1)), 0)
    return inv[:, None] * adjacency * inv[None, :]


@pytest.mark.parametrize("num_nodes", [5, 63, 64, 65, 150])
def test_ppr_equals_dense_inverse_on_every_size(num_nodes):
    adjacency = adjacency_matrix(random_graph(num_nodes, num_nodes).edge_index.numpy(), num_nodes)
    expected = 0.2 * np.linalg.inv(np.eye(num_nodes) - 0.8 * normalised(adjacency))
    np.testing.assert_allclose(ppr_matrix(adjacency, 0.2), expected, atol=1e-10)


def test_ppr_rows_behave_as_pagerank():
    adjacency = adjacency_matrix(random_graph(30, 1).edge_index.numpy(), 30)
    degree = adjacency.sum(1)
    # The random-walk form D^-1/2 S D^1/2 is a PPR matrix: stochastic rows, mass >= alpha at home.
    walk = ppr_matrix(adjacency, 0.15) * np.sqrt(degree)[None, :] / np.sqrt(degree)[:, None]
    np.testing.assert_allclose(walk.sum(1), 1.0, atol=1e-10)
    assert walk.min() > 0
    assert np.all(np.diag(walk) >= 0.15)
    np.testing.assert_allclose(
        walk, 0.15 * np.eye(30) + 0.85 * (adjacency / degree[:, None]) @ walk, atol=1e-10
    )


@pytest.mark.parametrize("t", [0.5, 5.0])
def test_heat_kernel_equals_scipy_expm(t):
    adjacency = adjacency_matrix(random_graph(40, 2).edge_index.numpy(), 40)
    transition = adjacency / adjacency.sum(0)[None, :]
    expected = scipy.linalg.expm(t * (transition - np.eye(40)))
    np.testing.assert_allclose(heat_matrix(adjacency, t), expected, atol=1e-10)
    np.testing.assert_allclose(heat_matrix(adjacency, t).sum(0), 1.0, atol=1e-10)


def test_networkx_adjacency_matches_edge_list():
    graph = nx.path_graph(4)
    expected = np.array([[0, 1, 0, 0], [1, 0, 1, 0], [0, 1, 0, 1], [0, 0, 1, 0]], float)
    np.testing.assert_array_equal(adjacency_of_graph(graph), expected)


def test_top_k_keeps_the_largest_entries_of_each_row():
    matrix = np.array([[0.5, 0.1, 0.3, 0.2], [0.0, 0.9, 0.05, 0.6], [1, 2, 3, 4], [4, 3, 2, 1.0]])
    sparse = top_k_sparsify(matrix, 2)
    expected = np.array([[0.5, 0, 0.3, 0], [0, 0.9, 0, 0.6], [0, 0, 3, 4], [4, 3, 0, 0]])
    np.testing.assert_array_equal(sparse, expected)
    np.testing.assert_array_equal(
        threshold_sparsify(matrix, 0.3), np.where(matrix >= 0.3, matrix, 0)
    )


def test_transform_gives_sparsified_exact_entries_and_keeps_isolated_nodes():
    data = random_graph(64, 3, isolated=2)
    out = PPRDiffusion(alpha=0.2, top_k=8)(data)
    assert out.num_nodes == 66 and out.structure == "ppr"
    dense = dense_from_edges(out)
    adjacency = adjacency_matrix(data.edge_index.numpy(), 66)
    exact = 0.2 * np.linalg.inv(np.eye(66) - 0.8 * normalised(adjacency))
    kept = dense != 0
    np.testing.assert_allclose(dense[kept], exact[kept], rtol=1e-5)
    assert np.all(kept[:64].sum(1) == 8) and np.all(kept[64:].sum(1) == 1)
    # An isolated node only keeps its own teleport mass.
    assert dense[65, 65] == pytest.approx(0.2)
    # Edges are sorted by (source, target).
    pairs = out.edge_index.t().tolist()
    assert pairs == sorted(pairs)


def test_transform_copies_its_input():
    data = random_graph(20, 4)
    before = data.edge_index.clone()
    HeatDiffusion(t=3.0, eps=1e-3)(data)
    assert torch.equal(data.edge_index, before) and "structure" not in data


def test_batch_is_diffused_graph_by_graph():
    graphs = [random_graph(12, 5), random_graph(30, 6, isolated=1), random_graph(64, 7)]
    transform = PPRDiffusion(top_k=5)
    batched = transform(Batch.from_data_list(graphs))
    assert batched.num_graphs == 3 and batched.num_nodes == 12 + 31 + 64
    # No edge joins two graphs, and each graph's part equals the graph diffused alone.
    graph_of = batched.batch
    assert torch.equal(graph_of[batched.edge_index[0]], graph_of[batched.edge_index[1]])
    for alone, part in zip(graphs, batched.to_data_list(), strict=True):
        single = transform(alone)
        assert torch.equal(single.edge_index, part.edge_index)
        assert torch.allclose(single.edge_weight, part.edge_weight)


@pytest.mark.parametrize("transform", [PPRDiffusion(alpha=0.15, eps=1e-4), HeatDiffusion(t=2.0)])
def test_graphs_of_one_size_with_equal_and_other_adjacencies(transform):
    # Four graphs of 24 nodes: seeds 1 and 2 are each used twice (equal adjacencies, other
    # positions), so the batch has both shared and distinct diffusions in one stack.
    graphs = [random_graph(24, seed) for seed in (1, 2, 1, 3, 2)]
    graphs[2].pos = graphs[2].pos + 7.0
    batched = transform(Batch.from_data_list(graphs))
    for alone, part in zip(graphs, batched.to_data_list(), strict=True):
        dense = adjacency_matrix(alone.edge_index.numpy(), 24)
        exact = (
            0.15 * np.linalg.inv(np.eye(24) - 0.85 * normalised(dense))
            if isinstance(transform, PPRDiffusion)
            else scipy.linalg.expm(2.0 * (dense / dense.sum(0)[None, :] - np.eye(24)))
        )
        got = dense_from_edges(part)
        kept = got != 0
        np.testing.assert_allclose(got[kept], exact[kept], rtol=1e-5, atol=1e-7)
        if isinstance(transform, PPRDiffusion):
            assert np.array_equal(kept, exact >= 1e-4)
        lengths = (part.pos[part.edge_index[0]] - part.pos[part.edge_index[1]]).norm(dim=1)
        assert torch.allclose(part.edge_attr[:, 0], lengths)


def test_bad_inputs_raise_clear_errors():
    with pytest.raises(ValueError, match="empty"):
        PPRDiffusion()(Data(edge_index=torch.zeros(2, 0, dtype=torch.long), num_nodes=0))
    with pytest.raises(ValueError, match="node count is unknown"):
        PPRDiffusion()(Data(edge_index=torch.tensor([[0, 1], [1, 0]])))
    with pytest.raises(ValueError, match="not both"):
        PPRDiffusion(top_k=3, eps=0.1)
    with pytest.raises(ValueError, match="t must be"):
        HeatDiffusion(t=float("inf"))
    with pytest.raises(ValueError, match="alpha"):
        PPRDiffusion(alpha=1.5)
    with pytest.raises(ValueError, match="positive"):
        heat_matrix(np.zeros((3, 3)), t=0.0)
    with pytest.raises(ValueError, match="symmetric"):
        ppr_matrix(np.array([[0, 1.0], [0, 0]]))


def test_many_graphs_at_once_equal_one_by_one():
    graphs = [random_graph(20, 8), random_graph(20, 9, isolated=1), random_graph(33, 10)]
    graphs.append(random_graph(20, 11))
    for transform in (PPRDiffusion(top_k=6), HeatDiffusion(t=2.0, eps=1e-4)):
        many = transform.diffuse_many(graphs)
        for graph, together in zip(graphs, many, strict=True):
            alone = transform(graph)
            assert torch.equal(alone.edge_index, together.edge_index)
            assert torch.allclose(alone.edge_weight, together.edge_weight, atol=1e-7)
        assert "structure" not in graphs[0]


def test_top_k_edges_equal_edges_of_the_sparsified_matrix():
    matrix = np.random.default_rng(0).random((7, 7))
    expected = sparse_edges(top_k_sparsify(matrix, 3))
    edge_index, edge_weight = top_k_edges(matrix, 3)
    np.testing.assert_array_equal(edge_index, expected[0])
    np.testing.assert_array_equal(edge_weight, expected[1])
