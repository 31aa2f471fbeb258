"""Skeleton graphs: structure on every garment category, and each known failure mode."""

import cv2
import networkx as nx
import numpy as np
import pytest
from scipy import ndimage

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.garments.states import sample_lying_garment
from graphcloth.graphs import GraphError, leaves, skeleton_graph
from graphcloth.graphs.medial import _joined, close_artefact_loops
from graphcloth.graphs.trace import trace_skeleton
from graphcloth.masks import MaskError

SEEDS = range(6)


def _degrees(traced) -> np.ndarray:
    degree = np.zeros(len(traced.positions), int)
    for u, v, _ in traced.edges:
        degree[u] += 1
        degree[v] += 1
    return degree


@pytest.mark.parametrize("category", CATEGORIES)
def test_garment_skeletons_are_trees_with_leaves_at_extremities(category):
    for seed in SEEDS:
        garment = sample_garment(category, rng=seed)
        graph = skeleton_graph(garment.mask, category=category)
        assert nx.is_tree(graph), f"{category} seed {seed}: not a tree"
        assert len(leaves(graph)) >= 2
        assert list(graph.nodes) == list(range(graph.number_of_nodes()))
        distance = cv2.distanceTransform(garment.mask.astype(np.uint8), cv2.DIST_L2, 5)
        scale = np.sqrt(garment.mask.sum())
        for node, data in graph.nodes(data=True):
            x, y = np.rint(data["pos"]).astype(int)
            assert garment.mask[y, x], f"{category} seed {seed}: node {node} outside the garment"
            expected = "leaf" if graph.degree[node] == 1 else "junction"
            if graph.degree[node] == 2:
                expected = "inner"
            assert data["kind"] == expected
        for leaf in leaves(graph):
            x, y = np.rint(graph.nodes[leaf]["pos"]).astype(int)
            # An extremity: close to the outline compared with the garment's size (a rounded
            # end, like a sock's toe, ends its medial axis at the centre of its curve).
            assert distance[y, x] < 0.25 * scale, f"{category} seed {seed}: leaf {leaf} inland"


