"""Bin picking end to end: a small cart, a coarse mesh, Baxter picks out of it in MuJoCo."""

import json

import numpy as np
import pytest

from graphcloth.pipeline.bin_config import BinPickConfig
from graphcloth.pipeline.config import ConfigError


def _config(**changes) -> BinPickConfig:
    # two garments at 5 cm, small images, one pick: the whole episode in about half a minute
    values = dict(items=2, image_size=(160, 120), video_size=(96, 72), max_picks=1, seed=0)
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
    # the grasp point lies in the grasped box, at the item the renderer saw there
    x0, y0, x1, y1 = pick.box
    assert x0 <= pick.pick_xy[0] <= x1 and y0 <= pick.pick_xy[1] <= y1
    assert pick.intended_item is not None
    # the robot ran the whole cycle; what left the cart is what the result says
    assert pick.robot_time_s > 5.0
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
    assert BinPickConfig.from_mapping(BinPickConfig().to_json()) == BinPickConfig()
