"""Graphs survive JSON and PyTorch Geometric round trips exactly, and batch without mixing."""

import numpy as np
import pytest
import torch
from torch_geometric.data import Batch
from torch_geometric.transforms import Distance

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.graphs import (
    GraphError,
    NodeKind,
    contour_graph,
    from_pyg,
    graph_from_json,
    graph_to_json,
    load_graph,
    save_graph,
    skeleton_graph,
    to_pyg,
)


def _equal(a, b) -> bool:
    return (
        a.graph == b.graph
        and dict(a.nodes(data=True)) == dict(b.nodes(data=True))
        and {tuple(sorted(e)) for e in a.edges} == {tuple(sorted(e)) for e in b.edges}
        and all(a.edges[u, v] == b.edges[u, v] for u, v in a.edges)
    )


def _graphs():
    for k, category in enumerate(CATEGORIES):
        mask = sample_garment(category, rng=k).mask
        yield skeleton_graph(mask, category=category)
        yield skeleton_graph(mask, inner_spacing=12.0)
        yield contour_graph(mask, n_nodes=48, category=category)


def test_json_round_trip_is_exact(tmp_path):
    for k, graph in enumerate(_graphs()):
        assert _equal(graph_from_json(graph_to_json(graph)), graph)
        save_graph(graph, tmp_path / f"g{k}.json")
        assert _equal(load_graph(tmp_path / f"g{k}.json"), graph)


def test_pyg_round_trip_is_exact():
    for graph in _graphs():
        data = to_pyg(graph)
        n = graph.number_of_nodes()
        assert data.num_nodes == n
        assert data.pos.dtype == torch.float32 and data.x.shape == (n, 2)
        assert data.edge_index.shape == (2, 2 * graph.number_of_edges())
        width, height = graph.graph["image_size"]
        assert torch.allclose(data.x, data.pos / torch.tensor([width, height]))
        kinds = [NodeKind(graph.nodes[i]["kind"]).code for i in range(n)]
        assert data.node_kind.tolist() == kinds
        # Lengths are edge attributes (PyG's edge_weight is a propagation weight).
        assert "edge_weight" not in data
        assert data.edge_attr.dtype == torch.float32
        assert data.edge_attr.shape == (2 * graph.number_of_edges(), 1)
        source, target = data.edge_index.tolist()
        lengths = [graph.edges[u, v]["length"] for u, v in zip(source, target, strict=True)]
        assert data.edge_attr[:, 0].tolist() == lengths
        assert _equal(from_pyg(data), graph)


def test_contour_edge_attr_is_what_pyg_distance_stores():
    graph = contour_graph(sample_garment("trousers", rng=1).mask, n_nodes=48)
    data = to_pyg(graph)
    peer = Distance(norm=False, cat=False)(to_pyg(graph))
    assert peer.edge_attr.shape == data.edge_attr.shape
    # Contour edges are straight: their lengths are the node distances, quantised to 1/256 px.
    assert torch.allclose(data.edge_attr, peer.edge_attr, atol=1 / 512, rtol=0)


def test_from_pyg_needs_the_edge_lengths():
    data = to_pyg(contour_graph(sample_garment("vest", rng=0).mask, n_nodes=16))
    del data.edge_attr
    with pytest.raises(GraphError, match="edge_attr"):
        from_pyg(data)


def test_isolated_node_survives_and_batches_stay_separate():
    rows, cols = np.mgrid[:30, :30]
    disk = (rows - 15) ** 2 + (cols - 15) ** 2 <= 7**2  # its skeleton is one point
    lone = skeleton_graph(disk, resolution=None, smooth_sigma=0)
    assert lone.number_of_nodes() == 1 and lone.number_of_edges() == 0
    shirt = skeleton_graph(sample_garment("short-sleeve-top", rng=0).mask)
    batch = Batch.from_data_list([to_pyg(shirt), to_pyg(lone), to_pyg(shirt)])
    assert batch.num_nodes == 2 * shirt.number_of_nodes() + 1
    assert torch.bincount(batch.batch).tolist() == [
        shirt.number_of_nodes(),
        1,
        shirt.number_of_nodes(),
    ]
    for k, graph in enumerate([shirt, lone, shirt]):
        assert _equal(from_pyg(batch.get_example(k)), graph)


def test_bad_documents(tmp_path):
    with pytest.raises(GraphError, match="lacks the field 'image_size'"):
        graph_from_json({"kind": "skeleton"})
    (tmp_path / "broken.json").write_text("{not json")
    with pytest.raises(GraphError, match="cannot read"):
        load_graph(tmp_path / "broken.json")
    document = graph_to_json(contour_graph(sample_garment("vest", rng=0).mask, n_nodes=8))
    document["nodes"][0]["id"] = 99
    with pytest.raises(GraphError, match="0..N-1"):
        graph_from_json(document)
