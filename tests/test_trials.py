"""The trial runner in this process: records, resume, failures, fresh starts."""

import json

import numpy as np
import pytest

from graphcloth.trials import TRIALS_FOLDER, Trial, TrialRunner, load_records


def draw(config, seed):
    """A seeded trial: a few normal draws, scaled by the config."""
    values = np.random.default_rng(seed).normal(size=3) * config["scale"]
    return {"values": values.tolist()}


def draw_or_fail(config, seed):
    if seed == 2:
        raise RuntimeError("trial two breaks")
    return draw(config, seed)


def draw_or_stop(config, seed):
    """As :func:`draw`, but the run is interrupted (as by Ctrl-C) at seed 3."""
    if seed == 3:
        raise KeyboardInterrupt
    return draw(config, seed)


def _trials(count=5, scale=2.0):
    return [Trial(key=f"t{seed}", seed=seed, config={"scale": scale}) for seed in range(count)]


def _runner(**options):
    return TrialRunner(progress=False, **options)


def test_each_trial_is_recorded_with_its_outcome(tmp_path):
    run = _runner().run(draw, _trials(), tmp_path)
    assert run.ran == 5 and not run.failed
    files = sorted(p.name for p in (tmp_path / TRIALS_FOLDER).glob("*.json"))
    assert files == [f"t{seed}.json" for seed in range(5)]
    document = json.loads((tmp_path / TRIALS_FOLDER / "t3.json").read_text())
    expected = (np.random.default_rng(3).normal(size=3) * 2.0).tolist()
    assert document["outcome"] == {"values": expected}
    assert document["seed"] == 3 and document["config"] == {"scale": 2.0}
    assert document["failure"] is None and document["wall_time_s"] >= 0
    assert document["provenance"]["seeds"] == {"trial": 3}
    assert set(load_records(tmp_path)) == {f"t{seed}" for seed in range(5)}


def test_a_stopped_experiment_rerun_finishes_only_the_missing_trials(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        _runner().run(draw_or_stop, _trials(), tmp_path)
    folder = tmp_path / TRIALS_FOLDER
    before = {p.name: p.read_text() for p in folder.glob("*.json")}
    assert sorted(before) == ["t0.json", "t1.json", "t2.json"]
    assert not list(folder.glob("*.partial"))

    run = _runner().run(draw, _trials(), tmp_path)
    assert run.ran == 2
    assert {p.name: p.read_text() for p in folder.glob("*.json") if p.name in before} == before
    fresh = _runner().run(draw, _trials(), tmp_path / "other")
    assert run.outcomes == fresh.outcomes and len(run.outcomes) == 5


def test_a_trial_that_raises_is_recorded_and_the_others_run(tmp_path):
    run = _runner().run(draw_or_fail, _trials(), tmp_path)
    assert [r.key for r in run.failed] == ["t2"]
    assert run.failed[0].failure == "RuntimeError: trial two breaks"
    assert len(run.finished) == 4
    # A rerun tries the failed trial again, and only it.
    again = _runner().run(draw, _trials(), tmp_path)
    assert again.ran == 1 and not again.failed


def test_fresh_runs_every_trial_again(tmp_path):
    _runner().run(draw, _trials(), tmp_path)
    assert _runner().run(draw, _trials(), tmp_path).ran == 0
    assert _runner(fresh=True).run(draw, _trials(), tmp_path).ran == 5


def test_a_record_made_with_another_config_is_an_error(tmp_path):
    _runner().run(draw, _trials(scale=2.0), tmp_path)
    with pytest.raises(ValueError, match="another config or seed"):
        _runner().run(draw, _trials(scale=3.0), tmp_path)


def test_without_an_output_folder_nothing_is_kept():
    run = _runner().run(draw, _trials(2), None)
    assert run.ran == 2 and len(run.outcomes) == 2


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"key": "a/b", "seed": 0}, "safe file name"),
        ({"key": "a", "seed": -1}, "seed must be"),
        ({"key": "a", "seed": 0, "config": {"x": (1, 2)}}, "round-trip"),
    ],
)
def test_bad_trials_are_refused(options, message):
    with pytest.raises(ValueError, match=message):
        Trial(**options)


def test_repeated_keys_and_bad_runners_are_refused(tmp_path):
    with pytest.raises(ValueError, match="unique"):
        _runner().run(draw, [Trial("a", 0, {"scale": 1}), Trial("a", 1, {"scale": 1})], None)
    with pytest.raises(ValueError, match="workers"):
        TrialRunner(workers=0)
    with pytest.raises(ValueError, match="local Ray"):
        TrialRunner(ray="auto", workers=2)
