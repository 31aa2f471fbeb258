"""Experiments and their reports, and the train / experiment command lines, at tiny sizes."""

import argparse
import csv
import json

import cv2
import pytest

from graphcloth.cli import experiment as experiment_cli
from graphcloth.cli import train as train_cli
from graphcloth.learn.experiments import ExperimentSize, augmentations_experiment
from graphcloth.learn.mvgrl_training import MVGRLConfig
from graphcloth.learn.reports import draw_heatmap, grid_markdown, markdown_table, write_csv
from graphcloth.learn.simclr_training import SimCLRConfig

pytestmark = pytest.mark.usefixtures("one_thread")


TINY = ExperimentSize(
    per_category=3,
    mvgrl=MVGRLConfig(epochs=1, batch_size=8, hidden=8, num_layers=2),
    simclr=SimCLRConfig(image_size=16, widths=(8, 16), projection=8, epochs=1, batch_size=9),
    validation_fraction=0.34,
)


def parser() -> argparse.ArgumentParser:
    root = argparse.ArgumentParser()
    subparsers = root.add_subparsers(dest="command", required=True)
    train_cli.register(subparsers)
    experiment_cli.register(subparsers)
    return root


def test_augmentation_grid_and_reports(tmp_path):
    rows = augmentations_experiment(
        tmp_path / "data",
        "contour",
        TINY,
        progress=False,
        structures=["None", "Diffusion", "Leaf diffusion"],
        features=["None", "V flip"],
    )
    # Leaf diffusion needs leaves: no row for it on contour graphs.
    assert [(r["structure"], r["feature"]) for r in rows] == [
        ("None", "None"),
        ("None", "V flip"),
        ("Diffusion", "None"),
        ("Diffusion", "V flip"),
    ]
    for row in rows:
        assert 0 <= row["linear_top1"] <= row["linear_top5"] <= 100
    write_csv(rows, tmp_path / "grid.csv")
    with (tmp_path / "grid.csv").open() as handle:
        assert len(list(csv.DictReader(handle))) == 4
    table = grid_markdown(rows, "linear_top1")
    assert table.splitlines()[0] == "| structure \\ feature | None | V flip |"
    assert len(table.splitlines()) == 4
    assert markdown_table(rows, ["structure", "feature"]).count("\n") == 6
    draw_heatmap(rows, "linear_top1", tmp_path / "grid.png", title="test")
    image = cv2.imread(str(tmp_path / "grid.png"))
    assert image is not None and image.shape[0] > 100


def test_unknown_rows_are_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown structure row"):
        augmentations_experiment(tmp_path, "skeleton", TINY, structures=["Heat"], progress=False)
    with pytest.raises(ValueError, match="graph kind"):
        augmentations_experiment(tmp_path, "mesh", TINY, progress=False)


def test_train_command_writes_weights_and_metrics(tmp_path):
    args = parser().parse_args(
        [
            "train",
            "mvgrl",
            "--graph",
            "skeleton",
            "--quick",
            "--per-category",
            "3",
            "--epochs",
            "1",
            "--data",
            str(tmp_path / "data"),
            "--out",
            str(tmp_path / "out"),
        ]
    )
    assert args.func(args) == 0
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert len(metrics["losses"]) == 1 and 0 <= metrics["linear"]["top1"] <= 1
    assert (tmp_path / "out" / "model.safetensors").exists()
    assert (tmp_path / "out" / "checkpoint.pt").exists()
    resumed = parser().parse_args(
        [
            "train",
            "mvgrl",
            "--graph",
            "skeleton",
            "--quick",
            "--per-category",
            "3",
            "--epochs",
            "2",
            "--resume",
            "--data",
            str(tmp_path / "data"),
            "--out",
            str(tmp_path / "out"),
        ]
    )
    assert resumed.func(resumed) == 0
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert len(metrics["losses"]) == 2


def test_train_command_rejects_bad_epochs(tmp_path):
    args = parser().parse_args(
        [
            "train",
            "simclr",
            "--input",
            "binary",
            "--epochs",
            "0",
            "--out",
            str(tmp_path),
        ]
    )
    with pytest.raises(ValueError, match="epochs"):
        args.func(args)


def test_representation_rows_are_trials_that_resume(tmp_path):
    from graphcloth.learn.experiments import representations_experiment
    from graphcloth.trials import TRIALS_FOLDER, TrialRunner

    runner = TrialRunner(progress=False)
    rows = representations_experiment(
        tmp_path / "data", TINY, progress=False, out=tmp_path / "out", runner=runner
    )
    assert [r["representation"] for r in rows] == [
        "Masked RGB", "Binary", "Raw RGB", "Skeleton graph", "Contour graph",
    ]  # fmt: skip
    records = sorted(p.stem for p in (tmp_path / "out" / TRIALS_FOLDER).glob("*.json"))
    assert records == [
        "mvgrl-contour",
        "mvgrl-skeleton",
        "simclr-binary",
        "simclr-masked",
        "simclr-rgb",
    ]
    folder = tmp_path / "out" / TRIALS_FOLDER
    (folder / "mvgrl-contour.json").unlink()
    kept = {p.name: p.read_text() for p in folder.glob("*.json")}
    again = representations_experiment(
        tmp_path / "data", TINY, progress=False, out=tmp_path / "out", runner=runner
    )
    # Only the removed trial ran again, and at the same seed it gives the same row.
    assert {p.name: p.read_text() for p in folder.glob("*.json") if p.name in kept} == kept
    assert (folder / "mvgrl-contour.json").exists()
    assert again == rows
