"""``graphcloth experiment storage --config FILE``: the StoreConfig fields every trial changes
are read and checked before any trial runs."""

import json

from test_validation_cli import run


def test_the_storage_experiment_reads_and_checks_its_episode_config(tmp_path):
    bad = tmp_path / "sweep.json"
    # a sweep starting 0.15 m behind the basket's centre
    bad.write_text(json.dumps({"release_offset": [0.0, 0.0], "release_sweep": [0.15, 0.0]}))
    argv = ["experiment", "storage", "--quick", "--out", str(tmp_path / "out")]
    status, _, stderr = run([*argv, "--config", str(bad)])
    assert status == 1 and "release_sweep" in stderr and "sweep.json" in stderr
    unknown = tmp_path / "unknown.json"
    unknown.write_text(json.dumps({"release_swept": [0.1, 0.0]}))
    status, _, stderr = run([*argv, "--config", str(unknown)])
    assert status == 1 and "release_swept" in stderr
    assert not (tmp_path / "out").exists()
