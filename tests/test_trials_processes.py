"""Trials in a pool of local processes: the same records as in this process, and resumable."""

import os

import pytest

from graphcloth.trials import LOCAL_RAY, Trial, TrialRunner


def square(config, seed):
    """A trial that fails on seed 2 and reports the process it ran in."""
    if seed == 2:
        raise ArithmeticError("seed 2 fails")
    return {"square": config["x"] ** 2 + seed, "pid": os.getpid()}


TRIALS = [Trial(key=f"t{seed}", seed=seed, config={"x": seed + 1}) for seed in range(4)]


def test_two_processes_give_the_serial_records(tmp_path):
    serial = TrialRunner(progress=False).run(square, TRIALS, tmp_path / "serial")
    pooled = TrialRunner(processes=2, progress=False).run(square, TRIALS, tmp_path / "pool")
    assert [r.key for r in pooled.records] == ["t0", "t1", "t2", "t3"]
    assert [r.failure for r in pooled.records] == [r.failure for r in serial.records]
    assert pooled.failed[0].failure == "ArithmeticError: seed 2 fails"
    squares = [r.outcome["square"] for r in pooled.finished]
    assert squares == [r.outcome["square"] for r in serial.finished] == [1, 5, 19]
    assert all(r.outcome["pid"] != os.getpid() for r in pooled.finished)
    # Rerun: only the failed trial runs again.
    again = TrialRunner(processes=2, progress=False).run(square, TRIALS, tmp_path / "pool")
    assert again.ran == 1


@pytest.mark.parametrize(
    ("options", "message"),
    [({"processes": 0}, "processes must be >= 1"), ({"processes": 2, "ray": LOCAL_RAY}, "Ray")],
)
def test_bad_process_counts_are_refused(options, message):
    with pytest.raises(ValueError, match=message):
        TrialRunner(**options)
