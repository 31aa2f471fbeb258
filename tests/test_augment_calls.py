"""A transform call's own steps: the shallow copy it makes of its input is PyG's."""

import copy

import pytest
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment import Compose, HorizontalFlip, PerturbNodes
from graphcloth.augment.base import own_slices, slice_tables
from graphcloth.augment.shallow import shallow_copy
from graphcloth.garments import REP_FASHION_CATEGORIES, sample_garment
from graphcloth.graphs import skeleton_graph, to_pyg


@pytest.fixture(scope="module")
def skeletons():
    graphs = []
    for i in range(4):
        category = REP_FASHION_CATEGORIES[i % len(REP_FASHION_CATEGORIES)]
        mask = sample_garment(category, rng=300 + i, image_size=(160, 160)).mask
        graph = to_pyg(skeleton_graph(mask))
        graph.graph_id = torch.tensor([i])
        graphs.append(graph)
    return graphs


def store_items(data: Data) -> dict:
    """The store's ``__dict__`` with its parent resolved (a weak reference)."""
    items = dict(data._store.__dict__)
    items["_parent"] = items["_parent"]()
    return items


@pytest.mark.parametrize("batched", [False, True])
def test_shallow_copy_holds_what_copy_copy_gives(skeletons, batched):
    data = Batch.from_data_list(skeletons) if batched else skeletons[0]
    data.is_node_attr("pos")  # fills PyG's cache of attribute kinds, which a copy leaves out
    ours, theirs = shallow_copy(data), own_slices(copy.copy(data))
    assert type(ours) is type(theirs) is type(data)
    assert ours.__dict__.keys() == theirs.__dict__.keys() == data.__dict__.keys()
    assert all(ours.__dict__[k] is data.__dict__[k] for k in data.__dict__ if k != "_store")
    assert type(ours._store) is type(theirs._store)
    ours_items, theirs_items = store_items(ours), store_items(theirs)
    assert ours_items.keys() == theirs_items.keys()
    assert "_cached_attr" not in ours_items
    assert ours_items["_parent"] is ours and theirs_items["_parent"] is theirs
    for key, value in ours_items.items():
        if key not in ("_parent", "_mapping", "_slice_dict", "_inc_dict"):
            assert value is theirs_items[key]
    mapping = ours._store._mapping
    assert mapping is not data._store._mapping
    assert mapping.keys() == data._store._mapping.keys()
    assert all(mapping[k] is data._store._mapping[k] for k in mapping)
    if batched:
        for mine, original in zip(slice_tables(ours), slice_tables(data), strict=True):
            assert mine is not original and mine == original
    # Setting an attribute of the copy leaves the input as it was.
    pos = data.pos
    ours.pos = pos + 1
    assert data.pos is pos and not torch.equal(ours.pos, data.pos)
    if batched:
        slice_tables(ours)[0]["extra"] = torch.zeros(1)
        assert "extra" not in slice_tables(data)[0]


def test_a_call_leaves_its_input_and_gives_what_pyg_copy_would(skeletons):
    """The transforms called (their shallow copy) against the same ``_apply`` on PyG's."""
    batch = Batch.from_data_list(skeletons)
    before = {key: batch[key] for key in batch.keys()}
    slices = dict(slice_tables(batch)[0])
    for make in (
        lambda: HorizontalFlip(0.5, rng=1),
        lambda: PerturbNodes(rng=2),
        lambda: Compose([PerturbNodes(rng=3), HorizontalFlip(0.5, rng=4)]),
    ):
        called = make()(batch)
        applied = make()._apply(own_slices(copy.copy(batch)), None)
        assert set(called.keys()) == set(applied.keys())
        for key in called.keys():
            assert (
                torch.equal(called[key], applied[key])
                if isinstance(called[key], torch.Tensor)
                else called[key] == applied[key]
            )
        assert slice_tables(called)[0].keys() == slice_tables(applied)[0].keys()
        assert {key: batch[key] for key in batch.keys()} == before
        assert slice_tables(batch)[0] == slices


def test_shallow_copy_of_another_class_is_copy_copys():
    class Copied(Data):
        def __copy__(self):
            out = Data.__copy__(self)
            out.marked = True
            return out

    data = Copied(pos=torch.zeros(3, 2))
    assert shallow_copy(data).marked
    assert shallow_copy([1, 2]) == [1, 2]


@pytest.mark.parametrize(
    "transform", [PerturbNodes(rng=0), Compose([PerturbNodes(rng=0), HorizontalFlip(rng=0)])]
)
def test_a_batch_with_a_graph_kind_short_of_its_graphs_is_refused(skeletons, transform):
    # the fused kernel reads one kind per graph: a short list must not reach it
    from robots.checks import ArgumentValueError

    batch = Batch.from_data_list(skeletons)
    batch.graph_kind = batch.graph_kind[:-1]  # a hand-made batch: one kind missing
    with pytest.raises(ArgumentValueError, match="graph_kind has 3 values for a batch of 4"):
        transform(batch)
