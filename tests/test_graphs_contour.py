"""Contour graphs: rings of evenly spaced nodes on the mask boundary."""

import cv2
import networkx as nx
import numpy as np
import pytest

from graphcloth.garments import CATEGORIES, sample_garment
from graphcloth.graphs import GraphError, contour_graph, node_positions


def _boundary_pixels(mask: np.ndarray) -> np.ndarray:
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return max(contours, key=len)[:, 0, :].astype(float)


@pytest.mark.parametrize("category", CATEGORIES)
@pytest.mark.parametrize("n_nodes", [16, 64])
def test_contour_nodes_are_an_even_ring_on_the_boundary(category, n_nodes):
    garment = sample_garment(category, rng=7)
    graph = contour_graph(garment.mask, n_nodes=n_nodes, category=category)
    assert graph.number_of_nodes() == n_nodes
    assert all(degree == 2 for _, degree in graph.degree)
    assert nx.is_connected(graph) and len(nx.cycle_basis(graph)) == 1
    assert all(graph.has_edge(i, (i + 1) % n_nodes) for i in range(n_nodes))
    positions = node_positions(graph)
    boundary = _boundary_pixels(garment.mask)
    nearest = np.sqrt(((positions[:, None, :] - boundary[None]) ** 2).sum(axis=2)).min(axis=1)
    assert nearest.max() <= 0.75, "nodes lie on the segments joining boundary pixels"
    lengths = np.array([graph.edges[i, (i + 1) % n_nodes]["length"] for i in range(n_nodes)])
    np.testing.assert_allclose(
        lengths, np.linalg.norm(positions - np.roll(positions, -1, axis=0), axis=1), atol=1e-2
    )
    # Even by arc length: no chord is longer than the arc spacing, and most are about it.
    spacing = np.linalg.norm(boundary - np.roll(boundary, -1, axis=0), axis=1).sum() / n_nodes
    assert lengths.max() <= spacing * 1.01
    if n_nodes >= 64:
        assert np.median(lengths) > 0.85 * spacing
    assert graph.graph == {
        "kind": "contour",
        "image_size": garment.image_size,
        "category": category,
    }


def test_ring_runs_clockwise_on_screen_from_the_top():
    mask = np.zeros((100, 100), bool)
    mask[20:80, 30:70] = True
    positions = node_positions(contour_graph(mask, n_nodes=8))
    assert positions[0][1] == positions[:, 1].min()
    x, y = positions[:, 0], positions[:, 1]
    assert np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y) > 0


@pytest.mark.parametrize(
    ("n_nodes", "error", "match"),
    [
        (2, ValueError, r"n_nodes must be an integer in \[3, inf\)"),
        (10_000, GraphError, "n_nodes=10000 exceeds the"),
        (8.0, TypeError, "n_nodes must be an integer"),
    ],
)
def test_bad_node_counts(n_nodes, error, match):
    with pytest.raises(error, match=match):
        contour_graph(sample_garment("vest", rng=0).mask, n_nodes=n_nodes)
