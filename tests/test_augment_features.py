"""Feature and leaf augmentations on real garment graphs: flips, perturbation, leaf diffusion,
composition, batches and bad input."""

import itertools

import numpy as np
import pytest
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment import (
    Compose,
    HorizontalFlip,
    LeafDiffusion,
    PerturbNodes,
    PPRDiffusion,
    RandomChoice,
    VerticalFlip,
    add_leaf_edges,
    draw_paths,
    flip_horizontal,
    perturb_contour,
)
from graphcloth.augment.edges import drawn_paths
from graphcloth.garments import sample_garment
from graphcloth.graphs import contour_graph, from_pyg, skeleton_graph, to_pyg


@pytest.fixture(scope="module")
def skeletons():
    categories = ["short-sleeve-top", "trousers", "long-sleeve-top"]
    return [
        to_pyg(skeleton_graph(sample_garment(c, rng=i).mask, category=c))
        for i, c in enumerate(categories)
    ]


@pytest.fixture(scope="module")
def contours():
    return [
        to_pyg(contour_graph(sample_garment(c, rng=7 + i).mask, n_nodes=24 + 8 * i, category=c))
        for i, c in enumerate(["skirt", "vest"])
    ]


def parents_of(data: Data) -> dict[int, int]:
    leaves = torch.nonzero(data.node_kind == 0).flatten().tolist()
    return {leaf: int(data.edge_index[1][data.edge_index[0] == leaf][0]) for leaf in leaves}


@pytest.mark.parametrize("flip", [HorizontalFlip(), VerticalFlip()])
def test_flips_are_involutions_and_keep_edges(skeletons, flip):
    data = skeletons[0]
    once = flip(data)
    axis = 0 if isinstance(flip, HorizontalFlip) else 1
    width_or_height = int(data.image_size[0, axis])
    assert torch.allclose(once.pos[:, axis], (width_or_height - 1) - data.pos[:, axis])
    assert torch.equal(once.pos[:, 1 - axis], data.pos[:, 1 - axis])
    assert torch.allclose(once.x, once.pos / data.image_size.float())
    assert torch.equal(once.edge_index, data.edge_index)
    assert torch.equal(once.edge_attr, data.edge_attr)
    # The stored points stay; the graph's flag of this axis says they are read mirrored.
    assert once.path_points is data.path_points
    expected_flags = torch.zeros(1, 2, dtype=torch.bool)
    expected_flags[0, axis] = True
    assert torch.equal(once.path_mirror, expected_flags)
    drawn = draw_paths(once)
    mirrored = (width_or_height - 1) - data.path_points[:, axis]
    assert torch.equal(drawn.path_points[:, axis], mirrored)
    assert torch.equal(drawn.path_points[:, 1 - axis], data.path_points[:, 1 - axis])
    assert torch.equal(drawn.path_sizes, data.path_sizes)
    assert not bool(drawn.path_mirror.any())
    twice = flip(once)
    assert torch.equal(twice.pos, data.pos) and torch.equal(twice.x, data.x)
    assert torch.equal(twice.path_points, data.path_points)
    assert not bool(twice.path_mirror.any())
    # Both flips, then a perturbation: the kept points are read in both mirrors, the moved
    # edges' paths drawn between the moved (mirrored) nodes.
    both = PerturbNodes(rng=4)(VerticalFlip()(HorizontalFlip()(data)))
    assert torch.equal(both.path_mirror, torch.ones(1, 2, dtype=torch.bool))
    sizes = data.image_size.reshape(1, 2)
    kept = [
        path
        for path, size in zip(
            data.path_points.split(data.path_sizes.tolist()), both.path_sizes.tolist(), strict=True
        )
        if size > 0
    ]
    drawn_kept = [
        path
        for path, size in zip(
            draw_paths(both).path_points.split(draw_paths(both).path_sizes.tolist()),
            both.path_sizes.tolist(),
            strict=True,
        )
        if size > 0
    ]
    assert kept and len(kept) == len(drawn_kept)
    for stored, read in zip(kept, drawn_kept, strict=True):
        assert torch.equal(read, sizes - 1 - stored)


def test_flip_functional_matches_transform(skeletons):
    data = skeletons[1]
    flipped = flip_horizontal(data.pos.numpy(), int(data.image_size[0, 0]))
    np.testing.assert_allclose(flipped, HorizontalFlip()(data).pos.numpy(), atol=1e-5)


