"""Experiments as seeded trials: run them here, in local processes or on Ray, one JSON each.

An experiment is a list of :class:`Trial` (a unique key, a seed and a JSON-ready config) and
a trial function ``function(config, seed) -> dict`` (the outcome, JSON-ready). A
:class:`TrialRunner` runs the trials not yet recorded under its output folder, writes each
finished trial at once to ``trials/<key>.json`` (a :class:`TrialRecord`: config, seed,
timings, outcome or the reason it failed, provenance), and returns every record, so that a
table is always rebuilt from the files. A trial that raises, or whose Ray worker is lost
after Ray's retries, is recorded as failed with its reason; the others go on. A rerun skips
the trials that finished (a failed one is tried again); ``fresh=True`` starts over.

Ray is imported only when a runner is given ``ray`` (a local Ray started here, or the
address of an existing cluster): it stays an optional dependency (``graphcloth[ray]``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import platform
import re
import shutil
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from graphcloth.pipeline.provenance import provenance
from robots.checks import ArgumentTypeError, ArgumentValueError

__all__ = [
    "LOCAL_RAY",
    "TRIALS_FOLDER",
    "Trial",
    "TrialRecord",
    "TrialRun",
    "TrialRunner",
    "init_local_ray",
    "load_records",
]

#: ``TrialRunner(ray=LOCAL_RAY)`` starts a Ray on this machine instead of joining a cluster.
LOCAL_RAY = "local"
#: Sub-folder of an experiment's output folder that holds one JSON file per trial.
TRIALS_FOLDER = "trials"

TrialFunction = Callable[[dict[str, Any], int], dict[str, Any]]
_KEY = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.=+-]*$")


@dataclass(frozen=True)
class Trial:
    """One seeded task of an experiment.

    Attributes
    ----------
    key : str
        Unique within the experiment and safe as a file name (letters, digits, ``_.=+-``):
        the trial's record is ``trials/<key>.json``.
    seed : int
        The trial's seed (>= 0), passed to the trial function.
    config : dict
        JSON-ready settings of the trial (what the trial function reads).
    """

    key: str
    seed: int
    config: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not _KEY.match(self.key):
            raise ArgumentValueError(
                f"trial key {self.key!r} is not a safe file name (letters, digits, _.=+-)"
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ArgumentValueError(
                f"trial {self.key!r}: seed must be an int >= 0, got {self.seed!r}"
            )
        # A config must survive its JSON file unchanged, or a resumed run could not match it.
        if json.loads(json.dumps(self.config)) != self.config:
            raise ArgumentValueError(f"trial {self.key!r}: config does not round-trip through JSON")


@dataclass(frozen=True)
class TrialRecord:
    """A finished trial, as written to its JSON file.

    Attributes
    ----------
    key : str
    seed : int
    config : dict
    outcome : dict or None
        What the trial function returned (None when it failed).
    failure : str or None
        Why the trial failed (the exception, or the lost worker); None when it ran.
    wall_time_s : float
        The trial function's wall time, seconds (0 where the worker was lost).
    finished_at : str
        UTC time the record was made, ISO 8601.
    host : str
        Machine that ran the trial, and its process id (``"name:pid"``).
    warnings : list of str
        Python warnings raised during the trial (kept here instead of printed).
    provenance : dict
        :func:`graphcloth.pipeline.provenance.provenance` of the trial.
    """

    key: str
    seed: int
    config: dict[str, Any]
    outcome: dict[str, Any] | None
    failure: str | None
    wall_time_s: float
    finished_at: str
    host: str
    warnings: list[str] = field(default_factory=list)
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def failed(self) -> bool:
        return self.failure is not None

    def to_json(self) -> dict[str, Any]:
        return {
            "key": self.key,
            "seed": self.seed,
            "config": self.config,
            "outcome": self.outcome,
            "failure": self.failure,
            "wall_time_s": self.wall_time_s,
            "finished_at": self.finished_at,
            "host": self.host,
            "warnings": list(self.warnings),
            "provenance": self.provenance,
        }

    @classmethod
    def from_json(cls, document: dict[str, Any]) -> TrialRecord:
        return cls(**document)


@dataclass(frozen=True)
class TrialRun:
    """What a :meth:`TrialRunner.run` left: every trial's record, in the trials' order.

    Attributes
    ----------
    records : list of TrialRecord
    ran : int
        Trials run this time (the others were already recorded).
    wall_time_s : float
        This run's wall time, seconds.
    """

    records: list[TrialRecord]
    ran: int
    wall_time_s: float

    @property
    def failed(self) -> list[TrialRecord]:
        return [record for record in self.records if record.failed]

    @property
    def finished(self) -> list[TrialRecord]:
        return [record for record in self.records if not record.failed]

    @property
    def outcomes(self) -> dict[str, dict[str, Any]]:
        """Outcome of each trial that ran, by key."""
        return {record.key: record.outcome for record in self.finished}


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _host() -> str:
    return f"{platform.node()}:{os.getpid()}"


def _execute(function: TrialFunction, trial: Trial, verbose: bool) -> TrialRecord:
    """Run one trial and catch what it raises: the record, ran or failed."""
    sink = contextlib.nullcontext() if verbose else contextlib.redirect_stdout(io.StringIO())
    outcome, failure = None, None
    start = time.perf_counter()
    with sink, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        try:
            outcome = function(dict(trial.config), trial.seed)
            if not isinstance(outcome, dict):
                raise ArgumentTypeError(
                    f"a trial function returns a dict, got {type(outcome).__name__}"
                )
            outcome = json.loads(json.dumps(outcome))
        except Exception as error:  # noqa: BLE001 - a failed trial is recorded, not raised
            outcome, failure = None, f"{type(error).__name__}: {error}"
    return TrialRecord(
        key=trial.key,
        seed=trial.seed,
        config=trial.config,
        outcome=outcome,
        failure=failure,
        wall_time_s=time.perf_counter() - start,
        finished_at=_now(),
        host=_host(),
        warnings=[f"{w.category.__name__}: {w.message}" for w in caught],
        provenance=provenance(config=trial.config, seeds={"trial": trial.seed}),
    )


def _execute_job(job: tuple[TrialFunction, Trial, bool]) -> TrialRecord:
    return _execute(*job)


def _lost(trial: Trial, error: Exception) -> TrialRecord:
    return TrialRecord(
        key=trial.key,
        seed=trial.seed,
        config=trial.config,
        outcome=None,
        failure=f"worker lost: {type(error).__name__}: {error}",
        wall_time_s=0.0,
        finished_at=_now(),
        host="",
        provenance=provenance(config=trial.config, seeds={"trial": trial.seed}),
    )


def _write(record: TrialRecord, folder: Path) -> None:
    # Written whole then renamed, so that a stopped run never leaves half a record.
    path = folder / f"{record.key}.json"
    partial = path.with_suffix(".json.partial")
    partial.write_text(json.dumps(record.to_json(), indent=1))
    os.replace(partial, path)


def load_records(out: str | Path) -> dict[str, TrialRecord]:
    """The trial records under ``out/trials``, by key (empty if there are none)."""
    folder = Path(out) / TRIALS_FOLDER
    records = {}
    for path in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        try:
            record = TrialRecord.from_json(json.loads(path.read_text()))
        except (json.JSONDecodeError, TypeError) as error:
            raise ArgumentValueError(
                f"{path} is not a trial record ({error}); remove it or use --fresh"
            ) from error
        records[record.key] = record
    return records


def _check_trials(trials: Sequence[Trial]) -> None:
    keys = [trial.key for trial in trials]
    if len(set(keys)) != len(keys):
        repeated = sorted({key for key in keys if keys.count(key) > 1})
        raise ArgumentValueError(f"trial keys must be unique, repeated: {repeated}")


@dataclass(frozen=True)
class TrialRunner:
    """How an experiment's trials run.

    Attributes
    ----------
    ray : str or None
        None: in this process, one after the other. :data:`LOCAL_RAY` (``"local"``): as Ray
        tasks on a Ray started on this machine with ``workers`` CPUs. Any other string: the
        address of a running Ray cluster (``"auto"``, ``"ray://head:10001"``). A Ray already
        initialised in this process is used as it is.
    workers : int or None
        CPUs of a local Ray (default: all of this machine's); one trial per CPU.
    fresh : bool
        Remove the records already under the output folder and run every trial.
    processes : int
        Without Ray: fresh processes (spawned, not forked) running trials at once on this
        machine; 1 runs them one after the other in this process.
    retries : int
        Times Ray re-runs a trial whose worker died, before it is recorded as lost.
    verbose : bool
        Let trials print (and Ray workers' output reach this terminal).
    progress : bool
        A tqdm bar over finished trials, with the ETA, on stderr.
    """

    ray: str | None = None
    workers: int | None = None
    fresh: bool = False
    processes: int = 1
    retries: int = 3
    verbose: bool = False
    progress: bool = True

    def __post_init__(self) -> None:
        if self.workers is not None and self.workers < 1:
            raise ArgumentValueError(f"workers must be >= 1, got {self.workers}")
        if self.workers is not None and self.ray not in (None, LOCAL_RAY):
            raise ArgumentValueError(
                "workers sets a local Ray's CPUs; a cluster's come from the cluster"
            )
        if self.processes < 1:
            raise ArgumentValueError(f"processes must be >= 1, got {self.processes}")
        if self.processes > 1 and self.ray is not None:
            raise ArgumentValueError("processes is for runs without Ray; Ray's come from Ray")
        if self.retries < 0:
            raise ArgumentValueError(f"retries must be >= 0, got {self.retries}")

    def run(
        self, function: TrialFunction, trials: Sequence[Trial], out: str | Path | None
    ) -> TrialRun:
        """Run the trials not yet recorded under ``out`` and return every trial's record.

        Parameters
        ----------
        function : callable
            ``function(config, seed) -> dict``, a module-level function (Ray pickles it).
        trials : sequence of Trial
        out : path or None
            The experiment's output folder (records in ``out/trials``); None keeps nothing
            and runs everything.

        Returns
        -------
        TrialRun
        """
        from tqdm.auto import tqdm

        _check_trials(trials)
        start = time.perf_counter()
        folder = None if out is None else Path(out) / TRIALS_FOLDER
        if folder is not None and self.fresh and folder.exists():
            shutil.rmtree(folder)
        done = {} if out is None else load_records(out)
        for trial in trials:
            record = done.get(trial.key)
            if record is not None and (record.config != trial.config or record.seed != trial.seed):
                raise ArgumentValueError(
                    f"{folder}/{trial.key}.json was made with another config or seed than this "
                    "run's; use --fresh to start over or another output folder"
                )
        kept = {key: r for key, r in done.items() if not r.failed}
        pending = [trial for trial in trials if trial.key not in kept]
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
        bar = tqdm(
            total=len(trials), initial=len(trials) - len(pending), unit="trial",
            disable=not self.progress, dynamic_ncols=True,
        )  # fmt: skip
        records = dict(kept)
        with bar:
            for record in self._records(function, pending):
                if folder is not None:
                    _write(record, folder)
                records[record.key] = record
                bar.update(1)
                if record.failed:
                    bar.set_postfix(failed=sum(r.failed for r in records.values()))
        return TrialRun(
            records=[records[trial.key] for trial in trials],
            ran=len(pending),
            wall_time_s=time.perf_counter() - start,
        )

    def _records(self, function: TrialFunction, trials: list[Trial]):
        """Each trial's record, as it finishes."""
        if not trials:
            return
        if self.ray is None and (self.processes == 1 or len(trials) == 1):
            for trial in trials:
                yield _execute(function, trial, self.verbose)
            return
        if self.ray is None:
            yield from self._pool_records(function, trials)
            return
        ray, started = self._ray()
        try:
            task = ray.remote(num_cpus=1, max_retries=self.retries)(_execute)
            waiting = {task.remote(function, trial, self.verbose): trial for trial in trials}
            while waiting:
                ready, _ = ray.wait(list(waiting), num_returns=1)
                trial = waiting.pop(ready[0])
                try:
                    yield ray.get(ready[0])
                except ray.exceptions.RayError as error:
                    yield _lost(trial, error)
        finally:
            if started:
                ray.shutdown()

    def _pool_records(self, function: TrialFunction, trials: list[Trial]):
        """Each trial's record as it finishes, from a pool of fresh processes."""
        import multiprocessing

        # Spawned interpreters: a forked child would inherit this process's OpenGL, MuJoCo and
        # torch thread state.
        context = multiprocessing.get_context("spawn")
        jobs = [(function, trial, self.verbose) for trial in trials]
        with context.Pool(min(self.processes, len(trials))) as pool:
            yield from pool.imap_unordered(_execute_job, jobs)

    def _ray(self):
        """The ``ray`` module, initialised, and whether this runner started it."""
        ray = _import_ray()
        if ray.is_initialized():
            return ray, False
        if self.ray == LOCAL_RAY:
            init_local_ray(workers=self.workers, verbose=self.verbose)
        else:
            ray.init(address=self.ray, **_ray_logging(self.verbose))
        return ray, True


def _import_ray():
    try:
        import ray
    except ImportError as error:
        raise ImportError(
            "--ray needs Ray, an optional dependency: pip install 'graphcloth[ray]'"
        ) from error
    return ray


def _ray_logging(verbose: bool) -> dict[str, Any]:
    import logging

    return {"log_to_driver": verbose, "logging_level": logging.INFO if verbose else logging.WARNING}


def init_local_ray(*, workers: int | None = None, verbose: bool = False) -> None:
    """Start a Ray on this machine with ``workers`` CPUs (default: all), no dashboard.

    Its workers import the copy of graphcloth this process imported (its folder goes first
    on their ``PYTHONPATH``), so that a source checkout runs its own code on Ray.
    """
    if workers is not None and workers < 1:
        raise ArgumentValueError(f"workers must be >= 1, got {workers}")
    ray = _import_ray()
    path = [str(Path(__file__).resolve().parent.parent), os.environ.get("PYTHONPATH", "")]
    ray.init(
        num_cpus=workers or os.cpu_count(),
        include_dashboard=False,
        runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join(filter(None, path))}},
        **_ray_logging(verbose),
    )
