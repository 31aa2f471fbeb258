"""``graphcloth demo --out DIR``: plans and pictures for the bundled example images."""

from __future__ import annotations

import argparse

from graphcloth.demo import run_demo


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("demo", help="run the bundled example (what `make demo` runs)")
    parser.add_argument("--out", default="demo_out", help="folder to write to (default demo_out)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    written = run_demo(args.out)
    print(f"wrote {len(written)} files to {args.out} (overview: {args.out}/demo.png)")
    return 0
