"""plan_in_frame applies the one-garment rule once and plans on the garment it keeps (the
image path, on a photograph mask that has passed it, not at all); garment_skeleton_graph on
garment_in_box's output is skeleton_graph, option for option."""

import cv2
import networkx as nx
import numpy as np
import pytest

from graphcloth.framed_fold import plan_in_frame
from graphcloth.garments import sample_garment
from graphcloth.garments.photo import corrupt_photo
from graphcloth.garments.states import sample_lying_garment
from graphcloth.graphs import GraphError, skeleton_graph
from graphcloth.graphs.region import garment_in_box
from graphcloth.graphs.skeleton import garment_skeleton_graph
from graphcloth.photo_mask import estimate_garment_mask
from graphcloth.planning import fold_plan_from_image


def _same(a: nx.Graph, b: nx.Graph) -> bool:
    return (
        list(a.nodes(data=True)) == list(b.nodes(data=True))
        and list(a.edges(data=True)) == list(b.edges(data=True))
        and a.graph == b.graph
    )


def _with_speck(mask: np.ndarray) -> np.ndarray:
    """``mask`` with a 2 x 2 speck in the corner farthest from the garment."""
    specked = mask.copy()
    ys, xs = np.nonzero(mask)
    y = 1 if ys.mean() > mask.shape[0] / 2 else mask.shape[0] - 3
    x = 1 if xs.mean() > mask.shape[1] / 2 else mask.shape[1] - 3
    specked[y : y + 2, x : x + 2] = True
    return specked


OPTIONS = (
    {},
    {"smooth_sigma": 0.5, "inner_spacing": 7.0},
    {"resolution": 64, "min_branch_length": 2.0, "category": "short-sleeve-top"},
    {"resolution": 48, "max_hole_area": 0.0},
)


@pytest.mark.parametrize("options", OPTIONS)
def test_garment_skeleton_graph_is_skeleton_graph_with_each_option(options):
    default = None
    for seed in range(3):
        mask = _with_speck(sample_lying_garment("short-sleeve-top", rng=seed).garment.mask)
        graph = garment_skeleton_graph(garment_in_box(mask), **options)
        assert _same(graph, skeleton_graph(mask, **options)), seed
        if seed == 0:
            default = skeleton_graph(mask)
            # Each option set changes the graph: the options reach the builder.
            assert _same(graph, default) == (options == {})


def test_garment_skeleton_graph_checks_its_options_as_skeleton_graph_does():
    found = garment_in_box(sample_lying_garment("trousers", rng=0).garment.mask)
    with pytest.raises(ValueError, match="smooth_sigma"):
        garment_skeleton_graph(found, smooth_sigma=-1.0)
    with pytest.raises(ValueError, match="resolution"):
        garment_skeleton_graph(found, resolution=8)


def test_plan_in_frame_plans_on_the_garment_without_its_specks():
    for category, state in (
        ("short-sleeve-top", "sleeve_under"),
        ("trousers", "flat"),
        ("towel", "corner_under"),
    ):
        lying = sample_lying_garment(category, rng=1, state=state)
        mask, up = lying.garment.mask, tuple(lying.up)
        clean = plan_in_frame(mask, category, up)
        specked = plan_in_frame(_with_speck(mask), category, up)
        assert specked.plan == clean.plan and specked.doubts == clean.doubts, category
        assert _same(specked.skeleton, clean.skeleton), category


def test_plan_in_frame_refuses_two_garments():
    two = np.zeros((200, 300), bool)
    two[20:80, 20:100] = True
    two[120:180, 180:280] = True
    with pytest.raises(GraphError, match="separate regions"):
        plan_in_frame(two, "towel", (0.0, -1.0))


def test_a_photograph_mask_has_passed_the_rule_so_the_image_path_plans_as_plan_in_frame():
    # fold_plan_from_image plans on the photograph mask without applying the rule again:
    # estimate_garment_mask's mask is the rule's garment, with the box and area it finds.
    for category, seed, kinds in (
        ("short-sleeve-top", 3, ("shadow",)),
        ("trousers", 4, ("jpeg",)),
        ("skirt", 5, ("noise", "blur")),
    ):
        garment = sample_garment(category, rng=seed, image_size=(320, 240))
        image = corrupt_photo(garment.image, garment.mask, rng=seed, kinds=kinds)
        mask = estimate_garment_mask(image).mask
        found, box, area = garment_in_box(mask)
        np.testing.assert_array_equal(found, mask)
        assert box == cv2.boundingRect(mask.view(np.uint8))
        assert area == cv2.countNonZero(mask.view(np.uint8))
        result = fold_plan_from_image(image, accept_doubtful_mask=True)
        framed = plan_in_frame(mask, result.category, result.up)
        assert result.plan == framed.plan, category
        assert _same(result.skeleton, framed.skeleton), category
