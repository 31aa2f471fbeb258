"""The long commands (``sim``, ``experiment``, ``bench``, ``dataset``) and ``plan
pick``, ``segment``, ``report`` past argparse: odd numbers that parse (NaN, inf, negative,
huge), odd paths and odd file contents reach the library's checks. Each run exits 1 with one
``graphcloth: error:`` line (no traceback), or exits 0 with a valid result; the real runs are
the tiniest (one problem set of four, one picked pile); each under the per-call time limit.

The commands whose smallest real run takes minutes (a simulated episode, an experiment, a
rendered dataset) are given at least one odd value per run, so that they refuse
before the work: the property is that the refusal comes, in one line, whatever the odd value.
"""

from __future__ import annotations

import csv
import json
import tempfile
from functools import cache
from pathlib import Path

import cv2
import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from test_validation_cli import CLI, OUTPUTS, _folder, _output, run

from planners.task.pick import PickPlan

#: Numbers as a user might type them: each parses as an ``int`` or ``float`` or not at all.
ODD_INTS = st.sampled_from(["-1", "0", "1", "2", "99999999999999999999", "2.5", "1e3"])
ODD_FLOATS = st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e-9", "1e300", "0.05"])
ODD_SEEDS = st.sampled_from(["-1", "0", "1", "4294967296", "99999999999999999999", "1.5"])


def _is_int(text: str, low: int, high: int) -> bool:
    try:
        return low <= int(text) <= high
    except ValueError:
        return False


def _file(name: str, content: str | bytes) -> str:
    path = Path(tempfile.mkdtemp(dir=_folder())) / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return str(path)


#: Config files (``--config``) that no command accepts: every field check is reached.
BAD_CONFIGS = {
    "missing": lambda: str(_folder() / "no-such-config.toml"),
    "not toml": lambda: _file("c.toml", "this is = = not toml"),
    "not json": lambda: _file("c.json", "{"),
    "json list": lambda: _file("c.json", "[1, 2]"),
    "unknown field": lambda: _file("c.toml", "no_such_field = 1\n"),
    "nan": lambda: _file("c.json", '{"timeout_s": NaN}'),
    "negative": lambda: _file("c.toml", "timeout_s = -1.0\n"),
    "string": lambda: _file("c.toml", 'timeout_s = "soon"\n'),
    "huge int": lambda: _file("c.json", '{"timeout_s": 1' + "0" * 400 + "}"),
    "bytes": lambda: _file("c.toml", b"\xff\xfe\x00garbage"),
    "a folder": lambda: str(_folder() / "a-folder"),
}
CONFIGS = st.sampled_from([None, *BAD_CONFIGS])


def _config(kind: str | None) -> list[str]:
    return [] if kind is None else ["--config", BAD_CONFIGS[kind]()]


def _refused(argv: list[str]) -> str:
    status, _, stderr = run(argv)
    assert status == 1, f"{argv} was accepted"
    return stderr


# --- sim -----------------------------------------------------------------------------------


@given(
    task=st.sampled_from(["fold", "flatten"]),
    garment=st.sampled_from(["towel", "hat", "", "short-sleeve-top"]),
    seed=ODD_SEEDS,
    steps=st.sampled_from([None, "-1", "0", "2", "99999999999999999999"]),
    config=CONFIGS,
    out=OUTPUTS,
)
@CLI
def test_sim_fold_and_flatten_refuse_odd_values(task, garment, seed, steps, config, out):
    valid = (
        garment in ("towel", "short-sleeve-top")
        and _is_int(seed, 0, 2**31 - 1)
        and (steps is None or task == "fold" or _is_int(steps, 1, 1000))
        and config is None
        and out in ("plain", "missing folder")
    )
    assume(not valid)  # a valid run is a simulated episode (minutes), not this test's subject
    argv = ["sim", task, "--garment", garment, "--seed", seed, "--no-video"]
    argv += ["--out", _output(out, "")] + _config(config)
    if steps is not None and task == "flatten":
        argv += ["--steps", steps]
    _refused(argv)