def test_random_flip_needs_an_rng_and_is_reproducible(skeletons):
    with pytest.raises(ValueError, match="rng"):
        HorizontalFlip(p=0.5)
    first = [HorizontalFlip(0.5, rng=3)(skeletons[0]).pos[0, 0].item() for _ in range(1)]
    flips = HorizontalFlip(0.5, rng=3)
    again = [flips(skeletons[0]).pos[0, 0].item() for _ in range(20)]
    assert first[0] == again[0]
    assert len(set(again)) == 2  # both outcomes occur over 20 draws


def test_skeleton_perturbation_moves_only_leaves_within_parent_distance(skeletons):
    for seed, data in enumerate(skeletons):
        parents = parents_of(data)
        out = PerturbNodes(rng=seed)(data)
        offset = (out.pos - data.pos).abs()
        for node in range(data.num_nodes):
            if node in parents:
                bound = (data.pos[node] - data.pos[parents[node]]).norm()
                assert torch.all(offset[node] <= bound + 1e-4)
            else:
                assert torch.all(offset[node] == 0)
        assert offset[list(parents)].sum() > 0
        # Edge weights of moved edges are their new lengths; the rest are kept.
        for e, (u, v) in enumerate(out.edge_index.t().tolist()):
            if u in parents or v in parents:
                assert out.edge_attr[e, 0] == pytest.approx(float((out.pos[u] - out.pos[v]).norm()))
            else:
                assert out.edge_attr[e, 0] == data.edge_attr[e, 0]
        assert torch.allclose(out.x, out.pos / data.image_size.float())
        # A moved leaf's edge path is stored by its ends (its size negated, every point left
        # where it was), and drawn it ends at the leaf's new pixel; the other paths keep their
        # points.
        assert out.path_points is data.path_points
        pairs = sorted({(min(u, v), max(u, v)) for u, v in out.edge_index.t().tolist()})
        drawn = draw_paths(out)
        paths = drawn.path_points.split(drawn.path_sizes.tolist())
        before = data.path_points.split(data.path_sizes.tolist())
        for k, ((u, v), path) in enumerate(zip(pairs, paths, strict=True)):
            if v in parents or u in parents:
                # Negated: its points stay, unread.
                assert out.path_sizes[k] == -data.path_sizes[k]
                leaf = v if v in parents else u
                end = path[-1] if leaf == v else path[0]
                assert (end - out.pos[leaf]).abs().max() <= 0.5
            else:
                assert torch.equal(path, before[k])
        # from_pyg draws them too.
        graph = from_pyg(out)
        for (u, v), path in zip(pairs, paths, strict=True):
            assert graph.edges[u, v]["path"] == path.tolist()


def test_non_negative_offsets_option(skeletons):
    data = skeletons[0]
    out = PerturbNodes(rng=1, symmetric=False)(data)
    assert torch.all(out.pos - data.pos >= 0)


def test_contour_perturbation_is_bounded_by_the_next_node(contours):
    data = contours[0]
    out = PerturbNodes(rng=2)(data)
    step = (data.pos.roll(-1, dims=0) - data.pos).norm(dim=1)
    assert torch.all((out.pos - data.pos).abs() <= step[:, None] + 1e-4)
    lengths = (out.pos[out.edge_index[0]] - out.pos[out.edge_index[1]]).norm(dim=1)
    assert torch.allclose(out.edge_attr[:, 0], lengths)
    moved = perturb_contour(data.pos.numpy(), rng=np.random.default_rng(0))
    assert np.all(np.abs(moved - data.pos.numpy()) <= step.numpy()[:, None] + 1e-4)


def test_batch_perturbation_never_mixes_graphs(contours, skeletons):
    batch = Batch.from_data_list(contours)
    out = PerturbNodes(rng=5)(batch)
    assert torch.equal(out.ptr, batch.ptr)
    for original, moved in zip(contours, out.to_data_list(), strict=True):
        # The last node's bound is the distance to its own graph's node 0, not the next graph's.
        step = (original.pos.roll(-1, dims=0) - original.pos).norm(dim=1)
        assert torch.all((moved.pos - original.pos).abs() <= step[:, None] + 1e-4)
    skeleton_batch = PerturbNodes(rng=5)(Batch.from_data_list(skeletons))
    for original, moved in zip(skeletons, skeleton_batch.to_data_list(), strict=True):
        assert torch.equal((moved.pos != original.pos).any(dim=1), original.node_kind == 0)


