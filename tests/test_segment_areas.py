"""Areas -> masks -> contour and skeleton graphs with depth on the nodes; the area bookkeeping."""

import numpy as np
import pytest

from graphcloth.segment.areas import area_graphs, draw_area_graphs
from graphcloth.segment.interface import Segmentation, relabel_areas
from graphcloth.segment.methods import FelzenszwalbSegmenter
from graphcloth.segment.supervised import supervised_targets


def _two_rectangles() -> tuple[Segmentation, np.ndarray]:
    labels = np.zeros((80, 120), dtype=np.int32)
    labels[10:40, 10:60] = 1
    labels[45:75, 50:110] = 2
    depth = np.full(labels.shape, 1.0, dtype=np.float32)
    depth[labels == 1] = 0.97
    depth[labels == 2] = 0.95
    return Segmentation(labels=labels, confidence=np.array([0.9, 0.8]), method="hand"), depth


def test_every_area_gets_graphs_with_its_depth_on_the_nodes():
    segmentation, depth = _two_rectangles()
    areas = area_graphs(segmentation, depth, contour_nodes=16)
    assert [a.area for a in areas] == [1, 2]
    for found, expected in zip(areas, (0.97, 0.95), strict=True):
        assert found.depth == pytest.approx(expected)
        for graph in (found.contour, found.skeleton):
            assert graph.number_of_nodes() >= 2
            for _, data in graph.nodes(data=True):
                x, y = (int(round(c)) for c in data["pos"])
                assert (
                    found.mask[min(max(y, 0), 79), min(max(x, 0), 119)] or data["kind"] == "contour"
                )
                # Contour nodes sit on the boundary next to the table (depth 1.0): the area's own
                # depth is kept, not the table's.
                assert data["depth"] == pytest.approx(expected)
    assert areas[0].contour.number_of_nodes() == 16
    image = draw_area_graphs(np.zeros((80, 120, 3), np.uint8), areas)
    assert image.shape == (80, 120, 3) and image[25, 30].any()


def test_nodes_carry_no_depth_without_a_depth_image():
    segmentation, _ = _two_rectangles()
    areas = area_graphs(segmentation)
    assert all(d["depth"] is None for a in areas for _, d in a.skeleton.nodes(data=True))
    with pytest.raises(ValueError, match="must match"):
        area_graphs(segmentation, np.ones((5, 5), np.float32))


def test_relabel_splits_unconnected_parts_and_drops_small_ones():
    areas = np.zeros((20, 20), dtype=np.int32)
    areas[:5, :5] = 7  # one class in two separate parts
    areas[10:20, 10:20] = 7
    areas[0, 19] = 3  # a one-pixel speck
    scores = np.full(areas.shape, 0.5)
    scores[10:20, 10:20] = 1.0
    found = relabel_areas(areas, scores, min_area=4, method="hand")
    assert found.n_areas == 2
    assert (found.labels == 1).sum() == 100 and (found.labels == 2).sum() == 25
    assert found.confidence.tolist() == pytest.approx([1.0, 0.5])
    assert found.labels[0, 19] == 0


def test_supervised_targets_mark_boundaries_between_items_only():
    instances = np.zeros((10, 12), dtype=np.int32)
    instances[2:8, 1:6] = 1
    instances[2:8, 6:11] = 2
    target = supervised_targets(instances, 1)
    assert target[0, 0] == 0
    assert target[5, 3] == 1  # interior of item 1
    assert target[5, 5] == 2 and target[5, 6] == 2  # on each side of the shared edge
    assert target[5, 1] == 1  # item 1's edge on the table is no item boundary


def test_felzenszwalb_removes_the_table_and_finds_the_two_cloths_as_largest_areas():
    rng = np.random.default_rng(0)
    rgb = np.empty((96, 128, 3), dtype=np.uint8)
    rgb[:] = (150, 100, 60)
    rgb[20:70, 15:60] = (30, 60, 200)
    rgb[30:80, 70:115] = (220, 220, 40)
    rgb = np.clip(rgb + rng.normal(0, 3, rgb.shape), 0, 255).astype(np.uint8)
    found = FelzenszwalbSegmenter().segment(rgb)
    # Thin rings of blended colour along the cloths' edges are segments of their own.
    assert found.n_areas >= 2
    assert (found.labels == 0).sum() >= 0.95 * (96 * 128 - 2 * 50 * 45)
    assert {found.labels[45, 35], found.labels[55, 90]} == {1, 2}
