"""The ``graphcloth`` command line.

Each module of this package that defines ``register(subparsers)`` adds its sub-commands; a
sub-command sets ``func(args) -> int``. Errors in the input (a ``ValueError`` such as a mask
without a garment, or an unreadable file) print one line and exit 1, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every sub-command of :mod:`graphcloth.cli` registered."""
    parser = argparse.ArgumentParser(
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


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, RuntimeError, OSError) as error:
        print(f"graphcloth: error: {error}", file=sys.stderr)
        return 1
