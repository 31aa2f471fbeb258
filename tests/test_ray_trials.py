"""Trials on a local Ray with two workers: the same results as in this process."""

import os
import sys

import numpy as np
import pytest

from graphcloth.motion_trials import motion_rows, motion_trials
from graphcloth.trials import LOCAL_RAY, Trial, TrialRunner, load_records
from planners.problems.library import load_problem_set
from planners.testing.benchmark import benchmark_trial

ray = pytest.importorskip("ray", reason="Ray is the optional [ray] extra (make test installs it)")

# The trial functions defined here travel to the workers by value (this file is no package).
ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])

#: Columns of a benchmark row that do not depend on timing.
SEEDED = ("planner", "problem", "run", "success", "path_length", "collision_free", "error")


def _seeded(rows):
    return [{key: row[key] for key in SEEDED} for row in rows]


def crash_on_one(config, seed):
    """A worker that dies (as when its machine goes away) on seed 1."""
    if seed == 1:
        os._exit(1)
    return {"seed": seed, "pid": os.getpid()}


def test_motion_trials_on_two_workers_equal_the_serial_run(local_ray, tmp_path):
    problems = load_problem_set("narrow_passage")[:2] + load_problem_set("basket")[:2]
    # RRTConnect stops at its first solution, which the seed fixes; the time limit is only a
    # cap, generous so that a loaded machine cannot turn a solved run into a timeout
    trials = motion_trials(["RRTConnect"], problems, runs=2, timeout_s=30.0, seed=5)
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


def test_pile_scenes_on_ray_equal_the_serial_run(local_ray, tmp_path):
    from graphcloth.datasets.piles import TOWEL, PileConfig, read_pile_scene, write_pile_dataset

    small = PileConfig(items=(TOWEL,), image_size=(64, 48), edge_length=0.08, settle_s=1.0)
    serial = write_pile_dataset(tmp_path / "serial", scenes=2, seed=7, config=small, progress=False)
    runner = TrialRunner(ray=LOCAL_RAY, progress=False)
    on_ray = write_pile_dataset(tmp_path / "ray", scenes=2, seed=7, config=small, runner=runner)
    assert on_ray == serial and on_ray["complete"]
    for entry in serial["entries"]:
        a = read_pile_scene(tmp_path / "serial" / entry["path"])
        b = read_pile_scene(tmp_path / "ray" / entry["path"])
        np.testing.assert_array_equal(a.rgb, b.rgb)
        np.testing.assert_array_equal(a.labels, b.labels)
        np.testing.assert_array_equal(a.depth, b.depth)
    records = load_records(tmp_path / "ray")
    assert sorted(records) == ["scene-000000", "scene-000001"]
    assert all(not r.host.endswith(f":{os.getpid()}") for r in records.values())
    # A rerun on Ray makes no scene again.
    made = (tmp_path / "ray" / "scenes" / "000001" / "rgb.png").stat().st_mtime_ns
    write_pile_dataset(tmp_path / "ray", scenes=2, seed=7, config=small, runner=runner)
    assert (tmp_path / "ray" / "scenes" / "000001" / "rgb.png").stat().st_mtime_ns == made


def test_hanging_silhouettes_on_ray_equal_the_serial_run(local_ray, tmp_path):
    from graphcloth.sorting.capture import capture_silhouettes
    from graphcloth.sorting.experiment import SortingSize

    size = SortingSize(
        items_per_category=2, grasps=1, train_items=1, image_size=48,
        categories=("short-sleeve-top", "shorts"), scale=0.6,
    )  # fmt: skip
    serial = capture_silhouettes(size, seed=3, out=tmp_path / "serial")
    runner = TrialRunner(ray=LOCAL_RAY, progress=False)
    on_ray = capture_silhouettes(size, seed=3, out=tmp_path / "ray", runner=runner)
    np.testing.assert_array_equal(on_ray.masks, serial.masks)
    np.testing.assert_array_equal(on_ray.greys, serial.greys)
    assert list(on_ray.items) == list(serial.items)
    assert sorted(set(serial.items)) == [
        "short-sleeve-top/0", "short-sleeve-top/1", "shorts/0", "shorts/1"
    ]  # fmt: skip
    assert serial.masks.any(axis=(1, 2)).all()  # every view shows the item
    # An item captured alone is the one of the whole run (drawn from [seed, k, category]).
    alone = capture_silhouettes(size, seed=3, items_per_category=1)
    np.testing.assert_array_equal(alone.masks, serial.masks[: len(alone.masks)])
    # A rerun captures nothing again: the item files are not rewritten.
    item = tmp_path / "ray" / "items" / "shorts-1.npz"
    made = item.stat().st_mtime_ns
    capture_silhouettes(size, seed=3, out=tmp_path / "ray", runner=runner)
    assert item.stat().st_mtime_ns == made
