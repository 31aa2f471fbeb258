"""The edge paths' layout after a perturbation: straight paths keep their points, unread."""

import pytest
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment import Compose, HorizontalFlip, PerturbNodes, draw_paths, fused
from graphcloth.augment.edges import compact_paths, gather_paths, straight_paths
from graphcloth.datasets.storage import pack_graphs, unpack_graphs
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.graphs import from_pyg, skeleton_graph, to_pyg


@pytest.fixture(scope="module")
def skeletons():
    graphs = []
    for i in range(6):
        category = REP_FASHION_CATEGORIES[(2 * i) % len(REP_FASHION_CATEGORIES)]
        mask = sample_garment(category, rng=300 + i, image_size=(160, 160)).mask
        data = to_pyg(skeleton_graph(mask, category=category))
        data.graph_id = torch.tensor([i])
        graphs.append(data)
    return graphs


def split_drawn(data: Data) -> list[list[list[int]]]:
    """Every path of ``data`` as pixels, one list per path."""
    drawn = draw_paths(data)
    return [path.tolist() for path in drawn.path_points.split(drawn.path_sizes.tolist())]


@pytest.mark.parametrize("enabled", [True, False])
def test_a_perturbed_batch_keeps_its_points_and_splits_into_its_graphs(
    skeletons, enabled, monkeypatch
):
    """Fused or torch path: the points tensor and its slices are the input's, the moved
    edges' sizes negated; the batch splits into graphs that collate back into it, each drawn
    as the batch draws it; a second perturbation moves no point either."""
    monkeypatch.setattr(fused, "ENABLED", enabled)
    batch = Batch.from_data_list(skeletons)
    out = Compose([PerturbNodes(rng=1), HorizontalFlip(0.5, rng=2)])(batch)
    assert out.path_points is batch.path_points
    assert torch.equal(out._slice_dict["path_points"], batch._slice_dict["path_points"])
    straight = out.path_sizes <= 0
    assert 0 < int(straight.sum()) < len(straight)
    assert torch.equal(out.path_sizes.abs(), batch.path_sizes)
    parts = out.to_data_list()
    again = Batch.from_data_list(parts)
    assert torch.equal(again.path_points, out.path_points)
    assert torch.equal(again.path_sizes, out.path_sizes)
    drawn = draw_paths(out)
    assert bool((drawn.path_sizes > 0).all())
    assert int(drawn.path_sizes.sum()) == len(drawn.path_points)
    for part, drawn_part in zip(parts, drawn.to_data_list(), strict=True):
        assert split_drawn(part) == split_drawn(drawn_part)
        graph = from_pyg(part)
        pairs = part.edge_index[:, part.edge_index[0] < part.edge_index[1]].t().tolist()
        assert [graph.edges[u, v]["path"] for u, v in pairs] == split_drawn(part)
    twice = PerturbNodes(rng=3)(out)
    assert twice.path_points is batch.path_points
    assert torch.equal(twice.path_sizes.abs(), batch.path_sizes)
    assert bool((twice.path_sizes[straight] <= 0).all())


def test_compacting_and_gathering_drop_only_the_unread_points(skeletons):
    """compact_paths and gather_paths give straight paths size 0 and no points, and the
    paths drawn from them are those drawn from the uncompacted ones."""
    data = PerturbNodes(rng=4)(skeletons[1])
    sizes = data.path_sizes
    assert bool((sizes < 0).any())
    points, compact = compact_paths(data.path_points, sizes)
    assert torch.equal(compact, sizes.clamp(min=0))
    assert len(points) == int(compact.sum()) < len(data.path_points)
    stored = data.path_points.split(sizes.abs().tolist())
    kept = [path.tolist() for path, size in zip(stored, sizes.tolist(), strict=True) if size > 0]
    assert [path.tolist() for path in points.split(compact.tolist()) if len(path)] == kept
    compacted = data.clone()
    compacted.path_points, compacted.path_sizes = points, compact
    assert split_drawn(compacted) == split_drawn(data)
    chosen = torch.arange(len(sizes)).flip(0)
    gathered, gathered_sizes = gather_paths(data.path_points, sizes, chosen)
    assert torch.equal(gathered_sizes, compact.flip(0))
    flipped = [p.tolist() for p in gathered.split(gathered_sizes.tolist())]
    assert flipped == [p.tolist() for p in points.split(compact.tolist())][::-1]


def test_a_drawn_straight_path_is_the_segment_between_its_nodes():
    """A path with a negated size is drawn between its nodes, whatever its unread points."""
    pos = torch.tensor([[3.0, 4.0], [20.5, 9.0], [7.0, 30.0]])
    edge_index = torch.tensor([[0, 0, 1, 2], [1, 2, 0, 0]])
    first, first_sizes = straight_paths(pos[:1] + 5, pos[1:2] - 5)
    second, second_sizes = straight_paths(pos[:1], pos[2:])
    data = Data(
        pos=pos,
        edge_index=edge_index,
        path_points=torch.cat([first, second]),
        path_sizes=torch.cat([-first_sizes, second_sizes]),
    )
    drawn, _ = straight_paths(pos[:1], pos[1:2])
    assert split_drawn(data) == [drawn.tolist(), second.tolist()]


def test_packing_a_perturbed_graph_stores_its_straight_paths_compacted(skeletons):
    perturbed = PerturbNodes(rng=5)(skeletons[2])
    assert bool((perturbed.path_sizes < 0).any())
    (back,) = unpack_graphs(pack_graphs([perturbed]))
    assert torch.equal(back.pos, perturbed.pos)
    assert torch.equal(back.path_sizes, perturbed.path_sizes.clamp(min=0))
    assert len(back.path_points) == int(back.path_sizes.sum())
    assert split_drawn(back) == split_drawn(perturbed)