@pytest.mark.parametrize("category", ["short-sleeve-top", "trousers", "socks"])
def test_edge_paths_run_inside_the_mask_between_their_nodes(category):
    garment = sample_garment(category, rng=3)
    graph = skeleton_graph(garment.mask, resolution=None)
    inside = cv2.dilate(garment.mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    for u, v, data in graph.edges(data=True):
        path = np.asarray(data["path"])
        assert u < v
        assert np.abs(path[0] - np.asarray(graph.nodes[u]["pos"])).max() <= 1.0
        assert np.abs(path[-1] - np.asarray(graph.nodes[v]["pos"])).max() <= 1.0
        assert np.abs(np.diff(path, axis=0)).max() <= 1, "full-resolution paths are 8-connected"
        assert inside[path[:, 1], path[:, 0]].all()
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
        assert data["length"] == pytest.approx(steps, abs=1.0)


def test_leaves_lie_on_the_full_resolution_skeleton_pixels():
    garment = sample_garment("short-sleeve-top", rng=1)
    graph = skeleton_graph(garment.mask, resolution=None)
    on_path = {tuple(p) for _, _, d in graph.edges(data=True) for p in d["path"]}
    for leaf in leaves(graph):
        assert tuple(int(c) for c in graph.nodes[leaf]["pos"]) in on_path


def test_same_mask_gives_identical_graph():
    mask = sample_garment("long-sleeve-top", rng=4).mask
    a, b = skeleton_graph(mask), skeleton_graph(mask.copy())
    assert dict(a.nodes(data=True)) == dict(b.nodes(data=True))
    assert sorted(a.edges(data="length")) == sorted(b.edges(data="length"))


def test_graph_attributes():
    garment = sample_garment("vest", rng=0, image_size=(200, 120))
    graph = skeleton_graph(garment.mask, category="vest")
    assert graph.graph == {"kind": "skeleton", "image_size": (200, 120), "category": "vest"}


def test_short_spurs_from_a_rough_outline_are_pruned():
    mask = np.zeros((120, 200), np.uint8)
    cv2.rectangle(mask, (20, 50), (180, 70), 1, -1)
    for x in range(30, 170, 12):  # small bumps along the bar's edge
        cv2.circle(mask, (x, 49), 3, 1, -1)
    graph = skeleton_graph(mask.astype(bool), resolution=None, smooth_sigma=0)
    tips = sorted(graph.nodes[n]["pos"][0] for n in leaves(graph))
    assert len(leaves(graph)) <= 4, "only the bar's ends (and corners) are leaves"
    assert tips[0] < 40 and tips[-1] > 160


def test_inner_nodes_split_long_branches_evenly():
    mask = np.zeros((100, 300), bool)
    mask[40:60, 20:280] = True
    plain = skeleton_graph(mask, resolution=None)
    spaced = skeleton_graph(mask, resolution=None, inner_spacing=40.0)
    assert sum(1 for _, k in spaced.nodes(data="kind") if k == "inner") >= 4
    assert len(leaves(spaced)) == len(leaves(plain))
    lengths = [d for _, _, d in spaced.edges(data="length")]
    assert max(lengths) < 1.5 * 40.0
    total = lambda g: sum(d for _, _, d in g.edges(data="length"))  # noqa: E731
    assert total(spaced) == pytest.approx(total(plain), rel=0.02)


def test_ring_without_junctions_keeps_its_loop():
    mask = np.zeros((200, 200), np.uint8)
    cv2.circle(mask, (100, 100), 80, 1, -1)
    cv2.circle(mask, (100, 100), 60, 0, -1)
    graph = skeleton_graph(mask.astype(bool), resolution=None)
    assert len(nx.cycle_basis(graph)) == 1
    assert graph.number_of_nodes() >= 3
    assert all(degree == 2 for _, degree in graph.degree)


def test_small_holes_do_not_make_loops_but_a_large_hole_does():
    mask = sample_garment("short-sleeve-top", rng=2).mask.copy()
    ys, xs = np.nonzero(mask)
    cy, cx = int(ys.mean()), int(xs.mean())
    with_small = mask.copy()
    with_small[cy - 1 : cy + 2, cx - 1 : cx + 2] = False
    with_small[cy + 8, cx - 6] = False
    assert nx.is_tree(skeleton_graph(with_small))
    with_large = mask.copy()
    cv2.circle(with_large.view(np.uint8), (cx, cy), 10, 0, -1)
    graph = skeleton_graph(with_large, max_hole_area=0)
    assert len(nx.cycle_basis(graph)) == 1, "the loop around a real hole is kept"
    assert nx.is_connected(graph)


def test_a_loop_round_no_hole_closes_into_its_branch_end_and_one_round_a_hole_stays():
    mask = np.zeros((20, 40), bool)
    mask[2:18, 2:38] = True
    # A line whose end a climb closed into a diamond round one garment pixel (10, 21).
    skeleton = np.zeros_like(mask)
    skeleton[10, 5:21] = True
    skeleton[9, 21] = skeleton[11, 21] = skeleton[10, 22] = True
    closed = close_artefact_loops(skeleton, mask)
    assert ndimage.label(~closed)[1] == 1, "no region is enclosed any more"
    traced = trace_skeleton(closed)
    assert len(traced.edges) == 1 and len(traced.positions) == 2
    ends = sorted(traced.positions[:, 0].tolist())
    assert ends[0] == 5 and ends[1] >= 21, "the branch keeps its end where the ring was"
    # The same, with a loop round a hole of the mask joined to it: the loop stays.
    holed = mask.copy()
    holed[8:13, 28:33] = False
    ringed = skeleton.copy()
    ringed[6, 26:35] = ringed[14, 26:35] = ringed[6:15, 26] = ringed[6:15, 34] = True
    ringed[10, 23:26] = True
    closed = close_artefact_loops(ringed, holed)
    regions, n_regions = ndimage.label(~closed)
    assert n_regions == 2 and regions[10, 30] != regions[0, 0], "the hole is still ringed"
    # A skeleton without such loops is returned as it is.
    assert close_artefact_loops(closed, holed) is closed


def test_a_sleeve_end_closed_into_a_ring_by_thinning_is_a_leaf():
    # Tuning seed 10: the left cuff's corner climb met a thinned spur's end and closed a
    # ring a pixel round there (the plans' skeletons had no leaf at that sleeve).
    garment = sample_lying_garment("long-sleeve-top", rng=10, state="flat").garment
    size = float(np.sqrt(garment.mask.sum()))
    graph = skeleton_graph(garment.mask, inner_spacing=0.25 * size)
    assert nx.is_tree(graph)
    ends = np.array([graph.nodes[n]["pos"] for n in leaves(graph)])
    for name in ("sleeve_end_left", "sleeve_end_right"):
        gap = np.linalg.norm(ends - garment.keypoints[name], axis=1).min()
        assert gap < 0.1 * size, name


def test_a_corner_climb_whose_join_leaves_the_mask_is_dropped_not_left_isolated():
    # Tuning seed 200130 (a sleeve folded under): a convex corner that is its own ridge top,
    # a one-pixel spike, is joined straight to the skeleton, and the join crosses the table;
    # cut by the mask, the corner pixel was left as a node of degree 0.
    garment = sample_lying_garment("long-sleeve-top", rng=200130, state="sleeve_under").garment
    size = float(np.sqrt(garment.mask.sum()))
    graph = skeleton_graph(garment.mask, inner_spacing=0.25 * size)
    assert min(dict(graph.degree).values()) >= 1
    assert nx.is_connected(graph)


def test_joined_keeps_the_parts_that_hold_the_thinned_skeleton():
    skeleton = np.zeros((12, 20), bool)
    skeleton[6, 2:18] = True
    union = skeleton.copy()
    union[3, 9] = True  # touches no skeleton pixel: a cut climb
    union[7:10, 17] = True  # a climb that ends beside the skeleton
    joined = _joined(union, skeleton)
    assert not joined[3, 9]
    assert joined[7:10, 17].all() and (joined & skeleton).sum() == skeleton.sum()
    assert _joined(skeleton, skeleton) is skeleton


def test_junction_pixel_cluster_becomes_one_node():
    mask = np.zeros((201, 201), bool)
    mask[90:111, 10:191] = True
    mask[10:191, 90:111] = True
    graph = skeleton_graph(mask, resolution=None, smooth_sigma=0)
    junctions = [n for n, k in graph.nodes(data="kind") if k == "junction"]
    assert len(junctions) == 1
    assert graph.degree[junctions[0]] == 4


def test_tracer_joins_nodes_whose_pixels_touch():
    # A one-pixel spur touching the junction directly, and two nodes side by side.
    skeleton = np.zeros((9, 9), bool)
    skeleton[4, 1:8] = True  # a horizontal line
    skeleton[1:4, 4] = True  # a vertical branch from its middle
    skeleton[5, 4] = True  # a one-pixel spur below the junction
    traced = trace_skeleton(skeleton)
    degree = _degrees(traced)
    assert sorted(degree.tolist())[-1] == 4, "the junction has all four branches"
    assert (degree == 1).sum() == 4
    pair = np.zeros((5, 5), bool)
    pair[2, 1:3] = True  # two end points next to each other
    traced = trace_skeleton(pair)
    assert len(traced.positions) == 2 and len(traced.edges) == 1


def test_tracer_splits_parallel_branches_into_a_simple_graph():
    skeleton = np.zeros((12, 12), bool)
    skeleton[2, 2:10] = True
    skeleton[9, 2:10] = True
    skeleton[2:10, 2] = True
    skeleton[2:10, 9] = True
    skeleton[5, 0:2] = True  # two tails make two junctions joined by two branches
    skeleton[6, 10:12] = True
    traced = trace_skeleton(skeleton)
    graph = nx.Graph()
    graph.add_edges_from((u, v) for u, v, _ in traced.edges)
    assert len(traced.edges) == graph.number_of_edges(), "no parallel edges"
    assert len(nx.cycle_basis(graph)) == 1


def test_staircase_diagonal_is_not_a_junction():
    skeleton = np.zeros((10, 10), bool)
    for k in range(1, 8):  # a staircase: right, down, right, down ...
        skeleton[k, k] = skeleton[k, k + 1] = True
    traced = trace_skeleton(skeleton)
    assert len(traced.positions) == 2 and len(traced.edges) == 1


@pytest.mark.parametrize(
    ("mask", "error", "match"),
    [
        (np.zeros((50, 50), bool), MaskError, "no garment pixel"),
        (np.ones((50, 50), bool), MaskError, "all four image borders"),
        (np.zeros((50, 50), np.float32), MaskError, "bool"),
        (np.zeros((4, 50, 50), bool), MaskError, "2-D"),
    ],
)
def test_bad_masks(mask, error, match):
    with pytest.raises(error, match=match):
        skeleton_graph(mask)


def test_two_separate_garments_are_refused():
    mask = np.zeros((100, 200), bool)
    mask[20:80, 10:90] = True
    mask[20:80, 110:190] = True
    with pytest.raises(GraphError, match="2 separate regions"):
        skeleton_graph(mask)


def test_bad_options():
    mask = sample_garment("vest", rng=0).mask
    with pytest.raises(ValueError, match="resolution must be an integer in \\[32, inf\\)"):
        skeleton_graph(mask, resolution=8)
    with pytest.raises(ValueError, match="inner_spacing must be in \\[1, inf\\)"):
        skeleton_graph(mask, inner_spacing=0)


def test_traced_paths_cover_random_skeletons_in_eight_connected_steps():
    # Dense random pixels: junction clusters, touching nodes, loops and staircases at once.
    rng = np.random.default_rng(11)
    for _ in range(20):
        skeleton = rng.random((30, 40)) < 0.35
        traced = trace_skeleton(skeleton)
        nodes = {(int(x), int(y)) for x, y in traced.positions}
        assert all(skeleton[y, x] for x, y in nodes), "every node lies on the skeleton"
        pairs = set()
        for u, v, path in traced.edges:
            assert u < v and (u, v) not in pairs, "a simple graph, lower node id first"
            pairs.add((u, v))
            assert skeleton[path[:, 1], path[:, 0]].all()
            assert (np.abs(np.diff(path, axis=0)).max(axis=1) == 1).all(), "8-connected steps"
        # Every end point and isolated pixel (no other pixel among its 8 neighbours) is a node.
        count = cv2.filter2D(skeleton.view(np.uint8), -1, np.ones((3, 3)), borderType=0)
        ends = np.argwhere(skeleton & (count <= 2))
        assert len(ends) and all((int(c), int(r)) in nodes for r, c in ends)
