"""The fused CPU kernels (graphcloth.augment.fused) give exactly the torch path's results."""

import numpy as np
import pytest
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment import (
    Compose,
    HorizontalFlip,
    PerturbNodes,
    VerticalFlip,
    fused,
    fused_paths,
)
from graphcloth.augment.base import own_slices, rounded_sqrt
from graphcloth.augment.edges import drawn_paths, straight_paths, straighten_paths
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.graphs import contour_graph, skeleton_graph, to_pyg
from robots.checks import ArgumentValueError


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
    batch = random_batch(graphs, seed, torch.float32)
    make = lambda: PerturbNodes(rng=seed, symmetric=symmetric)  # noqa: E731
    kernel, reference = both_paths(make, batch, monkeypatch)
    assert_identical(kernel, reference)
    assert not torch.equal(kernel.pos, batch.pos)
    # A lone graph; one without x and edge_attr (its lengths are all new).
    assert_identical(*both_paths(make, graphs[seed], monkeypatch))
    bare = graphs[seed].clone()
    del bare.x, bare.edge_attr
    assert_identical(*both_paths(make, bare, monkeypatch))


def test_float64_positions_perturb_as_float32_ones_up_to_rounding(graphs):
    """float64 positions take the torch path (no wider type to round square roots through):
    the same draws, so the float32 result up to float32 rounding, in float64."""
    batch = random_batch(graphs, 7, torch.float32)
    wide = batch.clone()
    wide.pos = wide.pos.double()
    narrow_out, wide_out = PerturbNodes(rng=8)(batch), PerturbNodes(rng=8)(wide)
    assert wide_out.pos.dtype == torch.float64
    assert torch.allclose(wide_out.pos, narrow_out.pos.double(), rtol=0, atol=1e-3)
    assert not torch.equal(wide_out.pos, wide.pos)
    assert torch.allclose(wide_out.edge_attr, narrow_out.edge_attr, rtol=1e-5, atol=1e-4)


