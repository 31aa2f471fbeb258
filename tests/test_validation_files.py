"""Files are input too: mutated graph and plan documents and hostile bytes through load_graph,
Plan.load, PickPlan.load and load_plan. Each load gives a valid graph / plan or a GraphError /
PlanError naming the path; what is saved is standard JSON."""

from __future__ import annotations

import copy
import json
import math
from functools import cache

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_validation_numbers import _mask
from test_validation_support import PROPERTY, within

from graphcloth.graphs import (
    GraphError,
    contour_graph,
    graph_to_json,
    load_graph,
    save_graph,
    skeleton_graph,
)
from planners.task import PickPlan, Plan, PlanError, fold_plan, load_plan
from planners.task.pick import Pick, Place
from planners.task.plan import Step, Target

FILES = settings(
    PROPERTY, max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


@cache
def _documents() -> dict[str, dict]:
    skeleton = skeleton_graph(_mask("short-sleeve-top", 64), category="short-sleeve-top")
    contour = contour_graph(_mask("vest", 64), n_nodes=8)
    pick = PickPlan(
        image_size=(64, 64),
        place=Place((0.5, 0.2, 0.1)),
        steps=(Pick(1, Target(3, (10.0, 12.0)), 1.2, (0.7, 0.1, 0.0), "chamfer", 0.5),),
    )
    return {
        "skeleton": graph_to_json(skeleton),
        "contour": graph_to_json(contour),
        "fold": fold_plan(skeleton).to_json(),
        "pick": pick.to_json(),
    }


JSON_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(-(10**20), 10**20),
        st.floats(allow_nan=False, allow_infinity=False),
        st.sampled_from([0.5, -1, 10**6, 1e308, 2.5]),
        st.text(max_size=4),
    ),
    lambda children: (
        st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=4), children, max_size=3)
    ),
    max_leaves=6,
)


def _paths(document, prefix=()):
    """Every (container, key) location in a document."""
    if isinstance(document, dict):
        for key, value in document.items():
            yield (*prefix, key)
            yield from _paths(value, (*prefix, key))
    elif isinstance(document, list):
        for index, value in enumerate(document[:4]):  # a few per list keeps the search small
            yield (*prefix, index)
            yield from _paths(value, (*prefix, index))


@st.composite
def mutated(draw, kind: str):
    """A valid document of ``kind`` with one field replaced, deleted or added."""
    document = copy.deepcopy(_documents()[kind])
    location = draw(st.sampled_from(list(_paths(document))))
    parent = document
    for key in location[:-1]:
        parent = parent[key]
    action = draw(st.sampled_from(["replace", "delete", "add"]))
    if action == "replace":
        parent[location[-1]] = draw(JSON_VALUES)
    elif action == "delete" or not isinstance(parent, dict):
        del parent[location[-1]]
    else:
        parent[draw(st.text(max_size=3))] = draw(JSON_VALUES)
    return document


def assert_valid_loaded_graph(graph: nx.Graph) -> None:
    width, height = graph.graph["image_size"]
    assert width >= 1 and height >= 1
    n = graph.number_of_nodes()
    assert sorted(graph.nodes) == list(range(n))
    for _, data in graph.nodes(data=True):
        x, y = data["pos"]
        assert -0.5 <= x <= width - 0.5 and -0.5 <= y <= height - 0.5
    for u, v, length in graph.edges(data="length"):
        assert u != v and math.isfinite(length) and length >= 0


def _write(tmp_path, document) -> object:
    path = tmp_path / "document.json"
    path.write_text(json.dumps(document))
    return path


def _refused(error, error_type, path) -> None:
    assert isinstance(error, error_type), repr(error)
    assert str(path) in str(error), f"message does not name the file: {error}"


@pytest.mark.parametrize("kind", ["skeleton", "contour"])
@given(data=st.data())
@FILES
def test_mutated_graph_documents(tmp_path, kind, data):
    path = _write(tmp_path, data.draw(mutated(kind)))
    graph, error = within(load_graph, path)
    if error is None:
        assert_valid_loaded_graph(graph)
    else:
        _refused(error, GraphError, path)


