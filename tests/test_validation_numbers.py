"""Numbers that are not numbers (NaN, +-inf, 0, negative, huge, fractional counts) and values of
the wrong type, through every numeric parameter of the graph builders, task planners, garments,
IK and cameras: each call returns a valid result or is refused naming the parameter."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_validation_support import ODD_NUMBERS, ODD_TYPES, PROPERTY, refused_naming, within

from graphcloth.garments import sample_garment
from graphcloth.graphs import contour_graph, skeleton_graph
from planners.task import PlanError, flatten_plan, fold_plan
from robots.camera import PinholeCamera, overhead_camera
from robots.checks import ArgumentTypeError, ArgumentValueError
from robots.kinematics import IKError, solve_ik

ANY_VALUE = st.one_of(ODD_NUMBERS, ODD_TYPES, st.integers(-5, 200), st.floats(-5, 200))


@cache
def _mask(category: str = "short-sleeve-top", size: int = 96, seed: int = 0) -> np.ndarray:
    return sample_garment(category, rng=seed, image_size=(size, size)).mask


def assert_valid_graph(graph, mask: np.ndarray, *, reach: float) -> None:
    """Nodes 0..N-1 with finite positions within ``reach`` px of a garment pixel."""
    height, width = mask.shape
    assert graph.graph["image_size"] == (width, height)
    n = graph.number_of_nodes()
    assert n >= 1 and set(graph.nodes) == set(range(n))
    garment = np.argwhere(mask)[:, ::-1]
    for _, data in graph.nodes(data=True):
        xy = np.asarray(data["pos"], float)
        assert np.isfinite(xy).all()
        assert np.min(np.linalg.norm(garment - xy, axis=1)) <= reach
    for u, v, length in graph.edges(data="length"):
        assert u != v and math.isfinite(length) and length >= 0


def assert_valid_plan(plan, graph, place_graph=None) -> None:
    """Every step picks and places existing nodes at their positions, inside the image."""
    width, height = plan.image_size
    place_graph = graph if place_graph is None else place_graph
    for step in plan.steps:
        for target, source in ((step.pick, graph), (step.place, place_graph)):
            assert target.node in source
            assert np.allclose(target.xy, source.nodes[target.node]["pos"])
            assert -0.5 <= target.xy[0] <= width - 0.5 and -0.5 <= target.xy[1] <= height - 0.5


SKELETON_OPTIONS = ("resolution", "min_branch_length", "inner_spacing", "max_hole_area")


@pytest.mark.parametrize("name", [*SKELETON_OPTIONS, "smooth_sigma"])
@given(value=ANY_VALUE)
@PROPERTY
def test_skeleton_graph_options(name, value):
    mask = _mask()
    graph, error = within(skeleton_graph, mask, **{name: value})
    if error is None:
        # The blur rounds concave corners, so nodes there may lie up to about smooth_sigma
        # working pixels outside the garment (the skeleton_graph docstring says so).
        sigma = float(value) if name == "smooth_sigma" else 1.0
        assert_valid_graph(graph, mask, reach=max(2.0, sigma))
    else:
        refused_naming(error, name)


def test_hangs_of_the_issue_are_refused():
    mask = _mask()
    for options in ({"smooth_sigma": math.inf}, {"inner_spacing": 1e-9}, {"smooth_sigma": 1e9}):
        _, error = within(skeleton_graph, mask, **options)
        refused_naming(error, next(iter(options)))
    graph, error = within(skeleton_graph, mask, inner_spacing=1.0)
    assert error is None and graph.number_of_nodes() > 20


@given(value=ANY_VALUE)
@PROPERTY
def test_contour_graph_node_count(value):
    mask = _mask()
    graph, error = within(contour_graph, mask, n_nodes=value)
    if error is None:
        assert graph.number_of_nodes() == value
        assert_valid_graph(graph, mask, reach=1.0)
    else:
        refused_naming(error, "n_nodes")


@cache
def _skeleton():
    return skeleton_graph(_mask(), category="short-sleeve-top")


@given(up=st.one_of(st.tuples(ODD_NUMBERS, ODD_NUMBERS), ODD_TYPES, st.tuples(ODD_NUMBERS)))
@PROPERTY
def test_fold_plan_up(up):
    skeleton = _skeleton()
    plan, error = within(fold_plan, skeleton, up=up)
    if error is None:
        assert len(plan) == 4  # a short-sleeve top, any up direction that is one
        assert_valid_plan(plan, skeleton)
    elif not isinstance(error, PlanError):
        refused_naming(error, "up")


def test_nan_up_is_refused_not_planned():
    skeleton = _skeleton()
    with pytest.raises(ValueError, match="up must be finite"):
        fold_plan(skeleton, up=(math.nan, math.nan))
    with pytest.raises(ValueError, match="up must be finite"):
        fold_plan(skeleton, category=None, up=(math.nan, math.nan))
    tiny = fold_plan(skeleton, up=(0.0, -1e-300))
    assert tiny == fold_plan(skeleton)


@given(category=st.one_of(ODD_TYPES, st.sampled_from(["trousers", "cape", "vest", ""])))
@PROPERTY
def test_fold_plan_category(category):
    skeleton = _skeleton()
    plan, error = within(fold_plan, skeleton, category=category)
    if error is None:
        assert_valid_plan(plan, skeleton)
    elif not isinstance(error, PlanError) or "category" not in str(error):
        assert "needs a node" in str(error) or "category" in str(error), error


@cache
def _contours():
    return (
        contour_graph(_mask("vest", 64, 0), n_nodes=16),
        contour_graph(_mask("vest", 64, 1), n_nodes=16),
    )


@pytest.mark.parametrize("name", ["max_steps", "min_error", "min_separation", "flap_width"])
@given(value=ANY_VALUE)
@PROPERTY
def test_flatten_plan_options(name, value):
    current, target = _contours()
    plan, error = within(flatten_plan, current, target, **{name: value})
    if error is None:
        assert_valid_plan(plan, current, target)
        if name == "max_steps":
            assert len(plan) <= value
    else:
        refused_naming(error, name)


def test_fractional_step_count_is_refused():
    current, target = _contours()
    with pytest.raises(TypeError, match="max_steps must be an integer"):
        flatten_plan(current, target, max_steps=2.5)


@given(done=st.one_of(ODD_TYPES, st.lists(st.integers(-20, 40), max_size=4)))
@PROPERTY
def test_flatten_plan_done_targets(done):
    current, target = _contours()
    plan, error = within(flatten_plan, current, target, done_targets=done)
    if error is None:
        assert_valid_plan(plan, current, target)
    else:
        refused_naming(error, "done_targets")


@pytest.mark.parametrize(
    "name", ["fill", "max_rotation_deg", "image_size", "rng", "deform", "category"]
)
@given(value=st.one_of(ANY_VALUE, st.tuples(ODD_NUMBERS, ODD_NUMBERS)))
@PROPERTY
def test_sample_garment_options(name, value):
    options = {"rng": 0, "image_size": (48, 48), name: value}
    category = options.pop("category", "vest")
    garment, error = within(sample_garment, category, **options)
    if error is None:
        assert garment.mask.any() and garment.image.shape[:2] == garment.mask.shape
    else:
        refused_naming(error, name.split("_")[0] if name == "image_size" else name)


# --- IK and cameras --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def left():
    from robots.baxter import load_baxter

    return load_baxter("left")


def _reachable(left) -> np.ndarray:
    return left.forward_kinematics(left.neutral())


@pytest.mark.parametrize(
    "name", ["damping", "position_tolerance", "angle_tolerance", "restarts", "max_iterations"]
)
@given(value=st.one_of(ODD_NUMBERS, ODD_TYPES))
@PROPERTY
def test_solve_ik_options(left, name, value):
    options = {"restarts": 1, "max_iterations": 20, "rng": 0, name: value}
    if name in ("restarts", "max_iterations") and isinstance(value, int) and value > 50:
        options[name] = 50  # keep the test short; huge counts are valid, only slow
    solution, error = within(solve_ik, left, _reachable(left), **options)
    if error is None:
        assert left.within_limits(solution.q)
    elif not isinstance(error, IKError):
        refused_naming(error, name)


@given(axis=st.one_of(st.tuples(ODD_NUMBERS, ODD_NUMBERS, ODD_NUMBERS), ODD_TYPES))
@PROPERTY
def test_solve_ik_axis(left, axis):
    target = _reachable(left)[:3, 3]
    options = {"mode": "top_down", "restarts": 2, "max_iterations": 40, "rng": 0}
    solution, error = within(solve_ik, left, target, axis=axis, **options)
    if error is None:
        assert left.within_limits(solution.q)
    elif isinstance(error, IKError):
        assert "inf mm" not in str(error) and "nan" not in str(error)
    else:
        refused_naming(error, "axis")


def test_tiny_axis_is_a_direction(left):
    target = _reachable(left)[:3, 3] + np.array([0.05, 0.0, -0.1])
    tiny = solve_ik(left, target, mode="top_down", axis=(0, 0, -1e-300), rng=0)
    assert tiny.q.tolist() == solve_ik(left, target, mode="top_down", rng=0).q.tolist()


@given(rng=st.one_of(ODD_NUMBERS, ODD_TYPES, st.integers(0, 2**40)))
@PROPERTY
def test_solve_ik_rng(left, rng):
    options = {"restarts": 1, "max_iterations": 20}
    solution, error = within(solve_ik, left, _reachable(left), rng=rng, **options)
    if error is None:
        assert left.within_limits(solution.q)
    elif not isinstance(error, IKError):
        refused_naming(error, "rng")


@given(offset=st.lists(st.floats(-4.0, 4.0), min_size=7, max_size=7))
@PROPERTY
def test_solve_ik_answers_within_limits_from_any_start(left, offset):
    q0 = left.neutral() + np.asarray(offset)
    solution, error = within(
        solve_ik, left, _reachable(left), q0=q0, restarts=1, max_iterations=30, rng=0
    )
    if error is None:
        assert left.within_limits(solution.q)
    elif not isinstance(error, IKError):
        refused_naming(error, "q0")
        assert not left.within_limits(q0)


def test_start_outside_the_limits_is_refused(left):
    q0 = left.neutral()
    q0[0] = left.upper[0] + 0.5
    target = left.forward_kinematics(q0)  # reached at once by q0 itself
    with pytest.raises(ValueError, match=r"q0 is outside the joint limits: left_s0"):
        solve_ik(left, target, q0=q0)


@pytest.mark.parametrize("name", ["width", "height", "fovy_deg", "near", "far"])
@given(value=st.one_of(ODD_NUMBERS, ODD_TYPES))
@PROPERTY
def test_camera_options(name, value):
    options = {"width": 64, "height": 48, "fovy_deg": 60.0, "pose": np.eye(4), name: value}
    camera, error = within(PinholeCamera, **options)
    if error is None:
        assert np.isfinite(camera.intrinsics).all()
        point = camera.pixel_to_world(10.0, 10.0, 1.0)
        assert np.allclose(camera.world_to_pixel(point), [10.0, 10.0, 1.0])
    else:
        refused_naming(error, name)


@given(height=st.one_of(ODD_NUMBERS, ODD_TYPES))
@PROPERTY
def test_overhead_camera_height(height):
    camera, error = within(overhead_camera, (0.9, 0.0, -0.15), height)
    if error is None:
        assert camera.pose[2, 3] > -0.15
    else:
        refused_naming(error, "height_above")


@pytest.mark.parametrize(
    ("field", "value"),
    [("epochs", -1), ("epochs", 2.5), ("batch_size", 0), ("crop", 24), ("mask_ratio", 1.0)],
)
def test_encoder_pretraining_refuses_an_odd_schedule_by_name(field, value):
    from graphcloth.segment.pretrain import PretrainConfig

    with pytest.raises((ArgumentValueError, ArgumentTypeError), match=field):
        PretrainConfig(**{field: value})


def test_a_synthetic_dataset_of_absurd_size_is_refused_before_any_garment_is_drawn(tmp_path):
    from graphcloth.datasets.synthetic_rep_fashion import MAX_PER_CATEGORY, rep_fashion

    with pytest.raises(ArgumentValueError, match="per_category must be an integer in"):
        rep_fashion(tmp_path, per_category=MAX_PER_CATEGORY + 1, progress=False)
    assert not any(tmp_path.iterdir())