def test_leaf_diffusion_adds_exactly_the_leaf_pairs(skeletons):
    for data in skeletons:
        out = LeafDiffusion()(data)
        leaves = torch.nonzero(data.node_kind == 0).flatten().tolist()
        before = {tuple(e) for e in data.edge_index.t().tolist()}
        after = {tuple(e) for e in out.edge_index.t().tolist()}
        expected = before | {(u, v) for u, v in itertools.permutations(leaves, 2)}
        assert after == expected
        assert out.edge_index.t().tolist() == sorted(out.edge_index.t().tolist())
        assert len(out.path_sizes) == len(after) // 2 and out.num_nodes == data.num_nodes
        assert int(out.path_sizes.sum()) == len(out.path_points)
        # Every path, old or new, runs between its edge's nodes (to the pixel).
        pairs = sorted((u, v) for u, v in after if u < v)
        paths = out.path_points.split(out.path_sizes.tolist())
        for (u, v), path in zip(pairs, paths, strict=True):
            assert (path[0] - out.pos[u]).abs().max() <= 1.0
            assert (path[-1] - out.pos[v]).abs().max() <= 1.0
        assert out.structure == "leaf_diffusion"
        # Networkx form: the same edges.
        # Lengths in both fields, for from_pyg before and after lengths moved to edge_attr.
        graph_data = data.clone()
        graph_data.edge_weight = data.edge_attr[:, 0]
        graph = add_leaf_edges(from_pyg(graph_data))
        assert {(min(u, v), max(u, v)) for u, v in graph.edges} == {
            (min(u, v), max(u, v)) for u, v in after
        }


def test_structure_augmented_graphs_refuse_perturbation(skeletons):
    with pytest.raises(ValueError, match="apply it before"):
        PerturbNodes(rng=0)(LeafDiffusion()(skeletons[0]))
    with pytest.raises(ValueError, match="apply it before"):
        PerturbNodes(rng=0)(PPRDiffusion()(skeletons[0]))


def test_bad_inputs(contours, skeletons):
    with pytest.raises(ValueError, match="leaf"):
        LeafDiffusion()(contours[0])
    no_leaves = skeletons[0].clone()
    no_leaves.node_kind = torch.ones_like(no_leaves.node_kind)
    with pytest.raises(ValueError, match="no leaf"):
        PerturbNodes(rng=0)(no_leaves)
    no_pos = skeletons[0].clone()
    del no_pos.pos
    with pytest.raises(ValueError, match="positions"):
        HorizontalFlip()(no_pos)
    with pytest.raises(ValueError, match="empty"):
        VerticalFlip()(Data(pos=torch.zeros(0, 2), num_nodes=0, image_size=torch.tensor([[9, 9]])))
    integer_positions = contours[0].clone()
    integer_positions.pos = integer_positions.pos.long()
    with pytest.raises(TypeError, match="float32 or float64"):
        HorizontalFlip()(integer_positions)
    with pytest.raises(ValueError, match="graph_kind"):
        unknown = contours[0].clone()
        unknown.graph_kind = "mesh"
        PerturbNodes(rng=0)(unknown)


def test_compose_and_random_choice(skeletons):
    data = skeletons[0]
    composed = Compose([HorizontalFlip(), VerticalFlip()])(data)
    assert torch.allclose(composed.pos, VerticalFlip()(HorizontalFlip()(data)).pos)
    assert "HorizontalFlip" in repr(Compose([HorizontalFlip()]))
    choice = RandomChoice([HorizontalFlip(), VerticalFlip()], rng=0)
    results = {tuple(choice(data).pos[0].tolist()) for _ in range(10)}
    assert len(results) == 2
    again = RandomChoice([HorizontalFlip(), VerticalFlip()], rng=0)
    first = RandomChoice([HorizontalFlip(), VerticalFlip()], rng=0)(data)
    assert torch.equal(again(data).pos, first.pos)
    with pytest.raises(ValueError, match="weights"):
        RandomChoice([HorizontalFlip()], rng=0, weights=[1.0, 2.0])


def test_draw_paths_keeps_stored_paths_and_refuses_graphs_it_cannot_draw(skeletons):
    data = skeletons[0]
    # Nothing stored by its ends: the graph itself, no copy.
    assert draw_paths(data) is data
    bare = data.clone()
    del bare.path_points, bare.path_sizes
    assert draw_paths(bare) is bare
    with pytest.raises(ValueError, match="no edge paths"):
        drawn_paths(bare)
    unplaced = PerturbNodes(rng=0)(data)
    del unplaced.pos
    with pytest.raises(ValueError, match="no pos"):
        drawn_paths(unplaced)
