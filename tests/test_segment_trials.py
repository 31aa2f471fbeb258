"""The segmentation experiment as one trial per method: resume, fresh, and Ray = serial.

Each test runs the whole experiment (encoder pretraining, three decoders, calibration, scoring)
on tiny synthetic piles, twice or more, and the Ray test starts a local Ray: about 35 s of CPU
each, longer than the 20 s a test is given without a reason; this is the reason.
"""

import json

import pytest

from graphcloth.segment.experiment import ExperimentSize
from graphcloth.segment.runs import METHODS, SceneSource, segmentation_experiment
from graphcloth.trials import LOCAL_RAY, TrialRunner, load_records

#: Minutes would be needed to learn anything; these sizes only exercise every step.
TINY = ExperimentSize(
    train_scenes=4, val_scenes=2, pretrain_epochs=1, decoder_epochs=1, batch_size=2,
    encoder_lr=0.0, overlay_scenes=1, tune_share=0.25,
)  # fmt: skip
SOURCE = SceneSource(data=None, train_scenes=4, val_scenes=2, seed=7, image_size=(96, 64))
OPTIONS = {"size": TINY, "seed": 3, "working_size": (96, 64)}
#: Row columns that do not depend on timing.
SEEDED = ("method", "mfdr", "coverage", "miou", "pixel_accuracy", "unmatched_share")


def _seeded(rows):
    return [{key: getattr(row, key) for key in SEEDED} for row in rows]


def test_a_rerun_takes_the_records_up_and_fresh_starts_over(tmp_path):
    runner = TrialRunner(progress=False)
    rows = segmentation_experiment(SOURCE, tmp_path, runner=runner, **OPTIONS)
    assert [row.method for row in rows] == list(METHODS)
    records = load_records(tmp_path)
    assert sorted(records) == sorted(METHODS) and not any(r.failed for r in records.values())
    document = json.loads((tmp_path / "segmentation.json").read_text())
    assert document["train_scenes"] == 3 and document["tune_scenes"] == 1
    assert set(document["calibration"]) == {"ours", "unweighted", "supervised"}
    again = segmentation_experiment(SOURCE, tmp_path, runner=runner, **OPTIONS)
    assert _seeded(again) == _seeded(rows)
    assert {k: r.finished_at for k, r in load_records(tmp_path).items()} == {
        k: r.finished_at for k, r in records.items()
    }
    # a method whose trial fails is left out of the table and named; the others stay
    (tmp_path / "trials" / "supervised.json").unlink()
    (tmp_path / "supervised.json").write_text(json.dumps({"training_scenes": ["other"]}))
    partial = segmentation_experiment(SOURCE, tmp_path, runner=runner, **OPTIONS)
    assert [row.method for row in partial] == [m for m in METHODS if m != "supervised"]
    assert list(json.loads((tmp_path / "segmentation.json").read_text())["failed"]) == [
        "supervised"
    ]
    assert "Failed" in (tmp_path / "segmentation.md").read_text()
    # another seed with the same folder is refused, not mixed in
    with pytest.raises(ValueError, match="another config or seed"):
        segmentation_experiment(SOURCE, tmp_path, runner=runner, **{**OPTIONS, "seed": 4})
    fresh = segmentation_experiment(
        SOURCE, tmp_path, runner=TrialRunner(fresh=True, progress=False), **{**OPTIONS, "seed": 4}
    )
    assert load_records(tmp_path)["ours"].seed != records["ours"].seed
    assert [row.method for row in fresh] == list(METHODS)


def test_the_table_on_ray_equals_the_serial_one(local_ray, tmp_path):
    serial = segmentation_experiment(
        SOURCE, tmp_path / "serial", runner=TrialRunner(progress=False), **OPTIONS
    )
    on_ray = segmentation_experiment(
        SOURCE, tmp_path / "ray", runner=TrialRunner(ray=LOCAL_RAY, progress=False), **OPTIONS
    )
    assert _seeded(on_ray) == _seeded(serial)
    hosts = {r.host for r in load_records(tmp_path / "ray").values()}
    assert all(host.split(":")[1] != str(__import__("os").getpid()) for host in hosts)
