"""The bin-picking experiment through graphcloth.trials, and the two picking motions."""

import json

import numpy as np
import pytest

from graphcloth.pipeline.bin_config import BinPickConfig


@pytest.fixture(scope="module")
def planner_and_cart():
    from planners.motion import MotionPlanner
    from robots.baxter import PARKED_POSE, load_baxter
    from robots.cart import cart_workcell
    from robots.scene import workcell_obstacles

    workcell = cart_workcell()
    robot = load_baxter("right").add_obstacles(workcell_obstacles(workcell))
    return MotionPlanner(robot), workcell.cart, np.array(PARKED_POSE["right"], dtype=float)


@pytest.mark.parametrize("mode", ["waypoints", "planner"])
def test_both_picking_motions_reach_the_grasp_inside_the_walls(planner_and_cart, mode):
    from graphcloth.pipeline.bin_motion import plan_pick_motion

    planner, cart, home = planner_and_cart
    grasp = np.array([0.62, -0.42, cart.floor_z + 0.03])
    release = np.array([0.62, 0.02, 0.05])
    motion = plan_pick_motion(
        planner, grasp, release, start=home, home=home, mode=mode,
        waypoint_z=cart.rim_z + 0.08, approach_height=0.06, rng=3,
    )  # fmt: skip
    trajectory = motion.trajectory
    close, open_ = (e.time for e in trajectory.gripper_events)
    assert [e.action for e in trajectory.gripper_events] == ["close", "open"]
    at_close = planner.robot.forward_kinematics(trajectory.sample(close).positions)
    at_open = planner.robot.forward_kinematics(trajectory.sample(open_).positions)
    assert np.allclose(at_close[:3, 3], grasp, atol=2e-3)
    assert np.allclose(at_open[:3, 3], release, atol=2e-3)
    assert np.allclose(trajectory.positions[0], home) and np.allclose(
        trajectory.positions[-1], home
    )
    # every knot is collision-free with the cart's walls (the planner's own checks)
    assert all(planner.checker.is_valid(q) for q in trajectory.positions)
    entry = motion.waypoints[0]
    if mode == "waypoints":
        assert entry[2] > cart.rim_z
    else:
        assert np.isclose(entry[2], grasp[2] + 0.06) and entry[2] < cart.rim_z


#: The smallest experiment: one cart of one garment, one pick, the oracle and the planner.
_SMALL = {"trials": 1, "items": 1, "edge_length": 0.05, "image_size": (160, 120),
          "rows": (("oracle", "planner"),)}  # fmt: skip
# at most 1.5 s waiting for rest before each picture (the default's 8 s cost the suite time)
_SMALL_CONFIG = BinPickConfig(max_picks=1, video_size=(96, 72), rest_cap_s=1.5)


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    """The small experiment run serially once (its rows and output folder), for the serial
    and the Ray test."""
    from graphcloth.pipeline.bin_experiment import BinSize, bin_picking_experiment
    from graphcloth.trials import TrialRunner

    out = tmp_path_factory.mktemp("bin_serial")
    rows = bin_picking_experiment(BinSize(**_SMALL), rng=7, config=_SMALL_CONFIG, out=out,
                                  runner=TrialRunner(progress=False))  # fmt: skip
    return rows, out


def test_the_experiment_runs_its_trials_once_and_tabulates_them(serial_run):
    from graphcloth.pipeline.bin_experiment import (
        BinSize,
        bin_picking_experiment,
        bin_picking_trials,
    )
    from graphcloth.trials import TrialRunner, load_records

    size, config = BinSize(**_SMALL), _SMALL_CONFIG
    rows, tmp_path = serial_run
    records = load_records(tmp_path)
    assert list(records) == ["oracle-planner-s7"]
    outcome = records["oracle-planner-s7"].outcome
    assert outcome is not None, records["oracle-planner-s7"].failure
    (row,) = rows
    assert row["trials"] == 1 and row["failed"] == 0 and row["items"] == 1
    assert row["picks"] == len(outcome["picks"]) == 1
    assert row["successes"] == sum(p["success"] for p in outcome["picks"])
    assert row["items_removed"] == 1 - outcome["items_left"]
    # the settling to the first picture, and the pictures taken at the rest cap
    assert row["settle_s_per_cart"] == pytest.approx(outcome["settled_s"], abs=0.01)
    assert row["views_moving"] == sum(p["rest_note"] is not None for p in outcome["picks"])
    # a rerun finds the record and runs nothing: the same table
    again = bin_picking_experiment(size, rng=7, config=config, out=tmp_path,
                                   runner=TrialRunner(progress=False))  # fmt: skip
    assert again == rows
    assert json.loads((tmp_path / "trials" / "oracle-planner-s7.json").read_text())["seed"] == 7
    # the per-trial table: one cart, the row's scores
    (trial,) = bin_picking_trials(size, rng=7, out=tmp_path)
    assert trial["cart"] == 7 and trial["motion"] == "planner"
    for key in ("picks", "successes", "double_grasps", "empty_grasps", "sim_s_per_pick"):
        assert trial[key] == row[key], key
    minutes = records["oracle-planner-s7"].wall_time_s / 60.0
    assert trial["trial_wall_min"] == pytest.approx(minutes, abs=0.05)


