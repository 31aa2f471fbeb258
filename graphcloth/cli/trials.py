"""The command-line options of any command that runs trials: ``--ray``, ``--workers``,
``--fresh``, ``-v`` (:class:`graphcloth.trials.TrialRunner`)."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

from graphcloth.trials import LOCAL_RAY, TrialRunner


def add_trial_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--ray [ADDRESS]``, ``--workers N``, ``--fresh`` and ``-v`` to ``parser``."""
    parser.add_argument(
        "--ray", nargs="?", const=LOCAL_RAY, default=None, metavar="ADDRESS",
        help="run the trials as Ray tasks: on a Ray started here (no ADDRESS) or on the "
        "cluster at ADDRESS ('auto', 'ray://head:10001'); needs graphcloth[ray]",
    )  # fmt: skip
    parser.add_argument(
        "--workers", type=int, default=None, help="CPUs of the local Ray (default: all)"
    )
    parser.add_argument(
        "--fresh", action="store_true",
        help="forget the trials recorded under --out and run all (default: resume)",
    )  # fmt: skip
    parser.add_argument(
        "-v", "--verbose", action="store_true", help="let trials print (Ray workers' too)"
    )


def trial_runner(args: argparse.Namespace) -> TrialRunner:
    """The runner the options ask for; a usage error for a bad combination."""
    from graphcloth.cli import UsageError

    if args.workers is not None and args.ray != LOCAL_RAY:
        raise UsageError("--workers sets the CPUs of a local Ray: give it with --ray alone")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    return TrialRunner(ray=args.ray, workers=args.workers, fresh=args.fresh, verbose=args.verbose)


def sized(size: Any, **options: int | None) -> Any:
    """The experiment size dataclass ``size`` with the options the user gave (None: the
    size's own value); a value the size refuses is a usage error."""
    from graphcloth.cli import UsageError

    try:
        return dataclasses.replace(
            size, **{name: value for name, value in options.items() if value is not None}
        )
    except ValueError as error:
        raise UsageError(str(error)) from error
