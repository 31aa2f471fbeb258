"""``graphcloth report DIR``: draw an output folder's results as PNGs (:mod:`graphcloth.plots`)."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``report`` to the CLI's sub-commands."""
    report = subparsers.add_parser(
        "report", help="draw a finished or partial output folder's tables and curves as PNG"
    )
    report.add_argument(
        "folder", type=Path, help="an experiment's, training's or benchmark's --out"
    )
    report.add_argument("--out", type=Path, default=None, help="PNG folder (default DIR/report)")
    report.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from graphcloth.cli import UsageError
    from graphcloth.plots import render_report

    report = render_report(args.folder, out=args.out)
    if not report.figures:
        raise UsageError(f"nothing to draw in {args.folder}: none of {', '.join(report.missing)}")
    for path in report.figures:
        print(f"wrote {path}")
    if report.missing:
        print(f"not found in {args.folder}: {', '.join(report.missing)}")
    return 0