@pytest.mark.parametrize(("kind", "reader"), [("fold", Plan.load), ("pick", PickPlan.load)])
@given(data=st.data())
@FILES
def test_mutated_plan_documents(tmp_path, kind, reader, data):
    path = _write(tmp_path, data.draw(mutated(kind)))
    for load in (reader, load_plan):
        plan, error = within(load, path)
        if error is None:
            width, height = plan.image_size
            assert width >= 1 and height >= 1
            for step in plan.steps:
                x, y = step.pick.xy
                assert -0.5 <= x <= width - 0.5 and -0.5 <= y <= height - 0.5
        else:
            _refused(error, PlanError, path)


HOSTILE = [
    b"\xff\xfe\x00garbage",
    b"[" * 100_000,
    b'{"kind": "skeleton", "image_size": [1e400, 5], "nodes": [], "edges": []}',
    b'{"kind": "contour", "image_size": [NaN, 5], "nodes": [], "edges": []}',
    b'{"kind": "contour", "image_size": [' + b"9" * 5000 + b", 5]}",
    b"",
    b"null",
    b"[]",
]


@pytest.mark.parametrize("content", HOSTILE, ids=range(len(HOSTILE)))
@pytest.mark.parametrize(
    ("load", "error_type"),
    [
        (load_graph, GraphError),
        (Plan.load, PlanError),
        (PickPlan.load, PlanError),
        (load_plan, PlanError),
    ],
)
def test_hostile_bytes(tmp_path, content, load, error_type):
    path = tmp_path / "hostile.json"
    path.write_bytes(content)
    _, error = within(load, path)
    _refused(error, error_type, path)


@given(content=st.binary(max_size=64))
@FILES
def test_random_bytes(tmp_path, content):
    path = tmp_path / "random.json"
    path.write_bytes(content)
    for load, error_type in ((load_graph, GraphError), (load_plan, PlanError)):
        _, error = within(load, path)
        _refused(error, error_type, path)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (
            lambda d: d["edges"].append({"source": 0, "target": 999, "length": 1.0}),
            "999 is not a node",
        ),
        (lambda d: d["edges"].append({"source": 1, "target": 1, "length": 1.0}), "to itself"),
        (lambda d: d["edges"].append(dict(d["edges"][0])), "a second time"),
        (lambda d: d["nodes"][0].update(pos=[1e6, 0]), "outside the 64 x 64 image"),
        (lambda d: d["nodes"][0].update(pos=["a", 0]), r"nodes\[0\].pos\[0\] must be number"),
        (lambda d: d["nodes"][0].update(pos=[1, 2, 3]), "at most 2 items"),
        (lambda d: d["nodes"][0].update(kind="sleeve"), "must be one of"),
        (lambda d: d["nodes"][1].update(id=0), "appears twice"),
        (lambda d: d["nodes"][1].update(id=1.5), r"nodes\[1\].id must be integer"),
        (lambda d: d["edges"][0].update(length=-1), r"edges\[0\].length must be >= 0"),
        (lambda d: d.update(kind="mesh"), "kind must be one of"),
        (lambda d: d.update(image_size=[0, 64]), r"image_size\[0\] must be >= 1"),
        (lambda d: d["nodes"][0].update(kind="leaf"), "'leaf' in a contour graph"),
        (lambda d: d["edges"][0].update(path=[[1, 1]]), "only skeleton edges have a path"),
    ],
)
def test_each_broken_field_is_named(tmp_path, edit, match):
    document = copy.deepcopy(_documents()["contour"])
    edit(document)
    path = _write(tmp_path, document)
    with pytest.raises(GraphError, match=match):
        load_graph(path)


def test_what_is_saved_is_standard_json(tmp_path):
    graph = contour_graph(_mask("vest", 64), n_nodes=8)
    save_graph(graph, tmp_path / "graph.json")
    assert "NaN" not in (tmp_path / "graph.json").read_text()
    graph.nodes[0]["pos"] = (math.nan, 1.0)
    with pytest.raises(GraphError, match=r"graph.nodes\[0\].pos\[0\] must be a finite number"):
        save_graph(graph, tmp_path / "bad.json")
    plan = Plan("fold", None, (64, 64), ())
    plan.save(tmp_path / "plan.json")
    assert Plan.load(tmp_path / "plan.json") == plan
    step = Step(Target(0, (np.nan, 1.0)), Target(1, (1.0, 1.0)))
    with pytest.raises(PlanError, match=r"steps\[0\].pick.xy\[0\] must be a finite number"):
        Plan("fold", None, (64, 64), (step,)).save(tmp_path / "nan.json")
    assert not (tmp_path / "nan.json").exists()
