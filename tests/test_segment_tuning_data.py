"""Extra tuning scenes from a second pile dataset: read with both splits, kept apart by name."""

import json

import cv2
import numpy as np
import pytest

from graphcloth.segment.experiment import ExperimentSize
from graphcloth.segment.runs import SceneSource, segmentation_experiment
from robots.checks import ArgumentValueError


def _write_piles(root, *, train: int, val: int, seed: int, shape=(24, 32)) -> None:
    """A pile dataset folder with the files ``load_piles`` reads (FORMAT.md), ``shape`` px."""
    rng = np.random.default_rng(seed)
    entries = []
    for index in range(train + val):
        split = "train" if index < train else "val"
        folder = root / "scenes" / f"{index:06d}"
        folder.mkdir(parents=True)
        cv2.imwrite(str(folder / "rgb.png"), rng.integers(0, 255, (*shape, 3), dtype=np.uint8))
        np.save(folder / "depth.npy", np.full(shape, 0.9, np.float32))
        labels = np.zeros(shape, np.uint8)
        labels[4:12, 4:20] = 1
        cv2.imwrite(str(folder / "labels.png"), labels)
        (folder / "scene.json").write_text(json.dumps({"items": [{"category": "towel"}]}))
        entries.append({"index": index, "split": split, "path": f"scenes/{index:06d}"})
    manifest = {"seed": seed, "split": {"train": train, "val": val}, "entries": entries}
    (root / "manifest.json").write_text(json.dumps(manifest))


def test_tuning_data_gives_both_splits_named_by_their_folder(tmp_path):
    _write_piles(tmp_path / "tune2", train=2, val=1, seed=3)
    source = SceneSource(data=None, train_scenes=2, val_scenes=1, tune_data=str(tmp_path / "tune2"))
    scenes = source.load_tuning()
    assert [s.name for s in scenes] == ["tune2/000000", "tune2/000001", "tune2/000002"]
    assert SceneSource.from_json(source.to_json()) == source
    assert SceneSource(data=None, train_scenes=2, val_scenes=1).load_tuning() == []


def test_tuning_scenes_that_are_training_scenes_are_refused(tmp_path):
    _write_piles(tmp_path / "piles", train=3, val=2, seed=4)
    same = str(tmp_path / "piles")
    source = SceneSource(data=same, train_scenes=3, val_scenes=2, tune_data=same)
    size = ExperimentSize(train_scenes=3, val_scenes=2, pretrain_epochs=1, decoder_epochs=1)
    with pytest.raises(ArgumentValueError, match="extra tuning scene is also a training"):
        segmentation_experiment(source, tmp_path / "out", size=size, working_size=(32, 32))


def test_holdout_scenes_are_scored_beside_the_validation_scenes(tmp_path):
    from graphcloth.segment.runs import method_trial

    _write_piles(tmp_path / "fresh", train=2, val=1, seed=5, shape=(40, 48))
    source = SceneSource(
        data=None, train_scenes=2, val_scenes=1, holdout_data=str(tmp_path / "fresh")
    )
    assert [s.name for s in source.load_holdout()] == [
        "fresh/000000", "fresh/000001", "fresh/000002",
    ]  # fmt: skip
    assert SceneSource.from_json(source.to_json()) == source
    size = ExperimentSize(train_scenes=2, val_scenes=1, pretrain_epochs=1, decoder_epochs=1)
    config = {"method": "felzenszwalb", "scenes": source.to_json(), "size": size.__dict__,
              "out": str(tmp_path), "threads": 1}  # fmt: skip
    result = method_trial(config, seed=0)
    # every held-out scene has one 8 x 16 item: its row differs from the synthetic validation's
    assert result["holdout_row"]["method"] == "felzenszwalb"
    assert result["holdout_row"]["coverage"] != result["row"]["coverage"]
    alone = method_trial({**config, "scenes": {**source.to_json(), "holdout_data": None}}, 0)
    assert alone["holdout_row"] is None and alone["row"] == {
        **result["row"],
        "ms_per_frame": alone["row"]["ms_per_frame"],
    }


def test_holdout_scenes_that_are_validation_scenes_are_refused(tmp_path):
    _write_piles(tmp_path / "piles", train=3, val=2, seed=4)
    same = str(tmp_path / "piles")
    source = SceneSource(data=same, train_scenes=3, val_scenes=2, holdout_data=same)
    size = ExperimentSize(train_scenes=3, val_scenes=2, pretrain_epochs=1, decoder_epochs=1)
    with pytest.raises(ArgumentValueError, match="held-out scene of holdout_data is also"):
        segmentation_experiment(source, tmp_path / "out", size=size, working_size=(32, 32))


def test_several_tuning_folders_give_their_scenes_in_order_and_clashing_names_are_refused(
    tmp_path,
):
    _write_piles(tmp_path / "tune2", train=1, val=1, seed=3)
    _write_piles(tmp_path / "tune3", train=1, val=1, seed=6)
    folders = (str(tmp_path / "tune2"), str(tmp_path / "tune3"))
    source = SceneSource(data=None, train_scenes=2, val_scenes=1, tune_data=folders)
    assert source.tuning_folders == folders
    assert [s.name for s in source.load_tuning()] == [
        "tune2/000000", "tune2/000001", "tune3/000000", "tune3/000001",
    ]  # fmt: skip
    one = SceneSource(data=None, train_scenes=2, val_scenes=1, tune_data=folders[0])
    assert [s.name for s in one.load_tuning()] == ["tune2/000000", "tune2/000001"]
    assert SceneSource.from_json(json.loads(json.dumps(source.to_json()))) == source
    assert SceneSource.from_json(json.loads(json.dumps(one.to_json()))) == one
    # two folders of one name: their scenes would share names, so the experiment refuses them
    _write_piles(tmp_path / "piles", train=3, val=2, seed=4)
    _write_piles(tmp_path / "a" / "tune2", train=1, val=1, seed=7)
    clash = SceneSource(
        data=str(tmp_path / "piles"), train_scenes=3, val_scenes=2,
        tune_data=(folders[0], str(tmp_path / "a" / "tune2")),
    )  # fmt: skip
    size = ExperimentSize(train_scenes=3, val_scenes=2, pretrain_epochs=1, decoder_epochs=1)
    with pytest.raises(ArgumentValueError, match="two tuning folders share a name"):
        segmentation_experiment(clash, tmp_path / "out", size=size, working_size=(32, 32))