@pytest.mark.parametrize("flip", [HorizontalFlip, VerticalFlip])
@pytest.mark.parametrize("p", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("masked", [False, True])
def test_fused_perturbation_then_flip_equals_the_torch_path(graphs, flip, p, masked, monkeypatch):
    """Compose runs a perturbation and the flip after it as one kernel call: the numbers, the
    keys drawn and the slice tables of the two applied one after the other on the torch path."""
    batch = random_batch(graphs, 11, torch.float32)
    where = torch.tensor([i % 3 != 1 for i in range(batch.num_graphs)]) if masked else None

    def composed():
        return Compose([PerturbNodes(rng=12), flip(p, rng=13) if 0 < p < 1 else flip(p)])

    def make():
        if where is None:
            return composed()
        return lambda data: composed()._apply(own_slices(data.clone()), where)

    kernel, reference = both_paths(make, batch, monkeypatch)
    assert_identical(kernel, reference)
    assert not torch.equal(kernel.pos, batch.pos)
    # A lone graph, with its x and lengths, and without them.
    bare = graphs[1].clone()
    del bare.x, bare.edge_attr
    for lone in (graphs[1], bare):
        assert_identical(*both_paths(composed, lone, monkeypatch))


def test_rounded_sqrt_is_the_correctly_rounded_square_root():
    """float32 square roots through float64 are numpy's (correctly rounded) ones, on values of
    every magnitude the kernels see (squared pixel distances) and on random bit patterns."""
    rng = np.random.default_rng(0)
    values = np.concatenate(
        [
            (rng.random(200_000) * 10.0 ** rng.integers(-6, 9, 200_000)).astype(np.float32),
            rng.integers(0, 0x7F800000, 200_000, dtype=np.uint32).view(np.float32),
            np.arange(0, 5000, dtype=np.float32),
        ]
    )
    assert np.array_equal(rounded_sqrt(torch.from_numpy(values)).numpy(), np.sqrt(values))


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


def test_straightened_paths_draw_as_straight_paths_on_random_segments():
    """straighten_paths (the kernel) and edges.straighten_paths (torch) store the moved edges'
    paths by their ends (sizes negated) and keep every point where it was; drawn
    (edges.drawn_paths), every moved path is what straight_paths draws between its nodes
    (half-pixel ends included, where rounding ties to even), and straightening again (some
    paths already straight) moves no point either."""
    rng = np.random.default_rng(0)
    for dtype in (np.float32, np.float64):
        pos = (rng.integers(-40, 200, (30, 2)) / 2).astype(dtype)  # halves: ties
        pos[:10] += rng.uniform(-3, 3, (10, 2)).astype(dtype)
        upper = np.array([(u, v) for u in range(30) for v in range(u + 1, 30) if (u * v) % 7 == 1])
        edge_index = np.concatenate([upper.T, upper.T[::-1]], axis=1)
        old_points, old_sizes = straight_paths(
            torch.from_numpy(pos[upper[:, 0]] + 1), torch.from_numpy(pos[upper[:, 1]] - 1)
        )
        sizes, straight = old_sizes.numpy(), torch.zeros(len(upper), dtype=torch.bool)
        for _ in range(2):
            moved = rng.random(30) < 0.3
            new_sizes, error = fused_paths.straighten_paths(
                edge_index, moved, old_points.numpy(), sizes
            )
            assert error == 0
            now = torch.from_numpy(moved[upper[:, 0]] | moved[upper[:, 1]])
            torch_points, torch_sizes = straighten_paths(old_points, torch.from_numpy(sizes), now)
            assert torch_points is old_points
            assert torch.equal(torch.from_numpy(new_sizes), torch_sizes)
            straight |= now
            assert torch.equal(torch_sizes.abs(), old_sizes)
            assert torch.equal(torch_sizes <= 0, straight)
            sizes = new_sizes
        data = Data(
            pos=torch.from_numpy(pos),
            edge_index=torch.from_numpy(edge_index),
            path_points=old_points,
            path_sizes=torch.from_numpy(sizes),
        )
        drawn_points, drawn_sizes = drawn_paths(data)
        assert bool((drawn_sizes > 0).all())
        paths = drawn_points.split(drawn_sizes.tolist())
        old = old_points.split(old_sizes.tolist())
        fresh_points, fresh_sizes = straight_paths(
            torch.from_numpy(pos[upper[:, 0]]), torch.from_numpy(pos[upper[:, 1]])
        )
        fresh = fresh_points.split(fresh_sizes.tolist())
        assert 0 < int(straight.sum()) < len(upper)
        for k in range(len(upper)):
            expected = fresh[k] if straight[k] else old[k]
            assert torch.equal(paths[k], expected), k


@pytest.mark.parametrize(
    "kind, fault",
    [
        ("skeleton", "two parents"),
        ("skeleton", "no leaves"),
        ("skeleton", "edge end"),
        ("contour", "short contour"),
        ("contour", "edge end"),
    ],
)
def test_fused_perturbation_refuses_what_the_torch_path_refuses(kind, fault, monkeypatch):
    data = garment_graphs(kind, seed=3)[0]
    if fault == "two parents":
        leaf = int(torch.nonzero(data.node_kind == 0)[0])
        other = int((data.edge_index[1][data.edge_index[0] == leaf][0] + 1) % data.num_nodes)
        data.edge_index = torch.cat([data.edge_index, torch.tensor([[leaf], [other]])], dim=1)
        data.edge_attr = torch.cat([data.edge_attr, torch.ones(1, 1)])
    elif fault == "no leaves":
        data.node_kind = torch.ones_like(data.node_kind)
    elif fault == "short contour":
        data = Batch.from_data_list([data, data.subgraph(torch.tensor([0]))])
    else:
        data.edge_index = data.edge_index.clone()
        data.edge_index[1, 3] = data.num_nodes + 5
    errors = []
    for enabled in (True, False):
        monkeypatch.setattr(fused, "ENABLED", enabled)
        with pytest.raises((ArgumentValueError, IndexError, RuntimeError)) as raised:
            PerturbNodes(rng=0)(data)
        errors.append(raised.value)
    # The fused path words every refusal; the torch path's indexing raises for a bad end.
    assert isinstance(errors[0], ArgumentValueError)
    if fault != "edge end":
        assert type(errors[0]) is type(errors[1])
        assert str(errors[1]).split(" (graph")[0] in str(errors[0])


@pytest.mark.parametrize("seed", range(2))
def test_contour_lengths_do_not_depend_on_the_edge_order(seed, monkeypatch):
    # Contours in contour_graph's edge layout take the kernel's ring path; the same edges in
    # another order take the general one: every edge gets the same length, bit for bit, and
    # both equal the torch path's.
    batch = random_batch(garment_graphs("contour", seed=7), seed, torch.float32)
    order = torch.from_numpy(np.random.default_rng(seed).permutation(batch.num_edges))
    shuffled = batch.clone()
    shuffled.edge_index = batch.edge_index[:, order]
    shuffled.edge_attr = batch.edge_attr[order]
    make = lambda: PerturbNodes(rng=seed)  # noqa: E731
    ring, reference = both_paths(make, batch, monkeypatch)
    assert_identical(ring, reference)
    general, shuffled_reference = both_paths(make, shuffled, monkeypatch)
    assert_identical(general, shuffled_reference)
    assert torch.equal(ring.pos, general.pos)
    assert torch.equal(ring.edge_attr[order].view(torch.int32), general.edge_attr.view(torch.int32))


@pytest.mark.parametrize("position", ["first", "last"])
def test_fused_contour_perturbation_refuses_a_bad_end_at_a_graph_boundary(position):
    # The ring path checks the ends it reads itself: a first or last node's edge.
    data = Batch.from_data_list(garment_graphs("contour", seed=3)[:2])
    first = 2 * int(data.ptr[1]) + (0 if position == "first" else -1)
    data.edge_index = data.edge_index.clone()
    data.edge_index[1, first] = -1
    with pytest.raises(ArgumentValueError, match=f"edge {first} has an end -1"):
        PerturbNodes(rng=0)(data)


@pytest.mark.parametrize("change", ["non-contiguous edges", "int32 node kinds"])
def test_fused_perturbation_of_other_layouts_equals_the_torch_path(change, monkeypatch):
    # The kernel reads its inputs at their addresses (augment.fused_at): a tensor that is not
    # C-contiguous is made so first, and one of a dtype the kernel does not read sends the
    # call down the torch path; read as they lie, either would give other edges or leaves.
    batch = random_batch(garment_graphs("skeleton", seed=11), 0, torch.float32)
    if change == "non-contiguous edges":
        batch.edge_index = batch.edge_index.t().contiguous().t()
        assert not batch.edge_index.is_contiguous()
    else:
        batch.node_kind = batch.node_kind.to(torch.int32)
    make = lambda: Compose([PerturbNodes(rng=4), HorizontalFlip(0.5, rng=5)])  # noqa: E731
    kernel, reference = both_paths(make, batch, monkeypatch)
    assert_identical(kernel, reference)
    assert not torch.equal(kernel.pos, batch.pos)
