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
    assert report.missing == ["flatten.json", "representations.csv"]
    for path in report.figures:
        image = np.asarray(Image.open(path).convert("L"))
        assert image.shape[0] > 100 and image.shape[1] > 100
        assert image.std() > 10  # something drawn, not a blank page


def test_a_missing_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a folder"):
        render_report(tmp_path / "nothing")
