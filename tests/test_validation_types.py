"""Types and shapes: lists where strings are expected, strings where poses or joint vectors are
expected, vectors of the wrong length, graphs without pos or image_size. Each is refused with a
TypeError / ValueError that names the argument."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_validation_numbers import _contours, _mask, _skeleton
from test_validation_support import ODD_TYPES, PROPERTY, refused_naming, within

from graphcloth.graphs import GraphError, check_graph, contour_graph, skeleton_graph, to_pyg
from graphcloth.masks import MaskError
from planners.task import PlanError, attach_grasp_node, flatten_plan, fold_plan
from robots.camera import look_at, overhead_camera

VECTORS = st.one_of(
    ODD_TYPES,
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=8),
    st.lists(st.text(max_size=2), min_size=1, max_size=3),
)


@pytest.fixture(scope="module")
def left():
    from robots.baxter import load_baxter

    return load_baxter("left")


@given(mask=st.one_of(ODD_TYPES, st.lists(st.lists(st.booleans(), max_size=3), max_size=3)))
@PROPERTY
def test_masks_of_the_wrong_type(mask):
    for build in (skeleton_graph, contour_graph):
        graph, error = within(build, mask)
        assert graph is None and isinstance(error, MaskError)
        assert "mask" in str(error)


@pytest.mark.parametrize("build", [skeleton_graph, contour_graph])
@given(category=st.one_of(ODD_TYPES, st.sampled_from(["vest", "socks"])))
@PROPERTY
def test_category_must_be_a_string(build, category):
    graph, error = within(build, _mask(), category=category)
    if error is None:
        assert category is None or (isinstance(category, str) and category)
        assert graph.graph["category"] == category
    else:
        refused_naming(error, "category")


def _without(graph: nx.Graph, what: str) -> nx.Graph:
    broken = graph.copy()
    if what == "image_size":
        del broken.graph["image_size"]
    elif what == "pos":
        del broken.nodes[0]["pos"]
    elif what == "string pos":
        broken.nodes[0]["pos"] = "12"
    elif what == "nan pos":
        broken.nodes[0]["pos"] = (np.nan, 1.0)
    elif what == "ids":
        broken = nx.relabel_nodes(broken, {0: 100})
    return broken


BROKEN = ["image_size", "pos", "string pos", "nan pos", "ids"]


@pytest.mark.parametrize("what", BROKEN)
def test_graphs_without_what_planners_read(what):
    skeleton = _without(_skeleton(), what)
    current, target = _contours()
    with pytest.raises(PlanError, match="skeleton"):
        fold_plan(skeleton)
    with pytest.raises(PlanError, match="current"):
        flatten_plan(_without(current, what), target)
    with pytest.raises(GraphError):
        check_graph(skeleton)
    with pytest.raises(GraphError):
        to_pyg(skeleton)


@given(graph=st.one_of(ODD_TYPES, st.just(nx.DiGraph())))
@PROPERTY
def test_planners_refuse_non_graphs(graph):
    current, target = _contours()
    for call, name in (
        (lambda: fold_plan(graph), "skeleton"),
        (lambda: flatten_plan(graph, target), "current"),
        (lambda: flatten_plan(current, graph), "target"),
    ):
        _, error = within(call)
        refused_naming(error, name)


def test_planners_refuse_the_other_graph_kind():
    current, _ = _contours()
    with pytest.raises(PlanError, match="skeleton must be a skeleton graph"):
        fold_plan(current)
    with pytest.raises(PlanError, match="current must be a contour graph"):
        flatten_plan(_skeleton(), current)


@given(xy=VECTORS, radius=st.one_of(ODD_TYPES, st.floats(allow_nan=True)))
@PROPERTY
def test_attach_grasp_node(xy, radius):
    graph = _skeleton()
    attached, error = within(attach_grasp_node, graph, xy, radius=radius)
    if error is None:
        assert attached.node in attached.graph
    else:
        assert "xy" in str(error) or "radius" in str(error), error


@given(q=VECTORS)
@PROPERTY
def test_joint_vectors(left, q):
    pose, error = within(left.forward_kinematics, q)
    if error is None:
        assert pose.shape == (4, 4) and np.isfinite(pose).all()
    else:
        refused_naming(error, "configuration")


@given(target=VECTORS, mode=st.sampled_from(["pose", "top_down"]))
@PROPERTY
def test_ik_targets(left, target, mode):
    from robots.kinematics import IKError, solve_ik

    solution, error = within(
        solve_ik, left, target, mode=mode, restarts=1, max_iterations=20, rng=0
    )
    if error is None:
        assert left.within_limits(solution.q)
    elif not isinstance(error, IKError):
        refused_naming(error, "IK target")


@given(q0=VECTORS)
@PROPERTY
def test_ik_starts(left, q0):
    from robots.kinematics import IKError, solve_ik

    target = left.forward_kinematics(left.neutral())
    solution, error = within(solve_ik, left, target, q0=q0, restarts=0, max_iterations=20)
    if error is None:
        assert left.within_limits(solution.q)
    elif not isinstance(error, IKError):
        assert "configuration" in str(error) or "q0" in str(error), error


@given(eye=VECTORS)
@PROPERTY
def test_camera_vectors(eye):
    pose, error = within(look_at, eye, (0.0, 0.0, 0.0))
    if error is None:
        assert np.allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3))
    else:
        assert "eye" in str(error) or "coincide" in str(error) or "parallel" in str(error)
    camera = overhead_camera((0.9, 0.0, -0.15), 1.3)
    _, error = within(camera.pixel_to_world, eye, 10.0, 1.0)
    if error is not None:
        assert "u" in str(error)
    _, error = within(camera.world_to_pixel, eye)
    if error is not None:
        assert "points" in str(error) or "behind the camera" in str(error)


def test_flags_and_choices_are_refused_when_merely_truthy_or_unknown():
    from graphcloth.pipeline.store_config import StoreConfig
    from robots.checks import ArgumentTypeError, ArgumentValueError
    from robots.cloth_model import ClothSolver, Fabric

    with pytest.raises(ArgumentTypeError, match="fabric self_collision must be True or False"):
        Fabric(self_collision=float("nan"))
    with pytest.raises(ArgumentTypeError, match="solver sleep must be True or False"):
        ClothSolver(sleep="x")
    with pytest.raises(ArgumentValueError, match="strategy must be one of"):
        StoreConfig(strategy="x")
    with pytest.raises(ArgumentValueError, match="graph must be one of"):
        StoreConfig(graph=1.0)
    assert StoreConfig(fallback_strategy=None, graph="none").graph == "none"