@given(
    items=ODD_INTS,
    seed=ODD_SEEDS,
    attempts=st.sampled_from([None, "-1", "0", "1e3"]),
    strategy=st.sampled_from([None, "wrinkles", "nope"]),
    config=CONFIGS,
    out=OUTPUTS,
)
@settings(CLI, max_examples=6)
def test_sim_store_refuses_odd_values(items, seed, attempts, strategy, config, out):
    valid = (
        _is_int(items, 1, 7)
        and _is_int(seed, 0, 2**31 - 1)
        and (attempts is None)
        and strategy in (None, "wrinkles")
        and config is None
        and out in ("plain", "missing folder")
    )
    assume(not valid)
    argv = ["sim", "store", "--items", items, "--seed", seed, "--no-video"]
    argv += ["--out", _output(out, "")] + _config(config)
    argv += [] if attempts is None else ["--attempts", attempts]
    argv += [] if strategy is None else ["--strategy", strategy]
    _refused(argv)


# --- experiment ----------------------------------------------------------------------------


@given(
    name=st.sampled_from(["fold", "flatten"]),
    seed=ODD_SEEDS,
    trials=st.sampled_from([None, "-1", "0", "99999999999999999999"]),
    garments=st.sampled_from([None, ["towel"], ["hat"], ["towel", "towel"]]),
    config=CONFIGS,
    out=OUTPUTS,
)
@CLI
def test_experiment_fold_and_flatten_refuse_odd_values(name, seed, trials, garments, config, out):
    valid = (
        _is_int(seed, 0, 2**31 - 1)
        and (trials is None or _is_int(trials, 1, 1000))
        and garments in (None, ["towel"])
        and config is None
        and out in ("plain", "missing folder")
    )
    assume(not valid)
    argv = ["experiment", name, "--quick", "--seed", seed, "--out", _output(out, "")]
    argv += _config(config) + ([] if trials is None else ["--trials", trials])
    argv += [] if garments is None else ["--garments", *garments]
    _refused(argv)


@given(
    name=st.sampled_from(["storage", "sorting"]),
    seed=ODD_SEEDS,
    count=ODD_INTS,
    out=OUTPUTS,
)
@settings(CLI, max_examples=12)
def test_other_experiments_refuse_odd_values(name, seed, count, out):
    option = {"storage": "--trials", "sorting": "--train-items"}
    # any count and any non-negative seed may be accepted: then it would run the experiment
    valid = _is_int(seed, 0, 10**30) and _is_int(count, 1, 10**30) and out != "under a file"
    assume(not valid)
    argv = ["experiment", name, "--quick", "--seed", seed, option[name], count]
    _refused(argv + ["--out", _output(out, "")])


@given(
    size=st.sampled_from([("320", "240"), ("0", "240"), ("-16", "240"), ("321", "240"),
                          ("99999999999999999999", "16")]),
    roi=st.sampled_from([None, ("0", "0", "-1", "5"), ("0", "0", "99999", "99999")]),
)  # fmt: skip
@settings(CLI, max_examples=4)
def test_experiment_segmentation_refuses_odd_sizes(size, roi):
    assume(size != ("320", "240") or roi is not None)
    argv = ["experiment", "segmentation", "--quick", "--out", _output("plain", "")]
    argv += ["--working-size", *size] + ([] if roi is None else ["--roi", *roi])
    _refused(argv)


# --- bench ---------------------------------------------------------------------------------


@given(
    timeout=ODD_FLOATS,
    runs=st.sampled_from(["-1", "0", "1", "99999999999999999999"]),
    problems=st.sampled_from(["box_obstacle", "random", "nope"]),
    count=st.sampled_from(["-1", "0", "1", "99999999999999999999"]),
    seed=ODD_SEEDS,
    planner=st.sampled_from(["RRTConnect", "nope"]),
    out=OUTPUTS,
)
@settings(CLI, max_examples=8)
def test_bench_motion_with_odd_values(timeout, runs, problems, count, seed, planner, out):
    # a valid run plans the four box_obstacle problems, or one random problem, once each
    out_path = _output(out, ".csv")
    argv = ["bench", "motion", "--problems", problems, "--random-count", count]
    argv += ["--timeout", timeout, "--runs", runs, "--seed", seed, "--planner", planner]
    argv += ["--out", out_path, "--fresh"]
    status, stdout, _ = run(argv)
    if status == 0:
        rows = list(csv.DictReader(Path(out_path).open()))
        expected = 4 if problems == "box_obstacle" else int(count)
        assert len(rows) == expected * int(runs)
        assert {row["planner"] for row in rows} == {planner}
        for row in rows:
            assert row["success"] in ("True", "False")
            if row["success"] == "True":
                assert float(row["plan_time_s"]) <= float(timeout) + 0.05


# --- dataset -------------------------------------------------------------------------------


