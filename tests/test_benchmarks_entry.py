"""Every benchmark can be run by ``benchmarks/run_all.py`` (``make bench``), which calls each
``bench_*.py``'s ``main`` with the arguments it was given (e.g. ``--quick``)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).resolve().parent.parent / "benchmarks").glob("bench_*.py"))


def _main(path: Path) -> ast.FunctionDef:
    tree = ast.parse(path.read_text())
    (main,) = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"]
    return main


@pytest.mark.parametrize("path", BENCHMARKS, ids=lambda p: p.stem)
def test_main_takes_the_arguments_run_all_passes_and_parses_them(path: Path) -> None:
    main = _main(path)
    assert [a.arg for a in main.args.args] == ["argv"], f"{path.name}: main(argv) expected"
    parses = [
        call
        for call in ast.walk(main)
        if isinstance(call, ast.Call)
        and isinstance(call.func, ast.Attribute)
        and call.func.attr == "parse_args"
    ]
    assert parses, f"{path.name}: main parses no arguments"
    assert all(
        len(call.args) == 1 and isinstance(call.args[0], ast.Name) and call.args[0].id == "argv"
        for call in parses
    ), f"{path.name}: parse_args must be given argv"
    assert '"--quick"' in path.read_text(), f"{path.name}: make bench --quick passes --quick"
