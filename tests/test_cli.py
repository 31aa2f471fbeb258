"""The command line: each command on the bundled examples, and one-line errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from graphcloth.cli import main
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
