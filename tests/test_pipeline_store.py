"""The storage episode: a quick two-item pile, its records, its settings and its tables."""

import argparse
import json

import pytest

from graphcloth.cli import UsageError, main
from graphcloth.cli.sim import store_config
from graphcloth.pipeline.storage_experiment import (
    QUICK_STORAGE,
    storage_experiment,
    storage_markdown,
)
from graphcloth.pipeline.store_config import StoreConfig
from planners.task.pick import PickPlan


def test_two_item_episode_stores_an_item_and_records_it(tmp_path):
    settings = tmp_path / "quick.json"
    settings.write_text(
        json.dumps({"edge_length": 0.08, "image_size": [160, 120], "video_size": [64, 48]})
    )
    out = tmp_path / "store"
    code = main(
        [
            "sim", "store", "--items", "2", "--seed", "0", "--segmentation", "oracle",
            "--attempts", "3", "--config", str(settings), "--out", str(out),
        ]
    )  # fmt: skip
    assert code == 0
    result = json.loads((out / "result.json").read_text())
    assert result["items"] == 2
    assert result["items_stored"] >= 1
    assert result["success"] == (result["items_stored"] == 2)
    # every stored item took a grasp, and the attempt budget (--attempts 3) bounds them
    assert result["items_stored"] <= len(result["grasps"]) <= 3
    # recorded in order
    assert [g["attempt"] for g in result["grasps"]] == list(range(len(result["grasps"])))
    stored = [k for g in result["grasps"] for k in g["stored_items"]]
    assert len(stored) == result["items_stored"]
    for grasp in result["grasps"]:
        assert grasp["success"] == bool(grasp["stored_items"])
        assert grasp["double"] == (len(grasp["held_items"]) > 1)
        assert grasp["empty"] == (not grasp["held_items"]) or grasp["reason"].startswith("motion")
    first = result["grasps"][0]
    if first["success"]:
        # what went into the basket was held by the fingers
        assert set(first["stored_items"]) <= set(first["held_items"])
        assert 0 < first["robot_time_s"] <= 15.0
    assert result["provenance"]["seeds"]["pile"] == 0
    for name in ("view_0_rgb.png", "view_0_areas.png", "view_0_plan.png", "episode.mp4"):
        assert (out / name).stat().st_size > 0
    plan = PickPlan.load(out / "plan_0.json")
    assert plan.place.name == "basket" and len(plan) >= 1


def test_store_config_refuses_bad_settings():
    with pytest.raises(ValueError, match="items"):
        StoreConfig(items=0)
    with pytest.raises(ValueError, match="segmentation"):
        StoreConfig(segmentation="stego")
    with pytest.raises(ValueError, match="stored_share"):
        StoreConfig(stored_share=0.0)
    with pytest.raises(ValueError, match="unknown StoreConfig fields"):
        StoreConfig.from_mapping({"itemz": 3})
    assert StoreConfig(items=3).attempts == 6
    assert StoreConfig.from_mapping(StoreConfig(items=3).to_json()) == StoreConfig(items=3)


def test_sim_store_refuses_an_unknown_strategy(tmp_path, capsys):
    assert main(["sim", "store", "--strategy", "fingers", "--out", str(tmp_path)]) == 1
    assert "unknown strategy 'fingers'" in capsys.readouterr().err
    with pytest.raises(UsageError, match="items"):
        store_config(_args(items=9, config=None, strategy=None))


def _args(**values):
    defaults = {"seed": 0, "segmentation": None, "attempts": None}
    return argparse.Namespace(**{**defaults, **values})


def test_untrained_segmentation_rows_are_reported_not_run():
    rows = storage_experiment(
        QUICK_STORAGE, segmentation_rows=("ours", "supervised"), strategy_rows=()
    )
    assert [r["segmentation"] for r in rows] == ["ours", "supervised"]
    assert all(r["trials"] == 0 and r["success_pct"] is None for r in rows)
    assert rows[0]["study_pct"] == 94.0
    text = storage_markdown(rows, size=QUICK_STORAGE, seed=0)
    assert "not run" in text and "Table 1" in text
    with pytest.raises(ValueError, match="neither given"):
        storage_experiment(QUICK_STORAGE, segmentation_rows=(), strategy_segmentation="ours")
