"""No plain ``raise ValueError`` / ``raise TypeError`` in the library: every refusal is one of
its documented types (``robots.checks.ArgumentValueError`` / ``ArgumentTypeError`` for
arguments, or the module's own type: ``GraphError``, ``PlanError``, ``MaskError``, ...), so
that the command line reports it in one line rather than as a bug (see README "Errors")."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

from graphcloth.cli import is_user_error

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("graphcloth", "planners", "robots")
PLAIN = frozenset({"ValueError", "TypeError"})


def plain_raises(source: str) -> list[int]:
    """Lines of ``source`` that raise Python's own ``ValueError`` or ``TypeError``
    (``raise ValueError(...)``, ``raise TypeError``, ``raise builtins.ValueError(...)``)."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Raise) or node.exc is None:
            continue
        target = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
        if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name):
            name = target.attr if target.value.id == "builtins" else None
        else:
            name = target.id if isinstance(target, ast.Name) else None
        if name in PLAIN:
            lines.append(node.lineno)
    return sorted(lines)


def library_files() -> list[str]:
    return sorted(
        path.relative_to(ROOT).as_posix()
        for package in PACKAGES
        for path in (ROOT / package).rglob("*.py")
    )


def test_the_finder_sees_every_form_of_a_plain_raise():
    source = (
        "import builtins\n"
        "def f(x):\n"
        "    if x:\n"
        "        raise ValueError(f'x is {x}')\n"
        "    raise TypeError\n"
        "def g():\n"
        "    raise builtins.ValueError('no')\n"
        "def h(error):\n"
        "    raise ArgumentValueError('fine') from error\n"
        "def k(error):\n"
        "    raise\n"
    )
    assert plain_raises(source) == [4, 5, 7]


def test_no_plain_value_or_type_error_in_the_library():
    offenders = []
    for path in library_files():
        offenders += [f"{path}:{line}" for line in plain_raises((ROOT / path).read_text())]
    assert not offenders, (
        "plain raise ValueError/TypeError (use robots.checks.ArgumentValueError / "
        "ArgumentTypeError or the module's error type):\n  " + "\n  ".join(offenders)
    )


def _documented_error_types() -> list[str]:
    """The ``module.Type`` names of the README's "Errors" table."""
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Errors") :]
    section = section[: section.index("\n## ", 1)]
    return re.findall(r"^\| `([\w.]+)` \|", section, flags=re.M)


def test_the_command_line_reports_every_documented_error_type_in_one_line():
    names = _documented_error_types()
    assert len(names) >= 15, names
    for name in names:
        module, _, attribute = name.rpartition(".")
        kind = getattr(importlib.import_module(module), attribute)
        assert issubclass(kind, Exception), name
        assert is_user_error(kind.__new__(kind)), f"the CLI would show {name} as a traceback"
    assert not is_user_error(ValueError("plain")) and not is_user_error(IndexError(0))
