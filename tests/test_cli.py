"""The command line: each command on the bundled examples, and one-line errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

import graphcloth
from graphcloth.cli import UsageError, is_user_error, main
from graphcloth.demo import EXAMPLES
from graphcloth.graphs import load_graph
from planners.task import Plan


def test_graph_command_writes_json_and_picture(tmp_path, capsys):
    image = EXAMPLES / "short-sleeve-top.jpg"
    for kind in ("skeleton", "contour"):
        out, viz = tmp_path / f"{kind}.json", tmp_path / f"{kind}.png"
        assert (
            main(["graph", str(image), "--kind", kind, "--out", str(out), "--viz", str(viz)]) == 0
        )
        graph = load_graph(out)
        assert graph.graph["kind"] == kind and graph.number_of_nodes() > 2
        assert viz.stat().st_size > 0
    assert "contour graph: 64 nodes" in capsys.readouterr().out


def test_plan_commands(tmp_path):
    out = tmp_path / "fold.json"
    image = EXAMPLES / "long-sleeve-top.jpg"
    args = ["plan", "fold", str(image), "--category", "long-sleeve-top", "--out", str(out)]
    assert main([*args, "--viz", str(tmp_path / "fold.png")]) == 0
    assert len(Plan.load(out)) == 3
    out = tmp_path / "flatten.json"
    current, target = EXAMPLES / "flatten-current.jpg", EXAMPLES / "flatten-target.jpg"
    assert main(["plan", "flatten", str(current), str(target), "--out", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert plan["kind"] == "flatten" and 1 <= len(plan["steps"]) <= 4


def test_demo_writes_plans_and_overview(tmp_path):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "demo.png").stat().st_size > 0
    assert len(Plan.load(tmp_path / "short-sleeve-top-fold-plan.json")) == 4
    assert len(Plan.load(tmp_path / "trousers-fold-plan.json")) == 2


@pytest.mark.parametrize(
    "args",
    [
        ["graph", "missing.png", "--out", "g.json"],
        ["plan", "fold", "{blank}", "--out", "p.json"],
        ["plan", "fold", "{blank}", "--mask", "--out", "p.json"],
        ["experiment", "flatten", "--quick", "--trials", "0", "--out", "t"],
    ],
)
def test_errors_print_one_line_without_traceback(tmp_path, args):
    blank = tmp_path / "blank.png"
    blank.write_bytes((EXAMPLES / "trousers.jpg").read_bytes()[:200])  # a truncated file
    args = [a.replace("{blank}", str(blank)) for a in args]
    result = subprocess.run(
        [sys.executable, "-m", "graphcloth.cli", *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("graphcloth: error:"), result.stderr
    assert "Traceback" not in result.stderr


def test_console_script_is_installed():
    script = Path(sys.executable).parent / "graphcloth"
    result = subprocess.run([str(script), "--help"], capture_output=True, text=True)
    assert result.returncode == 0 and "plan" in result.stdout
    as_module = subprocess.run(
        [sys.executable, "-m", "graphcloth", "--help"], capture_output=True, text=True
    )
    assert as_module.returncode == 0 and as_module.stdout == result.stdout


def test_only_library_and_file_errors_are_user_errors():
    from graphcloth.graphs import GraphError
    from graphcloth.io import ImageReadError
    from graphcloth.masks import MaskError
    from planners.motion import GoalUnreachable, MotionPlanningError, PlannerTimeout
    from planners.task import PlanError
    from robots.kinematics import IKError
    from robots.simulation import SimulationError

    for error in (
        GraphError("no leaf"), MaskError("empty"), PlanError("no plan"), IKError("far"),
        GoalUnreachable("far"), PlannerTimeout("slow", None), MotionPlanningError("blocked"),
        SimulationError("diverged"), ImageReadError("truncated"), UsageError("--steps 0"),
        FileNotFoundError("missing.toml"), PermissionError("read-only"),
    ):  # fmt: skip
        assert is_user_error(error), type(error).__name__
    for error in (ValueError("x"), RuntimeError("x"), KeyError("x"), TypeError("x")):
        assert not is_user_error(error), type(error).__name__


def test_a_bug_shows_its_traceback(tmp_path, monkeypatch):
    import graphcloth.cli.demo

    def broken(out):
        raise RuntimeError("a bug in the library")

    monkeypatch.setattr(graphcloth.cli.demo, "run_demo", broken)
    with pytest.raises(RuntimeError, match="a bug in the library"):
        main(["demo", "--out", str(tmp_path)])


def test_the_demo_images_are_package_data():
    from importlib import resources

    shipped = resources.files("graphcloth").joinpath("data", "examples")
    names = {"short-sleeve-top.jpg", "long-sleeve-top.jpg", "trousers.jpg"}
    names |= {"flatten-current.jpg", "flatten-target.jpg"}
    for name in names:
        assert shipped.joinpath(name).is_file(), name
    # the demo reads them from the package, not from the source tree's examples/ folder
    assert EXAMPLES == Path(str(shipped))
    assert EXAMPLES.is_relative_to(Path(graphcloth.__file__).parent)
    for package in ("graphcloth", "planners", "robots"):
        assert resources.files(package).joinpath("py.typed").is_file(), package
