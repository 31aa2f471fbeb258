"""MVGRL: sparse batching, cached views, checkpoint/resume, weights, and that it learns."""

from dataclasses import replace

import numpy as np
import pytest
import torch

from graphcloth.augment import PPRDiffusion
from graphcloth.datasets import rep_fashion
from graphcloth.learn.checkpoints import load_weights, save_weights
from graphcloth.learn.experiments import evaluation_splits, score_embeddings
from graphcloth.learn.mvgrl_training import (
    MVGRLConfig,
    embed_graphs,
    graph_views,
    mvgrl_model,
    train_mvgrl,
)
from graphcloth.learn.sparse import Propagation, propagation_blocks
from graphcloth.learn.views import PairBatch, TwoViewGraphs, ViewSpec, gcn_normalised_edges

pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("mvgrl")
    return rep_fashion(root, per_category=30, rng=0, test_fraction=0.4, progress=False)


def test_gcn_normalisation_matches_dense_formula():
    edge_index = torch.tensor([[0, 1, 1, 2], [1, 0, 2, 1]])
    edges, weights = gcn_normalised_edges(edge_index, 4)  # node 3 is isolated
    dense = np.zeros((4, 4))
    dense[edges[1].numpy(), edges[0].numpy()] = weights.numpy()
    adjacency = np.array([[0, 1, 0, 0], [1, 0, 1, 0], [0, 1, 0, 0], [0, 0, 0, 0]]) + np.eye(4)
    inv = 1 / np.sqrt(adjacency.sum(1))
    np.testing.assert_allclose(dense, inv[:, None] * adjacency * inv[None, :], atol=1e-6)


def test_embedding_of_a_graph_does_not_depend_on_its_batch(dataset):
    config = MVGRLConfig(views=ViewSpec("ppr"))
    views = TwoViewGraphs(dataset.skeletons[:6], config.views)
    model = mvgrl_model(config, in_features=2, rng=0).eval()
    together = model.embed(views.batch(range(6)))
    for i in range(6):
        alone = model.embed(views.batch([i]))
        assert torch.allclose(alone[0], together[i], atol=1e-4)


def dense_matrix(edge_index, edge_weight, num_nodes):
    dense = torch.zeros(num_nodes, num_nodes)
    dense[edge_index[1], edge_index[0]] = edge_weight
    return dense


def test_structure_views_are_cached_and_batches_are_fresh(dataset):
    graphs = dataset.contours[:5]
    views = TwoViewGraphs(graphs, ViewSpec("ppr", features=("hflip",)), top_k=16)
    diffused = [PPRDiffusion(top_k=16)(graph) for graph in graphs]
    first = views.batch([0, 1])
    second = views.batch([2, 3])
    assert torch.equal(second.x_a, torch.cat([graphs[2].x, graphs[3].x]))
    assert not torch.equal(first.x_a[:4], second.x_a[:4])
    # View b's matrix is the block diagonal of the cached diffusions of graphs 2 and 3.
    expected = torch.block_diag(
        *(dense_matrix(d.edge_index, d.edge_weight, d.num_nodes) for d in diffused[2:4])
    )
    assert torch.allclose(second.propagation_b.to_dense(), expected)
    assert torch.allclose(second.propagation_b.transpose.to_dense(), expected.t())
    assert torch.equal(second.batch, torch.repeat_interleave(torch.arange(2), 64))
    # Feature augmentation changes the chosen view only, and never the cache.
    from graphcloth.augment import HorizontalFlip

    flipped = views.batch([0], feature=HorizontalFlip())
    assert torch.equal(flipped.x_b, graphs[0].x) and not torch.equal(flipped.x_a, graphs[0].x)
    assert torch.equal(views.features[0], graphs[0].x)


def test_sparse_product_gradient_matches_dense():
    edge_index = torch.tensor([[0, 1, 2, 2, 3], [1, 0, 0, 3, 2]])
    weight = torch.tensor([0.5, 2.0, 1.5, -1.0, 3.0])
    views_like = propagation_blocks(edge_index, weight, 4)
    propagation = Propagation.of_blocks([views_like, views_like])
    dense = torch.block_diag(*[dense_matrix(edge_index, weight, 4)] * 2)
    x = torch.randn(8, 3, generator=torch.Generator().manual_seed(0), requires_grad=True)
    (propagation @ x).pow(2).sum().backward()
    sparse_grad = x.grad.clone()
    x.grad = None
    (dense @ x).pow(2).sum().backward()
    assert torch.allclose(sparse_grad, x.grad, atol=1e-5)