def test_the_experiments_trials_on_ray_equal_the_serial_run(serial_run, local_ray, tmp_path):
    """The same trial on a Ray worker: the same picks and table (wall seconds aside)."""
    from graphcloth.pipeline.bin_experiment import BinSize, bin_picking_experiment
    from graphcloth.trials import LOCAL_RAY, TrialRunner, load_records

    serial, serial_out = serial_run
    on_ray = bin_picking_experiment(
        BinSize(**_SMALL), rng=7, config=_SMALL_CONFIG, out=tmp_path,
        runner=TrialRunner(ray=LOCAL_RAY, progress=False),
    )  # fmt: skip

    def timeless(rows):
        return [{k: v for k, v in r.items() if k != "wall_s_per_pick"} for r in rows]

    assert timeless(on_ray) == timeless(serial)
    assert on_ray[0]["picks"] == 1 and on_ray[0]["failed"] == 0
    (ray_record,) = load_records(tmp_path).values()
    (serial_record,) = load_records(serial_out).values()
    for ours, theirs in zip(ray_record.outcome["picks"], serial_record.outcome["picks"],
                            strict=True):  # fmt: skip
        for key in ("grasp_m", "held_items", "removed_items", "robot_time_s", "success"):
            assert ours[key] == theirs[key], key


def test_the_learned_rows_fit_their_detector_once_and_every_trial_reads_it(tmp_path):
    """The learned row end to end (about 40 s: one rendered training cart, one pick): its
    detector is fitted into ``out/models``, named in the trial's config, and reused."""
    from graphcloth.pipeline.bin_experiment import BinSize, bin_picking_experiment
    from graphcloth.trials import TrialRunner, load_records

    size = BinSize(**{**_SMALL, "rows": (("learned", "planner"),)})
    rows = bin_picking_experiment(size, rng=7, config=_SMALL_CONFIG, out=tmp_path,
                                  runner=TrialRunner(progress=False), detector_carts=1)  # fmt: skip
    model = tmp_path / "models" / "bin_pixel_detector.pkl"
    assert model.is_file()
    record = load_records(tmp_path)["learned-planner-s7"]
    assert record.outcome is not None, record.failure
    assert record.config["episode"]["detector_file"] == str(model)
    assert record.outcome["provenance"]["scene"]["detection"] == "learned"
    assert rows[0]["picks"] == len(record.outcome["picks"]) == 1
    # a rerun with the same training set reads the file back instead of fitting again
    fitted = model.stat().st_mtime_ns
    bin_picking_experiment(size, rng=7, config=_SMALL_CONFIG, out=tmp_path,
                           runner=TrialRunner(progress=False), detector_carts=1)  # fmt: skip
    assert model.stat().st_mtime_ns == fitted
    # one fitted on carts of another fall (the earlier 8 / s) is stale and fitted again
    about = tmp_path / "models" / "bin_pixel_detector.json"
    trained_on = json.loads(about.read_text())
    assert trained_on["fall_air_drag"] == BinPickConfig().fall_air_drag
    about.write_text(json.dumps({**trained_on, "fall_air_drag": 8.0}))
    bin_picking_experiment(size, rng=7, config=_SMALL_CONFIG, out=tmp_path,
                           runner=TrialRunner(progress=False), detector_carts=1)  # fmt: skip
    assert model.stat().st_mtime_ns != fitted
    assert json.loads(about.read_text()) == trained_on


@pytest.mark.parametrize(
    "argv",
    [
        ["sim", "bin-pick", "--seed", "-1"],
        ["sim", "bin-pick", "--seed", "99999999999999999999"],
        ["sim", "bin-pick", "--items", "0"],
        ["sim", "bin-pick", "--picks", "-2"],
        ["experiment", "bin-picking", "--quick", "--seed", "-1"],
        ["experiment", "bin-picking", "--quick", "--seed", "99999999999999999999"],
        ["experiment", "bin-picking", "--quick", "--trials", "99999999999999999999"],
        ["experiment", "bin-picking", "--quick", "--items", "61"],
        ["experiment", "bin-picking", "--quick", "--detector-carts", "0"],
    ],
)
def test_the_commands_refuse_odd_values_in_one_line_before_any_work(argv, tmp_path, capsys):
    from graphcloth.cli import main

    assert main([*argv, "--out", str(tmp_path / "out")]) == 1
    errors = [line for line in capsys.readouterr().err.splitlines() if "error:" in line]
    assert len(errors) == 1 and errors[0].startswith("graphcloth: error:")
    assert not (tmp_path / "out").exists()
