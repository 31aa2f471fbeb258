"""``graphcloth plan pick``: a plan and an overlay from RGB, depth and label files."""

import argparse

import cv2
import numpy as np
import pytest

from graphcloth.cli.plan_pick import add_pick_parser, read_depth
from planners.task.pick import PickPlan


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser()
    add_pick_parser(parser.add_subparsers(dest="plan_kind", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


@pytest.fixture
def pile(tmp_path):
    """Two areas on the default camera's 640 x 480 image; area 2 lies higher (nearer)."""
    labels = np.zeros((480, 640), np.uint8)
    labels[100:300, 100:300] = 1
    labels[150:350, 350:560] = 2
    depth_mm = np.full((480, 640), 1300, np.uint16)
    depth_mm[labels == 1] = 1280
    depth_mm[labels == 2] = 1250
    depth_mm[120, 120] = 0  # no reading
    rgb = np.full((480, 640, 3), 90, np.uint8)
    cv2.imwrite(str(tmp_path / "rgb.png"), rgb)
    cv2.imwrite(str(tmp_path / "depth.png"), depth_mm)
    cv2.imwrite(str(tmp_path / "labels.png"), labels)
    return tmp_path


def test_plan_pick_writes_a_plan_and_an_overlay(pile, capsys):
    status = _run(
        ["pick", str(pile / "rgb.png"), "--depth", str(pile / "depth.png"), "--labels",
         str(pile / "labels.png"), "--strategy", "chamfer", "--out", str(pile / "plan.json"),
         "--viz", str(pile / "plan.png")]
    )  # fmt: skip
    assert status == 0 and "2 picks" in capsys.readouterr().out
    plan = PickPlan.load(pile / "plan.json")
    assert [step.area for step in plan.steps] == [2, 1]
    assert all(step.pick.node >= 0 for step in plan.steps)
    assert plan.steps[0].depth == pytest.approx(1.25)
    assert cv2.imread(str(pile / "plan.png")).shape == (480, 640, 3)


def test_depth_png_zero_is_no_reading(pile):
    depth = read_depth(pile / "depth.png")
    assert np.isnan(depth[120, 120]) and depth[0, 0] == pytest.approx(1.3)


def test_size_mismatch_is_an_error(pile):
    cv2.imwrite(str(pile / "small.png"), np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match="differ in size"):
        _run(["pick", str(pile / "rgb.png"), "--depth", str(pile / "depth.png"), "--labels",
              str(pile / "small.png"), "--out", str(pile / "plan.json")])  # fmt: skip


def test_overlay_marks_each_grasp_and_checks_sizes():
    from graphcloth.grasp.draw import draw_pick_plan
    from planners.task.pick import Pick, Place, Target

    steps = tuple(
        Pick(k + 1, Target(-1, xy), 1.0, (0.0, 0.0, 0.0), "centroid", 0.0)
        for k, xy in enumerate([(20.0, 30.0), (60.0, 40.0)])
    )
    plan = PickPlan(image_size=(80, 60), place=Place((0.7, -0.6, 0.2)), steps=steps)
    image = np.full((60, 80, 3), 100, np.uint8)
    overlay = draw_pick_plan(image, plan)
    assert (overlay[30, 20] != 100).any() and (overlay[40, 60] != 100).any()
    assert (overlay[5, 75] == 100).all() and (image == 100).all()  # input untouched
    with pytest.raises(ValueError, match="plan is"):
        draw_pick_plan(image[:50], plan)
