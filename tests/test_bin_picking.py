"""Bin picking end to end: a small cart, a coarse mesh, Baxter picks out of it in MuJoCo."""

import json
from dataclasses import replace

import numpy as np
import pytest

from graphcloth.pipeline.bin_config import BinPickConfig
from graphcloth.pipeline.config import ConfigError


def _config(**changes) -> BinPickConfig:
    # two garments at 5 cm, small images, one pick, at most 1.5 s waiting for rest before
    # each picture: the whole episode in about half a minute
    values = dict(
        items=2, image_size=(160, 120), video_size=(96, 72), max_picks=1, seed=0,
        rest_cap_s=1.5,
    )  # fmt: skip
    return BinPickConfig(**{**values, **changes})


def _felzenszwalb_boxes_are_on_cloth(scene) -> None:
    """Felzenszwalb's boxes in the cart: each on an item, none on the walls or the floor."""
    from graphcloth.pipeline.bin_detect import detect_boxes
    from graphcloth.segment.methods import FelzenszwalbSegmenter

    view = scene.view()
    labels = FelzenszwalbSegmenter().segment(view.rgb, view.depth).labels
    boxes = detect_boxes(labels, scene.cart_contents(view), min_pixels=20)
    assert boxes
    for box in boxes:
        # at least 90 % of the box's pixels see cloth (the renderer's labels)
        assert np.mean(view.labels[box.pixels(view.labels.shape)] > 0) >= 0.9


def test_a_quick_bin_picking_episode_runs_end_to_end(tmp_path):
    from graphcloth.pipeline.bin_picking import BinPickRecorder, run_bin_pick_episode
    from graphcloth.pipeline.bin_scene import BinScene

    recorder = BinPickRecorder(tmp_path)
    with BinScene(_config(detection="oracle")) as scene:
        assert scene.in_cart().all()
        _felzenszwalb_boxes_are_on_cloth(scene)
        recorder.watch(scene.video_frame)
        result = run_bin_pick_episode(scene, rng=1, on_frame=recorder.frame, recorder=recorder)
        left = scene.in_cart()
    written = recorder.finish(result)
    assert result.episode.scored and len(result.picks) == 1
    pick = result.picks[0]
    assert pick.boxes >= 1 and pick.box is not None
    # the picture waited for rest, within the cap; a picture at the cap says so
    assert 0.0 < pick.rest["seconds"] <= 1.5 + 1e-9
    assert (pick.rest_note is None) == pick.rest["at_rest"]
    assert pick.rest["at_rest"] == (pick.rest["speed"] < 0.002)
    assert result.settled_s == pytest.approx(scene.settled_s + pick.rest["seconds"])
    # the grasp point lies in the grasped box, at the item the renderer saw there
    x0, y0, x1, y1 = pick.box
    assert x0 <= pick.pick_xy[0] <= x1 and y0 <= pick.pick_xy[1] <= y1
    assert pick.intended_item is not None
    # the robot ran the whole cycle; what left the cart is what the result says
    assert pick.robot_time_s > 5.0
    # the pick records where the grasp frame was as the fingers closed, near the plan's
    assert np.linalg.norm(np.subtract(pick.closed_frame_m, pick.grasp_m)) < 0.01
    assert result.items_left == int(left.sum()) == 2 - len(pick.removed_items)
    assert pick.success == (len(pick.removed_items) == 1)
    assert pick.double == (len(pick.held_items) > 1) and pick.empty == (not pick.held_items)
    # the pinch holds one item here; an item lying on it can leave the cart with it (dragged
    # out, not held), and what reached the mat left the cart
    assert len(pick.held_items) == 1
    assert set(pick.delivered_items) <= set(pick.removed_items)
    document = json.loads(written["result"].read_text())
    assert document["scores"]["picks"] == 1 and document["scores"]["study"]["success_pct"] == 99.0
    for name in ("view_0_rgb.png", "view_0_boxes.png", "plan_0.json", "motion_0.json"):
        assert (tmp_path / name).is_file()
    motion = json.loads((tmp_path / "motion_0.json").read_text())
    entry, grasp, back, release = (np.array(p) for p in motion["waypoints"])
    # the study's waypoint: straight above the grasp, over the cart's rim
    assert np.allclose(entry[:2], grasp[:2]) and np.allclose(back, entry)
    assert entry[2] > scene.cart.rim_z > grasp[2] >= scene.cart.floor_z + 0.024 - 1e-9
    assert "video" in written


def test_the_rest_wait_stops_at_rest_or_at_its_cap_and_says_why():
    from graphcloth.pipeline.bin_scene import BinScene

    # no wait: the picture right after the fall, marked as not measured
    with BinScene(_config(items=1, rest_cap_s=0.0)) as scene:
        assert scene.rest.seconds == 0.0 and not scene.rest.at_rest
        assert "still moving at the cap after 0.00 s" in scene.rest.note()
        # a short cap, a strict rest: the wait runs to the cap and the note gives the speed
        strict = replace(scene.config, rest_speed=1e-9, rest_cap_s=1.0)
        scene.config = strict
        rest = scene.come_to_rest()
        assert rest.seconds == pytest.approx(strict.rest_cap_s) and not rest.at_rest
        assert f"{1000 * rest.speed:.1f} mm/s" in rest.note()
        # a loose rest: one window is enough
        scene.config = replace(strict, rest_speed=10.0)
        rest = scene.come_to_rest()
        assert rest.at_rest and rest.test == "window"
        assert rest.seconds == pytest.approx(strict.rest_window_s)


