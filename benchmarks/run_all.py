"""Run every ``benchmarks/bench_*.py`` in turn (what ``make bench`` runs).

Arguments are passed to each benchmark's ``main`` (e.g. ``--quick``); each prints its own
figures and its ratios against a peer measured in the same run.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from planners.timing import timed


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    failed = []
    for path in sorted(Path(__file__).parent.glob("bench_*.py")):
        print(f"\n=== {path.stem} {' '.join(argv)}", flush=True)
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        with timed() as clock:
            try:
                module.main(list(argv))
            except Exception as error:  # one broken benchmark must not hide the others' figures
                print(f"{path.stem} failed: {error!r}")
                failed.append(path.stem)
        print(f"=== {path.stem}: {clock.seconds:.1f} s", flush=True)
    if failed:
        print(f"failed: {', '.join(failed)}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
