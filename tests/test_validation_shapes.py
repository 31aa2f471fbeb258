"""Degenerate and random shapes: one rule for "no garment / several garments / too small" in
every graph entry point, and valid graphs and plans for everything that passes it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_validation_numbers import assert_valid_graph, assert_valid_plan
from test_validation_support import PROPERTY, within

from graphcloth.graphs import GraphError, contour_graph, single_garment, skeleton_graph
from graphcloth.graphs.contour import outer_contour
from planners.task import PlanError, flatten_plan, fold_plan, leaf_parent

SIZE = 28


def _canvas() -> np.ndarray:
    return np.zeros((SIZE, SIZE), bool)


def _pixel() -> np.ndarray:
    mask = _canvas()
    mask[10, 10] = True
    return mask


def _line(width: int) -> np.ndarray:
    mask = _canvas()
    mask[10 : 10 + width, 4:24] = True
    return mask


def _blob() -> np.ndarray:
    mask = _canvas()
    mask[10:13, 10:13] = True
    return mask


def _two_blobs() -> np.ndarray:
    mask = _canvas()
    mask[4:12, 4:12] = True
    mask[16:24, 16:24] = True
    return mask


def _disk() -> np.ndarray:
    rows, cols = np.mgrid[:SIZE, :SIZE]
    return (rows - 14) ** 2 + (cols - 14) ** 2 <= 7**2


ENTRY_POINTS = {
    "skeleton_graph": lambda mask: skeleton_graph(mask, resolution=None, smooth_sigma=0),
    "skeleton_graph (defaults)": skeleton_graph,
    "contour_graph": lambda mask: contour_graph(mask, n_nodes=8),
    "outer_contour": outer_contour,
}


@pytest.mark.parametrize(
    ("mask", "match"),
    [
        (_pixel(), "too small"),
        (_line(1), "too small"),
        (_line(2), "too small"),
        (_two_blobs(), "2 separate regions"),
    ],
    ids=["pixel", "1-px line", "2-px line", "two equal blobs"],
)
@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
def test_one_rule_in_every_entry_point(entry, mask, match):
    with pytest.raises(GraphError, match=match):
        ENTRY_POINTS[entry](mask)


@pytest.mark.parametrize("mask", [_blob(), _disk(), _line(3)], ids=["3x3 blob", "disk", "line"])
def test_smallest_garments_give_graphs_and_fold_plans_or_plan_errors(mask):
    contour = contour_graph(mask, n_nodes=8)
    assert_valid_graph(contour, mask, reach=1.0)
    skeleton = skeleton_graph(mask, resolution=None, smooth_sigma=0)
    assert_valid_graph(skeleton, mask, reach=1.0)
    plan, error = within(fold_plan, skeleton)
    if error is None:
        assert len(plan) >= 1
        assert_valid_plan(plan, skeleton)
    else:
        assert isinstance(error, PlanError)


def test_a_one_node_skeleton_cannot_be_folded():
    skeleton = skeleton_graph(_disk(), resolution=None, smooth_sigma=0)
    assert skeleton.number_of_nodes() == 1
    for category in (None, "short-sleeve-top", "trousers"):
        with pytest.raises(PlanError, match="no branch: nothing to fold"):
            fold_plan(skeleton, category=category)


def test_leaf_parent_needs_a_branch_end():
    skeleton = skeleton_graph(_disk(), resolution=None, smooth_sigma=0)
    with pytest.raises(PlanError, match="node 0 is not the end of a branch"):
        leaf_parent(skeleton, 0)
    with pytest.raises(PlanError, match="node 7 is not the end of a branch"):
        leaf_parent(skeleton, 7)


def test_specks_are_dropped_not_counted_as_garments():
    mask = _disk()
    mask[0, 0] = True  # one pixel of segmentation noise: 0.7 % of the disk
    assert not single_garment(mask)[0, 0]
    assert contour_graph(mask, n_nodes=8).graph == contour_graph(_disk(), n_nodes=8).graph


@st.composite
def shapes(draw) -> np.ndarray:
    """Unions of one to three rectangles and disks on a small canvas."""
    mask = _canvas()
    rows, cols = np.mgrid[:SIZE, :SIZE]
    for _ in range(draw(st.integers(1, 3))):
        y, x = draw(st.integers(0, SIZE - 1)), draw(st.integers(0, SIZE - 1))
        if draw(st.booleans()):
            h, w = draw(st.integers(1, 14)), draw(st.integers(1, 14))
            mask[y : y + h, x : x + w] = True
        else:
            mask |= (rows - y) ** 2 + (cols - x) ** 2 <= draw(st.integers(0, 8)) ** 2
    return mask


NOISE = st.lists(st.booleans(), min_size=12 * 12, max_size=12 * 12).map(
    lambda bits: np.array(bits, bool).reshape(12, 12)
)


@given(mask=st.one_of(shapes(), NOISE))
@settings(PROPERTY, max_examples=100)
def test_random_shapes(mask):
    garment, rule = within(single_garment, mask)
    graphs = {name: within(entry, mask) for name, entry in ENTRY_POINTS.items()}
    if rule is not None:
        for name, (_, error) in graphs.items():
            assert type(error) is type(rule) and str(error) == str(rule), name
        return
    contour, error = graphs["contour_graph"]
    if error is None:
        assert_valid_graph(contour, garment, reach=1.0)
        plan, error = within(flatten_plan, contour, contour)
        assert error is None and len(plan) == 0  # already flat
    else:
        assert "boundary pixels" in str(error)
    for name in ("skeleton_graph", "skeleton_graph (defaults)"):
        skeleton, error = graphs[name]
        if error is None:
            assert_valid_graph(skeleton, garment, reach=2.0)
            plan, error = within(fold_plan, skeleton)
            if error is None:
                assert_valid_plan(plan, skeleton)
            else:
                assert isinstance(error, PlanError)
        else:
            assert isinstance(error, GraphError) and "working resolution" in str(error)
