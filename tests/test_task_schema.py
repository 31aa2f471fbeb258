"""One graph schema: the planners read what the graph builders write, by the same names."""

import pytest

import graphcloth.graphs
from graphcloth.garments import sample_garment
from graphcloth.graphs import contour_graph, skeleton_graph
from planners.task import PlanKind, fold_plan, match_nodes
from planners.task.schema import (
    CATEGORY,
    IMAGE_SIZE,
    KIND,
    LENGTH,
    PATH,
    POS,
    GraphKind,
    NodeKind,
)


def test_graphs_re_export_the_planners_schema():
    assert graphcloth.graphs.NodeKind is NodeKind
    assert graphcloth.graphs.GraphKind is GraphKind


def test_node_kind_codes_are_the_pyg_contract():
    # PyG tensors store kinds by these codes (node_kind); augmentations find leaves by code 0.
    assert [kind.code for kind in NodeKind] == [0, 1, 2, 3]
    assert NodeKind.LEAF.code == 0 and NodeKind("contour") is NodeKind.CONTOUR


def test_built_graphs_carry_exactly_the_schema():
    mask = sample_garment("short-sleeve-top", rng=2).mask
    skeleton = skeleton_graph(mask, category="short-sleeve-top")
    contour = contour_graph(mask, n_nodes=32)
    for graph, kind, edge_keys in (
        (skeleton, GraphKind.SKELETON, {LENGTH, PATH}),
        (contour, GraphKind.CONTOUR, {LENGTH}),
    ):
        assert set(graph.graph) == {KIND, IMAGE_SIZE, CATEGORY}
        assert graph.graph[KIND] == kind and type(graph.graph[KIND]) is str
        assert all(set(data) == {POS, KIND} for _, data in graph.nodes(data=True))
        assert all(set(data) == edge_keys for _, _, data in graph.edges(data=True))
    assert {kind for _, kind in skeleton.nodes(data=KIND)} <= {
        NodeKind.LEAF,
        NodeKind.JUNCTION,
        NodeKind.INNER,
    }
    assert {kind for _, kind in contour.nodes(data=KIND)} == {NodeKind.CONTOUR}
    plan = fold_plan(skeleton)
    assert plan.kind == PlanKind.FOLD
    assert all(skeleton.nodes[step.pick.node][KIND] == NodeKind.LEAF for step in plan.steps)


def test_options_are_keyword_only():
    skeleton = skeleton_graph(sample_garment("vest", rng=0).mask)
    contour = contour_graph(sample_garment("vest", rng=0).mask, n_nodes=16)
    with pytest.raises(TypeError):
        fold_plan(skeleton, "vest")
    with pytest.raises(TypeError):
        match_nodes(contour, contour, "shift")
    assert match_nodes(contour, contour, match="shift").shift == 0
