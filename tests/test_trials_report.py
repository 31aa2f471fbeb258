"""``graphcloth report``: an output folder's tables, curves and benchmark rows as PNGs."""

import json

import numpy as np
import pytest
from PIL import Image

from graphcloth.plots import render_report


def _write_folder(folder):
    rows = [
        {"category": "trousers", "correct_pct": 50.0},
        {"category": "short-sleeve-top", "correct_pct": "n/a"},
    ]
    (folder / "fold.json").write_text(json.dumps({"rows": rows, "provenance": {}}))
    (folder / "run").mkdir()
    (folder / "run" / "metrics.json").write_text(json.dumps({"losses": [3.0, 2.5, 2.2]}))
    solved = [
        {"planner": "RRTConnect", "success": True, "total_time_s": 0.01 * i, "path_length": i}
        for i in range(1, 6)
    ]
    failed = {"planner": "RRT", "success": False, "total_time_s": None, "path_length": None}
    trial = {"rows": [*solved, failed]}
    (folder / "trials").mkdir()
    (folder / "trials" / "a.json").write_text(json.dumps({"outcome": trial}))


def test_a_partial_folder_gets_the_pictures_it_has_inputs_for(tmp_path):
    _write_folder(tmp_path)
    report = render_report(tmp_path)
    names = sorted(path.name for path in report.figures)
    assert names == ["fold.png", "losses_0_run.png", "motion.png"]
    assert report.missing[:2] == ["flatten.json", "representations.csv"]
    assert "segmentation.json" in report.missing and "storage.json" in report.missing
    for path in report.figures:
        image = np.asarray(Image.open(path).convert("L"))
        assert image.shape[0] > 100 and image.shape[1] > 100
        assert image.std() > 10  # something drawn, not a blank page


def test_a_missing_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a folder"):
        render_report(tmp_path / "nothing")


def test_the_pile_experiments_tables_are_drawn_beside_the_study(tmp_path):
    segmentation = [
        {"method": "ours", "mfdr": 0.007, "coverage": 0.43, "study_mfdr": 0.0},
        {"method": "felzenszwalb", "mfdr": 0.17, "coverage": 0.6, "study_mfdr": None},
    ]
    storage = [
        {"table": 1, "segmentation": "oracle", "strategy": "wrinkles", "success_pct": 75.0,
         "study_pct": 94.0},
    ]  # fmt: skip
    bins = [{"detection": "oracle", "motion": "planner", "success_pct": 50.0}]
    sorting = [
        {"protocol": protocol, "combination": combination, "single_view": 60.0,
         "all_views_summed": 90.0}
        for protocol in ("leave-one-out (image)", "train-test (1 items per category in training)")
        for combination in ("Area", "Combo D")
    ]  # fmt: skip
    for name, rows in (
        ("segmentation.json", segmentation), ("storage.json", storage),
        ("bin_picking.json", bins), ("result.json", sorting),
    ):  # fmt: skip
        (tmp_path / name).write_text(json.dumps({"rows": rows}))
    report = render_report(tmp_path)
    names = sorted(path.name for path in report.figures)
    assert names == [
        "bin_picking.png", "coverage.png", "segmentation.png", "sorting_all_views.png",
        "sorting_single_view.png", "storage.png",
    ]  # fmt: skip
    for path in report.figures:
        assert np.asarray(Image.open(path).convert("L")).std() > 10


def test_an_episode_result_is_not_taken_for_the_sorting_table(tmp_path):
    (tmp_path / "result.json").write_text(json.dumps({"success": True, "grasps": []}))
    report = render_report(tmp_path)
    assert report.figures == [] and "result.json" in report.missing


def test_an_augmentation_grid_is_drawn_as_a_heatmap_without_its_failed_cells(tmp_path):
    lines = ["structure,feature,linear_top1"]
    lines += [f"{s},{f},{10 * i + j}" for i, s in enumerate(("none", "ppr")) for j, f in
              enumerate(("none", "flip"))]  # fmt: skip
    lines.append("heat,flip,")  # a failed trial's cell
    (tmp_path / "augmentations_contour.csv").write_text("\n".join(lines) + "\n")
    report = render_report(tmp_path)
    assert [path.name for path in report.figures] == ["augmentations_contour.png"]
    assert np.asarray(Image.open(report.figures[0]).convert("L")).std() > 10
