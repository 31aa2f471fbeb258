"""Every command the README documents, through ``graphcloth.cli.main``, with random option
values, paths and files: each run exits 0 with valid outputs, or exits 1 with one
``graphcloth: error:`` line; never a traceback, never past the time limit. The long commands
(simulation, experiments, training, benchmarks, datasets) are only given bad arguments."""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image
from test_validation_support import PROPERTY, time_limit

from graphcloth.cli import build_parser, main
from graphcloth.garments import sample_garment
from graphcloth.graphs import load_graph
from graphcloth.io import read_image
from planners.task import Plan

CLI = settings(PROPERTY, max_examples=20)


def run(argv: list[str]) -> tuple[int, str, str]:
    """``(exit status, stdout, stderr)`` of one command line, under the per-call time limit;
    a traceback (an exception out of ``main``) fails the test."""
    out, err = io.StringIO(), io.StringIO()
    with time_limit(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    stderr = err.getvalue()
    assert status in (0, 1), status
    if status == 1:
        lines = [line for line in stderr.splitlines() if line.startswith("graphcloth: error:")]
        assert len(lines) == 1, stderr
        assert len(lines[0]) > len("graphcloth: error: "), stderr
    return status, out.getvalue(), stderr


@cache
def _folder() -> Path:
    folder = Path(tempfile.mkdtemp(prefix="graphcloth-cli-"))
    garment = sample_garment("short-sleeve-top", rng=0, image_size=(72, 72))
    Image.fromarray(garment.mask.astype(np.uint8) * 255).save(folder / "mask.png")
    Image.fromarray(garment.image).save(folder / "image.png")
    other = sample_garment("short-sleeve-top", rng=1, image_size=(72, 72))
    Image.fromarray(other.mask.astype(np.uint8) * 255).save(folder / "mask2.png")
    (folder / "text.png").write_text("not an image")
    (folder / "empty.png").write_bytes(b"")
    (folder / "a-file").write_text("x")
    (folder / "a-folder").mkdir()
    return folder


def _input(name: str) -> str:
    return str(_folder() / name)


#: Output paths: fine ones (a missing folder is made), and ones that cannot be written.
def _output(kind: str, suffix: str) -> str:
    base = Path(tempfile.mkdtemp(dir=_folder()))
    return {
        "plain": str(base / f"out{suffix}"),
        "missing folder": str(base / "new" / "deeper" / f"out{suffix}"),
        "under a file": str(_folder() / "a-file" / f"out{suffix}"),
        "a folder": str(_folder() / "a-folder"),
    }[kind]


OUTPUTS = st.sampled_from(["plain", "missing folder", "under a file", "a folder"])
IMAGES = st.sampled_from(["mask.png", "image.png", "text.png", "empty.png", "missing.png"])
CATEGORY = st.sampled_from([None, "short-sleeve-top", "hat", "", "vest"])
VIZ = st.sampled_from([None, ".png", ".jpg", ".xyz", ""])


def _options(**values) -> list[str]:
    argv = []
    for name, value in values.items():
        if value is not None:
            argv += [f"--{name.replace('_', '-')}", str(value)]
    return argv


def _viz(suffix: str | None, kind: str) -> str | None:
    return None if suffix is None else _output(kind, suffix)


def _check_viz(path: str | None) -> None:
    if path is not None:
        assert read_image(path).shape[2] == 3


@given(
    kind=st.sampled_from(["skeleton", "contour", "other"]),
    image=IMAGES,
    nodes=st.sampled_from([None, "-1", "0", "3", "16", "2.5", "x"]),
    spacing=st.sampled_from([None, "nan", "inf", "-1", "0", "1e-9", "6", "x"]),
    category=CATEGORY,
    out=OUTPUTS,
    viz=VIZ,
    viz_place=OUTPUTS,
)
@CLI
def test_graph_command(kind, image, nodes, spacing, category, out, viz, viz_place):
    out_path, viz_path = _output(out, ".json"), _viz(viz, viz_place)
    argv = ["graph", _input(image), "--kind", kind, "--out", out_path]
    argv += ["--mask"] if image.startswith("mask") else []
    argv += _options(nodes=nodes, inner_spacing=spacing, category=category, viz=viz_path)
    status, stdout, _ = run(argv)
    if status == 0:
        graph = load_graph(out_path)
        assert f"{graph.number_of_nodes()} nodes" in stdout
        assert graph.graph.get("category") == category
        _check_viz(viz_path)


@given(
    image=IMAGES,
    category=CATEGORY,
    out=OUTPUTS,
    viz=VIZ,
    viz_place=OUTPUTS,
    doubtful=st.booleans(),
)
@CLI
def test_plan_fold_command(image, category, out, viz, viz_place, doubtful):
    out_path, viz_path = _output(out, ".json"), _viz(viz, viz_place)
    argv = ["plan", "fold", _input(image), "--out", out_path]
    argv += ["--mask"] if image.startswith("mask") else []
    argv += ["--accept-doubtful-mask"] if doubtful else []
    status, _, _ = run(argv + _options(category=category, viz=viz_path))
    if status == 0:
        plan = Plan.load(out_path)
        assert len(plan) >= 1 and plan.image_size == (72, 72)
        _check_viz(viz_path)


@given(
    target=st.sampled_from(["mask2.png", "mask.png", "text.png"]),
    nodes=st.sampled_from([None, "0", "4", "16", "-3", "1e3"]),
    steps=st.sampled_from([None, "0", "1", "3", "2.5", "-1"]),
    category=CATEGORY,
    out=OUTPUTS,
    viz=VIZ,
)
@CLI
def test_plan_flatten_command(target, nodes, steps, category, out, viz):
    out_path, viz_path = _output(out, ".json"), _viz(viz, "plain")
    argv = ["plan", "flatten", _input("mask.png"), _input(target), "--mask", "--out", out_path]
    status, _, _ = run(
        argv + _options(nodes=nodes, max_steps=steps, category=category, viz=viz_path)
    )
    if status == 0:
        plan = Plan.load(out_path)
        assert len(plan) <= int(steps or 4)
        _check_viz(viz_path)


def _array_file(kind: str, suffix: str) -> str:
    path = Path(tempfile.mkdtemp(dir=_folder())) / f"a{suffix}"
    arrays = {
        "float": np.full((72, 72), 0.9, np.float32),
        "int": np.ones((72, 72), np.int64),
        "3-D": np.zeros((4, 4, 4)),
        "object": np.array([{"a": 1}], dtype=object),
    }
    if kind == "broken":
        path.write_bytes(b"\x93NUMPY garbage")
    elif suffix == ".npy":
        np.save(path, arrays[kind], allow_pickle=True)
    else:
        Image.fromarray(np.ones((72, 72), np.uint8)).save(path)
    return str(path)


def _camera_file(kind: str) -> str | None:
    if kind == "none":
        return None
    path = Path(tempfile.mkdtemp(dir=_folder())) / "camera.json"
    path.write_text(
        {
            "NaN": '{"intrinsics": NaN, "camera_to_world": 1}',
            "missing keys": '{"camera": {"intrinsics": [[1, 0, 0]]}}',
            "list": "[1, 2]",
            "strings": '{"intrinsics": "x", "camera_to_world": "y"}',
            "not json": "{",
        }[kind]
    )
    return str(path)


@given(
    depth=st.sampled_from([("float", ".npy"), ("int", ".npy"), ("object", ".npy"),
                           ("broken", ".npy"), ("png", ".png")]),
    labels=st.sampled_from([("int", ".npy"), ("float", ".npy"), ("3-D", ".npy"), ("png", ".png")]),
    camera=st.sampled_from(["none", "NaN", "missing keys", "list", "strings", "not json"]),
    min_area=st.sampled_from([None, "0", "-5", "10", "x"]),
    strategy=st.sampled_from([None, "wrinkles", "nope"]),
)  # fmt: skip
@CLI
def test_plan_pick_command_refuses_bad_files(depth, labels, camera, min_area, strategy):
    out_path = _output("plain", ".json")
    argv = ["plan", "pick", _input("image.png"), "--out", out_path]
    argv += ["--depth", _array_file(*depth), "--labels", _array_file(*labels)]
    status, _, _ = run(
        argv + _options(camera=_camera_file(camera), min_area=min_area, strategy=strategy)
    )
    # None of these inputs holds a camera for a 72 x 72 image with areas on a table.
    assert status == 1


@given(
    image=st.sampled_from(["image.png", "text.png", "missing.png"]),
    out_suffix=st.sampled_from([".png", ".jpg", ".xyz"]),
    out=OUTPUTS,
    graphs=st.sampled_from([None, "plain", "under a file"]),
)
@settings(CLI, max_examples=8)
def test_segment_command(image, out_suffix, out, graphs):
    out_path = _output(out, out_suffix)
    graphs_path = None if graphs is None else _output(graphs, ".json")
    argv = ["segment", _input(image), "--out", out_path] + _options(graphs=graphs_path)
    status, _, _ = run(argv)
    if status == 0:
        labels = np.asarray(Image.open(out_path))
        assert labels.shape == (72, 72)
        if graphs_path is not None:
            assert isinstance(json.loads(Path(graphs_path).read_text()), list)


def _commands(parser: argparse.ArgumentParser, prefix: tuple[str, ...] = ()):
    """``(words, parser)`` of every leaf command."""
    subparsers = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subparsers:
        yield prefix, parser
        return
    for name, child in subparsers[0].choices.items():
        yield from _commands(child, (*prefix, name))


def _numeric_options():
    for words, parser in _commands(build_parser()):
        for action in parser._actions:
            if action.type in (int, float) and action.option_strings:
                yield pytest.param(words, action.option_strings[-1], id=" ".join(words))


@pytest.mark.parametrize(("words", "option"), list(_numeric_options()))
def test_every_numeric_option_refuses_a_word(words, option):
    """Argparse's own refusals are one-line errors with exit 1 too (not its exit 2)."""
    status, _, stderr = run([*words, option, "twelve"])
    assert status == 1 and option in stderr


@pytest.mark.parametrize(
    "argv",
    [
        ["graph"],
        ["plan"],
        ["no-such-command"],
        ["graph", "x.png", "--out", "g.json", "--no-such-option"],
        ["plan", "fold", "x.png", "--out", "p.json", "--category", "hat"],
        ["plan", "flatten", "a.png", "b.png", "--out", "p.json", "--category", "hat"],
        ["graph", "x.png", "--out", "g.json", "--category", "hat"],
    ],
)
def test_usage_errors_are_one_line(argv):
    status, _, stderr = run(argv)
    assert status == 1 and "graphcloth: error:" in stderr


def test_graph_refuses_nodes_with_skeleton():
    status, _, stderr = run(
        ["graph", _input("mask.png"), "--mask", "--nodes", "8", "--out", _output("plain", ".j")]
    )
    assert status == 1 and "--nodes" in stderr and "contour" in stderr


def test_unwritable_outputs_name_the_path():
    blocked = _output("under a file", ".json")
    status, _, stderr = run(["graph", _input("mask.png"), "--mask", "--out", blocked])
    assert status == 1 and "a-file" in stderr
    status, _, stderr = run(
        ["plan", "fold", _input("mask.png"), "--mask", "--out", _output("plain", ".json"),
         "--viz", _output("plain", ".xyz")]
    )  # fmt: skip
    assert status == 1 and ".xyz" in stderr


@pytest.mark.parametrize(
    ("options", "named"),
    [
        (["--scenes", "0"], "--scenes"),
        (["--workers", "0"], "--workers"),
        (["--size", "0", "10"], "--size"),
        (["--items", "towel", "hat"], "hat"),
        (["--seed", "-1"], "--seed"),
    ],
)
def test_dataset_piles_refuses_before_rendering(options, named):
    status, _, stderr = run(["dataset", "piles", "--out", _output("plain", ""), *options])
    assert status == 1 and named in stderr


def test_demo_refuses_an_output_folder_under_a_file():
    status, _, stderr = run(["demo", "--out", str(_folder() / "a-file" / "demo")])
    assert status == 1 and "a-file" in stderr
