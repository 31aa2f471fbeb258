"""Trials on a local Ray with two workers: the same results as in this process."""

import os
import sys

import pytest

from graphcloth.motion_trials import motion_rows, motion_trials
from graphcloth.trials import LOCAL_RAY, Trial, TrialRunner, init_local_ray
from planners.problems.library import load_problem_set
from planners.testing.benchmark import benchmark_trial

ray = pytest.importorskip("ray", reason="Ray is the optional [ray] extra (make test installs it)")

# The trial functions defined here travel to the workers by value (this file is no package).
ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])

#: Columns of a benchmark row that do not depend on timing.
SEEDED = ("planner", "problem", "run", "success", "path_length", "collision_free", "error")


@pytest.fixture(scope="session")
def local_ray():
    init_local_ray(workers=2)
    yield
    ray.shutdown()


def _seeded(rows):
    return [{key: row[key] for key in SEEDED} for row in rows]


def crash_on_one(config, seed):
    """A worker that dies (as when its machine goes away) on seed 1."""
    if seed == 1:
        os._exit(1)
    return {"seed": seed, "pid": os.getpid()}


def test_motion_trials_on_two_workers_equal_the_serial_run(local_ray, tmp_path):
    problems = load_problem_set("narrow_passage")[:2] + load_problem_set("basket")[:2]
    trials = motion_trials(["RRTConnect"], problems, runs=2, timeout_s=2.0, seed=5)
    serial = TrialRunner(progress=False).run(benchmark_trial, trials, tmp_path / "serial")
    on_ray = TrialRunner(ray=LOCAL_RAY, progress=False).run(
        benchmark_trial, trials, tmp_path / "ray"
    )
    assert not serial.failed and not on_ray.failed
    assert _seeded(motion_rows(on_ray)) == _seeded(motion_rows(serial))
    assert len(motion_rows(on_ray)) == 8
    # The trials ran in Ray's worker processes, not in this one.
    assert all(not r.host.endswith(f":{os.getpid()}") for r in on_ray.records)


def test_a_lost_worker_is_recorded_and_the_others_finish(local_ray, tmp_path):
    trials = [Trial(key=f"t{seed}", seed=seed) for seed in range(3)]
    run = TrialRunner(ray=LOCAL_RAY, retries=0, progress=False).run(crash_on_one, trials, tmp_path)
    assert [r.key for r in run.failed] == ["t1"]
    assert run.failed[0].failure.startswith("worker lost:")
    assert [r.outcome["seed"] for r in run.finished] == [0, 2]
    assert (tmp_path / "trials" / "t1.json").exists()