@given(
    scenes=ODD_INTS,
    seed=ODD_SEEDS,
    size=st.sampled_from([("64", "48"), ("0", "48"), ("-64", "48"), ("99999999999999999999", "48"),
                          ("64", "1")]),
    workers=st.sampled_from(["1", "0", "-2", "99999999999999999999"]),
    items=st.sampled_from([None, ["towel"], ["towel", "hat"], [""]]),
    out=OUTPUTS,
)  # fmt: skip
@settings(CLI, max_examples=16)
def test_dataset_piles_refuses_odd_values(scenes, seed, size, workers, items, out):
    valid = (
        _is_int(scenes, 1, 10**6)
        and _is_int(seed, 0, 2**31 - 1)
        and size == ("64", "48")
        and workers == "1"
        and items in (None, ["towel"])
        and out in ("plain", "missing folder")
    )
    assume(not valid)  # a valid run renders scenes (tens of seconds each)
    argv = ["dataset", "piles", "--scenes", scenes, "--seed", seed, "--size", *size]
    argv += ["--workers", workers, "--out", _output(out, ""), "--no-progress"]
    argv += [] if items is None else ["--items", *items]
    _refused(argv)


# --- plan pick -----------------------------------------------------------------------------


@cache
def _pile() -> Path:
    """Two areas on the default camera's 640 x 480 image; area 2 lies nearer the camera."""
    folder = Path(tempfile.mkdtemp(dir=_folder()))
    labels = np.zeros((480, 640), np.uint8)
    labels[100:300, 100:300] = 1
    labels[150:350, 350:560] = 2
    depth = np.full((480, 640), 1.30, np.float32)
    depth[labels == 1] = 1.28
    depth[labels == 2] = 1.25
    cv2.imwrite(str(folder / "rgb.png"), np.full((480, 640, 3), 90, np.uint8))
    cv2.imwrite(str(folder / "labels.png"), labels)
    np.save(folder / "depth.npy", depth)
    return folder


def _depth(kind: str) -> str:
    depth = np.load(_pile() / "depth.npy")
    depth = {
        "good": depth,
        "nan": np.where(depth < 1.26, np.nan, depth).astype(np.float32),
        "inf": np.full_like(depth, np.inf),
        "negative": -depth,
        "zero": np.zeros_like(depth),
        "huge": np.full_like(depth, 1e30),
        "small": depth[:10, :10],
    }[kind]
    path = Path(tempfile.mkdtemp(dir=_folder())) / "depth.npy"
    np.save(path, depth)
    return str(path)


@given(
    depth=st.sampled_from(["good", "nan", "inf", "negative", "zero", "huge", "small"]),
    min_area=st.sampled_from([None, "-5", "0", "1", "99999999999999999999"]),
    strategy=st.sampled_from(["centroid", "chamfer", "filter_chain", "highest", "wrinkles"]),
    order=st.sampled_from(["top", "cluster"]),
    graph=st.sampled_from(["skeleton", "contour", "none"]),
)
@settings(CLI, max_examples=10)
def test_plan_pick_with_odd_depths_and_options(depth, min_area, strategy, order, graph):
    folder, out_path = _pile(), _output("plain", ".json")
    argv = ["plan", "pick", str(folder / "rgb.png"), "--depth", _depth(depth)]
    argv += ["--labels", str(folder / "labels.png"), "--strategy", strategy, "--order", order]
    argv += ["--graph", graph, "--out", out_path]
    argv += [] if min_area is None else ["--min-area", min_area]
    status, _, _ = run(argv)
    if status == 0:
        plan = PickPlan.load(out_path)
        # the pile's two areas, each picked at most once
        assert plan.steps, "a plan written with exit 0 must hold a pick"
        assert len({step.area for step in plan.steps}) == len(plan.steps)
        assert {step.area for step in plan.steps} <= {1, 2}
        for step in plan.steps:
            assert 0.0 < step.depth <= 20.0  # metres: a reading in front of the camera
            x, y = step.pick.xy
            assert 0 <= x < 640 and 0 <= y < 480


# --- segment -------------------------------------------------------------------------------