def test_bin_pick_config_refuses_odd_values():
    from robots.checks import ArgumentValueError

    with pytest.raises(ArgumentValueError, match="motion"):
        BinPickConfig(motion="teleport")
    with pytest.raises(ArgumentValueError, match="height_percentiles"):
        BinPickConfig(height_percentiles=(90.0, 10.0))
    with pytest.raises(ConfigError, match="unknown BinPickConfig field"):
        BinPickConfig.from_mapping({"itmes": 3})
    assert BinPickConfig(items=4).picks == 8 and BinPickConfig(max_picks=3).picks == 3
    # the default layer spacing is that of the simulated cloth: two radii, layers in contact
    from robots.cloth import Fabric

    assert BinPickConfig().layer_spacing == pytest.approx(2 * Fabric().radius)
    with pytest.raises(ArgumentValueError, match="layer_spacing"):
        BinPickConfig(layer_spacing=0.0)
    # the cart's fall is the robots' one (robots.cart), written out
    from robots.cart import CART_FALL_AIR_DRAG

    assert BinPickConfig().fall_air_drag == CART_FALL_AIR_DRAG
    with pytest.raises(ArgumentValueError, match="fall_air_drag"):
        BinPickConfig(fall_air_drag=0.0)
    with pytest.raises(ArgumentValueError, match="rest_cap_s"):
        BinPickConfig(rest_cap_s=-1.0)
    with pytest.raises(ArgumentValueError, match="rest_speed"):
        BinPickConfig(rest_speed=0.0)
    assert BinPickConfig.from_mapping(BinPickConfig().to_json()) == BinPickConfig()
    for name in ("bob_step", "pinch_step"):
        with pytest.raises(ArgumentValueError, match=name):
            BinPickConfig(**{name: 0.0})
    stepped = BinPickConfig(pinch_step=0.003)
    assert BinPickConfig.from_mapping(stepped.to_json()) == stepped


def test_a_saved_config_with_a_removed_field_loads_only_where_it_was_off():
    # main's config before the fifteenth pass's removals, every removed field off
    from graphcloth.pipeline.bin_config import REMOVED_FIELDS

    saved = {**BinPickConfig(items=12).to_json(), **REMOVED_FIELDS}
    loaded = BinPickConfig.from_mapping(saved)
    assert loaded == BinPickConfig(items=12)
    assert not set(REMOVED_FIELDS) & set(loaded.to_json())
    for name, value in (("drag_check", True), ("min_bite", 0.002), ("straight_speed", 0.1)):
        with pytest.raises(ConfigError, match=f"{name} was removed"):
            BinPickConfig.from_mapping({**saved, name: value})
    with pytest.raises(ConfigError, match="unknown BinPickConfig field"):
        BinPickConfig.from_mapping({"drag": True})


def test_the_second_choices_pick_where_the_pinch_step_or_the_walls_left_no_point():
    """One garment, the renderer's boxes (one scene; the choices and their plans, no pick
    run). Its cloth ribbed by hand in the depth image, every other column 5 mm higher: every
    pixel is on a 3 mm step, the parted choice keeps no point, and the choice goes on with
    the box whole (the point the plain pinch takes). A wall clearance wider than the cart's
    half width: no point, and the episode would stop; with ``wall_fallback`` the point is
    chosen at the nearer clearance (the plan avoids the walls)."""
    from graphcloth.pipeline.bin_detect import detect_boxes
    from graphcloth.pipeline.bin_picking import BinPickResult, PickOutcome, _BinPickTask
    from graphcloth.pipeline.bin_scene import BinScene

    config = _config(items=1, detection="oracle", motion="planner", pinch_step=0.003)
    with BinScene(config) as scene:
        task = _BinPickTask(scene, None, 1, BinPickResult(items=1, settled_s=0.0), None, None)
        view = scene.view()
        cloth = view.labels > 0
        ribs = cloth & (np.indices(cloth.shape)[1] % 2 == 0)
        view = replace(view, depth=np.where(ribs, view.depth - 0.005, view.depth))
        heights = scene.heights(view)
        boxes = detect_boxes(view.labels, scene.cart_contents(view), min_pixels=20)
        covered = np.zeros(len(boxes), dtype=bool)

        def choose(**changes):
            scene.config = replace(config, **changes)
            outcome = PickOutcome(0)
            chosen = task._choose_any(0, view, heights, boxes, covered, outcome)
            return chosen, outcome

        parted = PickOutcome(0)
        assert task._choose(0, view, heights, boxes, covered, None, parted) is None
        assert "'pinch' removed every" in parted.reason
        chosen, fallback = choose(pinch_step=0.003)
        assert chosen is not None and fallback.unparted and fallback.reason is None
        # without the option: the same point, chosen at once
        chosen, plain = choose(pinch_step=None)
        assert chosen is not None and not plain.unparted and plain.pick_xy == fallback.pick_xy
        chosen, walled = choose(pinch_step=None, wall_clearance=0.25)
        assert chosen is None and "'obstacle' removed every" in walled.reason
        chosen, near = choose(pinch_step=None, wall_clearance=0.25, wall_fallback=0.03)
        assert chosen is not None and near.near_wall and not walled.near_wall
        grasp = np.array(near.grasp_m)
        assert scene.wall_distance(grasp[None])[0] >= 0.03
    # the episode's scores count the picks each second choice made
    scores = BinPickResult(items=3, picks=[fallback, plain, near]).scores()
    assert (scores["unparted_choices"], scores["near_wall_choices"]) == (1, 1)
    with pytest.raises(ValueError, match="wall_fallback"):
        BinPickConfig(wall_fallback=0.06)
