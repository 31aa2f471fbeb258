"""The storage episode: a quick two-item pile, its records, its settings, its workcell and its
tables (serial and on Ray, resumed from the trials' files)."""

import argparse
import json
from dataclasses import replace

import numpy as np
import pytest

from graphcloth.cli import UsageError, main
from graphcloth.cli.sim import store_config
from graphcloth.pipeline.storage_experiment import (
    QUICK_STORAGE,
    storage_experiment,
    storage_markdown,
    storage_trials,
)
from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.workcell import (
    STORAGE_BASKET_SIZE,
    STORAGE_BASKETS,
    STORAGE_PILE_CENTER,
    storage_workcell,
)
from graphcloth.trials import LOCAL_RAY, TrialRunner, load_records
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
    # the episode stops once the table is clear, else when the budget (--attempts 3) is
    # spent; one grasp may store two items (a double grasp)
    if result["success"]:
        assert result["grasps"][-1]["stored_items"], "went on after the table was clear"
    else:
        assert len(result["grasps"]) == 3
    shares = [item["basket_share"] for item in result["final_items"]]
    assert len(shares) == 2 and sum(q >= 0.8 for q in shares) == result["items_stored"]
    # recorded in order
    assert [g["attempt"] for g in result["grasps"]] == list(range(len(result["grasps"])))
    stored = [k for g in result["grasps"] for k in g["stored_items"]]
    assert len(stored) == result["items_stored"]
    for grasp in result["grasps"]:
        assert grasp["success"] == bool(grasp["stored_items"])
        assert grasp["double"] == (len(grasp["held_items"]) > 1)
        if grasp["robot_time_s"] > 0:
            assert grasp["arm"] in ("left", "right")
        assert grasp["empty"] == (not grasp["held_items"]) or grasp["reason"].startswith("motion")
        # every picture waited for rest, within the cap (at rest or at it, never beyond)
        rest = grasp["rest"]
        assert 0.0 < rest["seconds"] <= StoreConfig().rest_cap_s + 1e-9
        assert rest["at_rest"] == (rest["test"] == "window")
        assert rest["at_rest"] == (rest["speed"] < StoreConfig().rest_speed)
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
    with pytest.raises(ValueError, match="reach_x must be increasing"):
        StoreConfig(reach_x=(0.8, 0.5))
    with pytest.raises(ValueError, match="grasp_yaws"):
        StoreConfig(grasp_yaws=())
    with pytest.raises(ValueError, match="grasp_yaws"):
        StoreConfig(grasp_yaws=(None, 7.0))
    with pytest.raises(ValueError, match="timing"):
        StoreConfig(timing="fast")
    with pytest.raises(ValueError, match="hanging carry"):
        StoreConfig(timing="stop")
    assert StoreConfig(timing="stop", carry="fixed").timing == "stop"
    with pytest.raises(ValueError, match="carry"):
        StoreConfig(carry="high")
    with pytest.raises(ValueError, match="carry_clearance"):
        StoreConfig(carry_clearance=-0.01)
    with pytest.raises(ValueError, match="rest_window_s"):
        StoreConfig(rest_window_s=0.01)
    with pytest.raises(ValueError, match="rest_cap_s"):
        StoreConfig(rest_cap_s=-1.0)
    with pytest.raises(ValueError, match="basket_margin"):
        StoreConfig(basket_margin=0.0)
    with pytest.raises(ValueError, match="unknown StoreConfig field"):
        StoreConfig.from_mapping({"itemz": 3})
    # options removed after their figures (docs/results/storage.md): a saved config that
    # has one at its off value loads, one that sets it is refused and says so
    for removed, off, on in (
        ("lay_down", False, True),
        ("release_spots", "fixed", "lowest"),
        ("baskets_apart", False, True),
    ):
        assert StoreConfig.from_mapping({removed: off, "items": 3}) == StoreConfig(items=3)
        with pytest.raises(ValueError, match=f"StoreConfig.{removed} was removed"):
            StoreConfig.from_mapping({removed: on})
    assert StoreConfig(items=3).attempts == 6
    assert StoreConfig.from_mapping(StoreConfig(items=3).to_json()) == StoreConfig(items=3)
    free = StoreConfig(reach_x=None, grasp_yaws=(0.5,))
    assert StoreConfig.from_mapping(free.to_json()) == free


def test_sim_store_refuses_an_unknown_strategy(tmp_path, capsys):
    assert main(["sim", "store", "--strategy", "fingers", "--out", str(tmp_path)]) == 1
    assert "unknown strategy 'fingers'" in capsys.readouterr().err
    with pytest.raises(UsageError, match="items"):
        store_config(_args(items=9, config=None, strategy=None))


def _args(**values):
    defaults = {"seed": 0, "segmentation": None, "attempts": None}
    return argparse.Namespace(**{**defaults, **values})