@given(
    threads=st.sampled_from([None, "1"]),
    depth=st.sampled_from([None, "good", "nan", "small", "text", "huge"]),
    model=st.sampled_from([None, "missing", "text", "empty"]),
)
@settings(CLI, max_examples=6)
def test_segment_with_odd_options(threads, depth, model):
    out_path = _output("plain", ".png")
    argv = ["segment", str(_pile() / "rgb.png"), "--out", out_path]
    argv += [] if threads is None else ["--threads", threads]
    if depth is not None:
        argv += ["--depth", _file("d.npy", "not numpy") if depth == "text" else _depth(depth)]
    if model is not None:
        argv += ["--model", {"missing": str(_folder() / "none.safetensors"),
                             "text": _file("m.safetensors", "not weights"),
                             "empty": _file("m.safetensors", b"")}[model]]  # fmt: skip
    status, _, _ = run(argv)
    if status == 0:
        labels = cv2.imread(out_path, cv2.IMREAD_UNCHANGED)
        assert labels.shape == (480, 640)


# --- report --------------------------------------------------------------------------------


def _folder_of(kind: str) -> str:
    base = Path(tempfile.mkdtemp(dir=_folder()))
    if kind == "missing":
        return str(base / "none")
    if kind == "a file":
        return _file("results.csv", "a,b\n1,2\n")
    if kind == "junk json":
        (base / "results.json").write_text("{")
        (base / "history.json").write_text('{"loss": [NaN, "x"]}')
    if kind == "junk csv":
        (base / "results.csv").write_bytes(b"\xff\xfe,,,\n")
    if kind == "bench":
        rows = [
            {"planner": "RRTConnect", "problem": "p", "run": 0, "success": True,
             "plan_time_s": 0.01, "simplify_time_s": 0.001, "path_length": 1.0},
        ]  # fmt: skip
        with (base / "bench.csv").open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    return str(base)


@given(
    folder=st.sampled_from(["missing", "a file", "empty", "junk json", "junk csv", "bench"]),
    out=st.sampled_from([None, "plain", "under a file"]),
)
@settings(CLI, max_examples=12)
def test_report_with_odd_folders(folder, out):
    argv = ["report", _folder_of(folder)]
    out_path = None if out is None else _output(out, "")
    argv += [] if out_path is None else ["--out", out_path]
    status, stdout, _ = run(argv)
    if status == 0:
        written = [line.removeprefix("wrote ") for line in stdout.splitlines()]
        written = [path for path in written if path.endswith(".png")]
        assert written and all(cv2.imread(path) is not None for path in written)


def test_report_of_a_folder_without_results_is_a_one_line_error():
    stderr = _refused(["report", _folder_of("empty")])
    assert "graphcloth: error:" in stderr


def test_config_files_that_break_the_schema_name_the_file():
    for kind in ("unknown field", "nan", "string"):
        path = BAD_CONFIGS[kind]()
        stderr = _refused(["sim", "fold", "--config", path, "--out", _output("plain", "")])
        assert Path(path).name in stderr or "timeout_s" in stderr or "no_such_field" in stderr
    assert json.loads("[1]") == [1]


# --- train ---------------------------------------------------------------------------------


@given(
    model=st.sampled_from([["mvgrl", "--graph", "skeleton"], ["simclr", "--input", "masked"]]),
    option=st.sampled_from(["--epochs", "--per-category", "--threads", "--nproc", "--seed"]),
    value=st.sampled_from(["-1", "0", "99999999999999999999"]),
    out=OUTPUTS,
)
@settings(CLI, max_examples=8)
def test_train_refuses_odd_values(model, option, value, out):
    # 0 is a seed, 10**20 a seed, epoch count or thread count that would start to train
    valid = (option == "--seed" and value != "-1") or (
        option in ("--epochs", "--threads") and value == "99999999999999999999"
    )
    assume(not valid or out == "under a file")
    argv = ["train", *model, "--quick", option, value]
    _refused(argv + ["--out", _output(out, "")])


@given(
    epochs=st.sampled_from(["-1", "0", "2.5"]),
    per_category=st.sampled_from(["-1", "0", "99999999999999999999"]),
)
@settings(CLI, max_examples=3)
def test_train_encoder_and_category_refuse_odd_values(epochs, per_category):
    _refused(["train", "encoder", "--epochs", epochs, "--out", _output("plain", "")])
    _refused(["train", "category", "--per-category", per_category, "--out", _output("plain", "")])


def test_train_refuses_more_processes_than_it_can_start():
    argv = ["train", "mvgrl", "--graph", "skeleton", "--quick", "--nproc", "99999999999999999999"]
    stderr = _refused(argv + ["--out", _output("plain", "")])
    assert "nproc must be an integer in [1, 1024]" in stderr