def test_resume_repeats_the_uninterrupted_run(dataset, tmp_path):
    config = MVGRLConfig(
        epochs=2, batch_size=16, hidden=16, num_layers=2, views=ViewSpec("ppr", ("perturb",))
    )
    views = graph_views(dataset.skeletons[:40], config, progress=False)
    straight = train_mvgrl(views, config, rng=1, progress=False)
    checkpoint = tmp_path / "checkpoint.pt"
    train_mvgrl(views, replace(config, epochs=1), rng=1, checkpoint=checkpoint, progress=False)
    assert torch.load(checkpoint, weights_only=True)["epoch"] == 1
    resumed = train_mvgrl(views, config, rng=1, checkpoint=checkpoint, resume=True, progress=False)
    assert resumed.losses == straight.losses
    for a, b in zip(
        straight.model.state_dict().values(), resumed.model.state_dict().values(), strict=True
    ):
        assert torch.equal(a, b)
    with pytest.raises(ValueError, match="different config"):
        train_mvgrl(
            views,
            replace(config, lr=0.1),
            rng=1,
            checkpoint=checkpoint,
            resume=True,
            progress=False,
        )


def test_weights_round_trip_through_safetensors(dataset, tmp_path):
    config = MVGRLConfig(hidden=16, num_layers=2)
    model = mvgrl_model(config, in_features=2, rng=3)
    save_weights(tmp_path / "model.safetensors", model, config=config.as_dict())
    other = mvgrl_model(config, in_features=2, rng=4)
    load_weights(tmp_path / "model.safetensors", other)
    for a, b in zip(model.state_dict().values(), other.state_dict().values(), strict=True):
        assert torch.equal(a, b)


def test_mvgrl_beats_its_random_initialisation(dataset):
    # Contour graphs are rings of equal size, so a random-init encoder separates them poorly:
    # whatever the linear classifier gains after training was learned from the views.
    config = MVGRLConfig(
        epochs=20, batch_size=32, views=ViewSpec("ppr", features=("perturb", "hflip"))
    )
    views = graph_views(dataset.contours, config, progress=False)
    splits = evaluation_splits(dataset, fraction=0.2, rng=0)
    random_init = mvgrl_model(config, in_features=2, rng=0)
    before = score_embeddings(embed_graphs(random_init, views), splits)
    trained = train_mvgrl(views, config, rng=0, progress=False)
    after = score_embeddings(embed_graphs(trained.model, views), splits)
    assert len(splits.test) == 108
    assert trained.losses[-1] < trained.losses[0] - 0.5
    assert after.linear.top1 >= before.linear.top1 + 0.10, (before.linear, after.linear)


def test_bad_inputs(dataset):
    with pytest.raises(ValueError, match="structure"):
        ViewSpec("diffusion")
    with pytest.raises(ValueError, match="feature augmentation"):
        ViewSpec("ppr", features=("rotate",))
    views = TwoViewGraphs(dataset.skeletons[:3], ViewSpec("none"))
    with pytest.raises(ValueError, match="views were built"):
        train_mvgrl(views, MVGRLConfig(), rng=0, progress=False)
    with pytest.raises(ValueError, match="leaf"):
        TwoViewGraphs(dataset.contours[:2], ViewSpec("leaf"))
    assert isinstance(views.batch([0, 1]), PairBatch)


def test_package_names_are_the_functions_not_their_modules():
    # Importing the training modules must not shadow the lazily exported functions.
    import graphcloth.learn.mvgrl_training
    import graphcloth.learn.simclr_training
    from graphcloth.learn import train_mvgrl, train_simclr

    assert train_mvgrl is graphcloth.learn.mvgrl_training.train_mvgrl
    assert train_simclr is graphcloth.learn.simclr_training.train_simclr
