"""Extra tuning scenes from a second pile dataset: read with both splits, kept apart by name."""

import json

import cv2
import numpy as np
import pytest

from graphcloth.segment.experiment import ExperimentSize
from graphcloth.segment.runs import SceneSource, segmentation_experiment
from robots.checks import ArgumentValueError


def _write_piles(root, *, train: int, val: int, seed: int) -> None:
    """A pile dataset folder with the files ``load_piles`` reads (FORMAT.md), 32x24 px scenes."""
    rng = np.random.default_rng(seed)
    entries = []
    for index in range(train + val):
        split = "train" if index < train else "val"
        folder = root / "scenes" / f"{index:06d}"
        folder.mkdir(parents=True)
        cv2.imwrite(str(folder / "rgb.png"), rng.integers(0, 255, (24, 32, 3), dtype=np.uint8))
        np.save(folder / "depth.npy", np.full((24, 32), 0.9, np.float32))
        labels = np.zeros((24, 32), np.uint8)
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
