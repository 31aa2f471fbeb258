"""The ``graphcloth`` command line.

Each module of this package that defines ``register(subparsers)`` adds its sub-commands; a
sub-command sets ``func(args) -> int``. The library's own errors (a mask without a garment, a
graph without a leaf, an unreachable pose, a bad config file, :class:`UsageError` for bad
arguments, argparse's refusals included; see :func:`is_user_error`) and file errors print one
line and exit 1; anything else is a bug and shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

__all__ = ["UsageError", "build_parser", "check_output_parents", "is_user_error", "main"]

#: The packages whose own exception types report bad input (not bugs).
LIBRARY_PACKAGES = frozenset({"graphcloth", "planners", "robots"})


class UsageError(ValueError):
    """Command-line arguments that argparse cannot check alone (a value out of range)."""


def is_user_error(error: BaseException) -> bool:
    """Whether ``error`` reports bad input rather than a bug.

    True for file errors (:class:`OSError`) and for exceptions of a type defined by the
    library (``graphcloth``, ``planners``, ``robots``: ``GraphError``, ``MaskError``,
    ``PlanError``, ``PerceptionError``, ``MotionPlanningError`` and its subclasses,
    ``IKError``, ``SimulationError``, ...), or derived from one; False for Python's own types
    raised anywhere (a ``ValueError`` or ``RuntimeError`` is a bug in the library).
    """
    if isinstance(error, OSError):
        return True
    return any(kind.__module__.split(".")[0] in LIBRARY_PACKAGES for kind in type(error).__mro__)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose refusals (unknown option, invalid choice, a number that does
    not parse) are :class:`UsageError`: one ``graphcloth: error:`` line and exit 1, as for
    every other bad input."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        raise UsageError(f"{self.prog}: {message} (see {self.prog} --help)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command of :mod:`graphcloth.cli` registered."""
    parser = _Parser(
        prog="graphcloth",
        description="Garment graphs, fold and flatten plans, Baxter motion planning and cloth.",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if module.name.startswith("_"):
            continue  # __main__ runs the command line when imported
        imported = importlib.import_module(f"{__name__}.{module.name}")
        register = getattr(imported, "register", None)
        if register is not None:
            register(subparsers)
    return parser


#: Options that name a file or folder a command writes (checked before any command runs).
OUTPUT_OPTIONS = ("out", "viz", "graphs", "records", "ompl_log")


def check_output_parents(args: argparse.Namespace) -> None:
    """Refuse an output path under a file, or in a folder that cannot be written, before the
    command does any work (a command checks the rest: a file where it writes a folder...).

    Raises
    ------
    graphcloth.io.OutputPathError
        Naming the option and the path.
    """
    import os
    from pathlib import Path

    from graphcloth.io import OutputPathError

    for name in OUTPUT_OPTIONS:
        value = getattr(args, name, None)
        if not isinstance(value, str | os.PathLike):
            continue
        option = "--" + name.replace("_", "-")
        path = Path(value).absolute()
        parent = path.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            raise OutputPathError(f"{option} {value}: {parent} is a file, not a folder")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputPathError(f"{option} {value}: no permission to write in {parent}")


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        args = build_parser().parse_args(argv)
        check_output_parents(args)
        return int(args.func(args) or 0)
    except Exception as error:
        if not is_user_error(error):
            raise
        print(f"graphcloth: error: {error}", file=sys.stderr)
        return 1
