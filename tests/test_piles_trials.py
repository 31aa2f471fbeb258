"""The pile dataset as trials: one record per scene, and --fresh starting over."""

import json

import numpy as np
import pytest

from graphcloth.datasets.piles import (
    TOWEL,
    PileConfig,
    PileDatasetError,
    read_pile_scene,
    write_pile_dataset,
)
from graphcloth.trials import load_records

#: One towel on a coarse mesh at a tiny image size: a scene in a few seconds.
TINY = PileConfig(items=(TOWEL,), image_size=(48, 32), edge_length=0.08, settle_s=0.8)


def test_each_scene_is_a_trial_and_fresh_starts_over(tmp_path):
    first = write_pile_dataset(tmp_path, scenes=1, seed=3, config=TINY, progress=False)
    records = load_records(tmp_path)
    assert list(records) == ["scene-000000"]
    record = records["scene-000000"]
    assert record.seed == 3 and record.config["index"] == 0 and not record.failed
    assert record.outcome["path"] == first["entries"][0]["path"] == "scenes/000000"
    labels = read_pile_scene(tmp_path / "scenes" / "000000").labels
    with pytest.raises(ValueError, match="seed"):
        write_pile_dataset(tmp_path, scenes=1, seed=4, config=TINY, progress=False)
    again = write_pile_dataset(tmp_path, scenes=1, seed=4, config=TINY, fresh=True, progress=False)
    assert again["seed"] == 4 and again["complete"]
    assert json.loads((tmp_path / "manifest.json").read_text())["seed"] == 4
    assert load_records(tmp_path)["scene-000000"].seed == 4
    assert not np.array_equal(read_pile_scene(tmp_path / "scenes" / "000000").labels, labels)


def test_a_failed_scene_is_recorded_with_its_reason(tmp_path):
    # A mesh too coarse for the towel's outline: the scene's generation raises.
    coarse = PileConfig(items=(TOWEL,), image_size=(48, 32), edge_length=0.2, settle_s=0.8)
    with pytest.raises(PileDatasetError, match="1 of 1 scenes failed.*OutlineError"):
        write_pile_dataset(tmp_path, scenes=1, config=coarse, progress=False)
    record = load_records(tmp_path)["scene-000000"]
    assert record.failed and record.failure.startswith("OutlineError: edge length 0.2 m")
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["complete"] is False and manifest["entries"] == []


def test_workers_and_a_runner_are_not_both_given(tmp_path):
    from graphcloth.trials import TrialRunner

    with pytest.raises(ValueError, match="workers or a runner"):
        write_pile_dataset(tmp_path, scenes=1, config=TINY, workers=2, runner=TrialRunner())