def test_untrained_segmentation_rows_are_reported_not_run():
    rows, run = storage_experiment(
        QUICK_STORAGE, segmentation_rows=("ours", "supervised"), strategy_rows=()
    )
    assert run.records == []
    assert [r["segmentation"] for r in rows] == ["ours", "supervised"]
    assert all(r["trials"] == 0 and r["success_pct"] is None for r in rows)
    assert rows[0]["study_pct"] == 94.0
    text = storage_markdown(rows, size=QUICK_STORAGE, seed=0)
    assert "not run" in text and "Table 1" in text
    with pytest.raises(ValueError, match="neither given"):
        storage_experiment(QUICK_STORAGE, segmentation_rows=(), strategy_segmentation="ours")


def test_storage_trials_one_per_row_and_pile_seed_table_two_reuses_table_one():
    size = replace(QUICK_STORAGE, trials=2)
    trials = storage_trials(
        size, rng=5, models={"ours": "m/ours.safetensors"},
        segmentation_rows=("ours", "unweighted", "oracle"), strategy_rows=("wrinkles", "chamfer"),
        strategy_segmentation="oracle",
    )  # fmt: skip
    keys = [t.key for t in trials]
    # "unweighted" has no model: no trial; Table 2's wrinkles row is Table 1's oracle row
    assert keys == [
        "t1-ours-s5", "t1-ours-s6", "t1-oracle-s5", "t1-oracle-s6", "t2-chamfer-s5",
        "t2-chamfer-s6",
    ]  # fmt: skip
    assert trials[0].config["model"] == "m/ours.safetensors"
    assert trials[2].config["model"] is None
    assert {t.config["episode"]["items"] for t in trials} == {size.items}


def test_storage_workcell_both_arms_reach_the_pile_and_their_own_basket():
    from planners.motion import MotionPlanner
    from robots.baxter import PARKED_POSE, load_baxter
    from robots.scene import workcell_obstacles

    workcell = storage_workcell((160, 120))
    top = workcell.table.top_z
    names = [o.name for o in workcell_obstacles(workcell)]
    assert "basket_floor" in names and "basket_left_floor" in names
    config = StoreConfig()
    for arm, side in (("left", 1.0), ("right", -1.0)):
        planner = MotionPlanner(load_baxter(arm).add_obstacles(workcell_obstacles(workcell)))
        start = np.array(PARKED_POSE[arm])
        # top-down grasps on the arm's side of the pile, near and far, then the straight descent
        for x in (STORAGE_PILE_CENTER[0] - 0.15, config.reach_x[1]):
            above = np.array([x, side * 0.1, top + 0.13])
            q = planner.solve_ik(above, q0=start, rng=0)
            planner.cartesian_path(q, np.array([0.0, 0.0, -0.1]))
        # the release above its own basket's rim
        basket = np.array(STORAGE_BASKETS[arm])
        assert np.sign(basket[1]) == side
        rim = top + STORAGE_BASKET_SIZE[2]
        planner.solve_ik(np.array([*basket, rim + config.release_height + 0.1]), q0=start, rng=0)


def test_storage_table_on_ray_equals_the_serial_run_and_resumes(local_ray, tmp_path):
    # one 1-item episode of one grasp: the smallest storage trial (about 20 s of CPU each)
    size = replace(QUICK_STORAGE, items=1)
    config = StoreConfig(max_attempts=1, video_size=(32, 32))
    spec = {"segmentation_rows": ("oracle",), "strategy_rows": (), "config": config}
    serial, run = storage_experiment(size, rng=3, out=tmp_path / "serial", **spec)
    on_ray, ray_run = storage_experiment(
        size, rng=3, out=tmp_path / "ray", runner=TrialRunner(ray=LOCAL_RAY, progress=False),
        **spec,
    )  # fmt: skip
    assert not run.failed and not ray_run.failed
    timing = ("wall_s_per_grasp",)
    assert [{k: v for k, v in r.items() if k not in timing} for r in on_ray] == [
        {k: v for k, v in r.items() if k not in timing} for r in serial
    ]
    assert serial[0]["trials"] == 1 and serial[0]["grasps"] == 1
    outcome = ray_run.records[0].outcome
    assert outcome["grasps"][0]["attempt"] == 0 and outcome["items"] == 1
    # a rerun rebuilds the same table from the files and runs no trial
    made = (tmp_path / "serial" / "trials" / "t1-oracle-s3.json").stat().st_mtime_ns
    again, _ = storage_experiment(size, rng=3, out=tmp_path / "serial", **spec)
    assert again == serial
    assert (tmp_path / "serial" / "trials" / "t1-oracle-s3.json").stat().st_mtime_ns == made
    assert set(load_records(tmp_path / "serial")) == {"t1-oracle-s3"}
