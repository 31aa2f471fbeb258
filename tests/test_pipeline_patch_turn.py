"""A held patch turned over with a fold's carry (:mod:`graphcloth.pipeline.patch_turn`)."""

import mujoco
import numpy as np
import pytest

from graphcloth.pipeline.config import ConfigError, FoldConfig
from graphcloth.pipeline.patch_turn import (
    TURN_PERIOD_S,
    TURNS_PER_FRAME,
    PatchTurn,
    carry_frames,
    swept_angle,
    turn_about,
)
from graphcloth.pipeline.scene import make_scene
from robots.checks import ArgumentValueError

PICK = np.array([0.6, 0.1, 0.8])
PLACE = np.array([0.6, 0.3, 0.82])


def test_the_swept_angle_follows_the_arc_from_the_pick_to_the_place():
    assert swept_angle(PICK, PICK, PLACE) == pytest.approx(0.0)
    assert swept_angle(0.5 * (PICK + PLACE) + [0.0, 0.0, 0.1], PICK, PLACE) == pytest.approx(
        np.pi / 2
    )
    assert swept_angle(PLACE, PICK, PLACE) == pytest.approx(np.pi)
    # a quarter of the way across the arc is a third of the way round: 1 - cos(pi/3) = 1/2
    assert swept_angle(PICK + 0.25 * (PLACE - PICK), PICK, PLACE) == pytest.approx(np.pi / 3)
    # beyond either end it stays there (the lift, the over-fold)
    assert swept_angle(PICK - [0.0, 0.05, 0.0], PICK, PLACE) == 0.0
    assert swept_angle(PLACE + [0.0, 0.05, 0.0], PICK, PLACE) == pytest.approx(np.pi)
    with pytest.raises(ArgumentValueError, match="apart horizontally"):
        swept_angle(PICK, PICK, PICK + [0.0, 0.0, 0.1])


def test_a_turn_swings_the_inner_side_down_then_back_reversed():
    axis = np.array([-1.0, 0.0, 0.0])  # z x (0, 1, 0): the fold of PICK onto PLACE
    inner = np.array([[0.0, 0.03, 0.0], [0.01, 0.0, 0.0]])
    np.testing.assert_allclose(turn_about(inner, axis, 0.0), inner, atol=1e-12)
    # half way over the inner vertex hangs below the grasped one; along the fold line unmoved
    np.testing.assert_allclose(
        turn_about(inner, axis, np.pi / 2), [[0.0, 0.0, -0.03], [0.01, 0.0, 0.0]], atol=1e-12
    )
    np.testing.assert_allclose(
        turn_about(inner, axis, np.pi), [[0.0, -0.03, 0.0], [0.01, 0.0, 0.0]], atol=1e-12
    )


def test_a_turned_hold_lays_the_patch_reversed_about_the_grasped_vertex(cache):
    with make_scene("short-sleeve-top", seed=0, cache=cache) as scene:
        cloth, simulation = scene.cloth, scene.simulation
        site = scene.grasp_site("left")
        grasped = cloth.vertices()[next(iter(cloth.garment.keypoint_vertices.values()))]
        site[:3, 3] = grasped
        held = cloth.grasp("left", site, radius=0.05)
        assert len(held) >= 3
        start = cloth.vertices()[held]
        # a fold whose place is the grasp point itself: the carry has swept the half turn
        toward = np.array([0.0, 1.0, 0.0])
        turn = PatchTurn(cloth, "left", grasped - 0.2 * toward, grasped)
        turn.hold(grasped, held)
        turn.update(grasped)
        model = simulation.model
        active = [
            e for e in (
                mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, name)
                for name in cloth.garment.grasp_equalities["left"]
            ) if simulation.data.eq_active[e]
        ]  # fmt: skip
        assert len(active) == len(held)
        anchors = simulation.model.eq_data[active, :3].copy()
        # sliding back towards the pick does not turn it back (the most swept angle holds):
        # the patch moves with the grasp point, every vertex alike
        turn.update(grasped - 0.1 * toward)
        shift = simulation.model.eq_data[active, :3] - anchors
        np.testing.assert_allclose(shift, np.repeat(shift[:1], len(shift), axis=0), atol=1e-9)
        assert np.linalg.norm(shift[0]) == pytest.approx(0.1)
        turn.update(grasped)
        simulation.step(100)
        end = cloth.vertices()[held]
        # the patch is reversed along the carry about the grasped vertex (the grasp point's
        # vertex), the same along the fold line: its mirror image, not its translation
        mirrored = start[0] + (start - start[0]) * [1.0, -1.0, -1.0]
        assert np.max(np.linalg.norm(end - mirrored, axis=1)) < 0.01
        moved = np.linalg.norm(end - start, axis=1)[1:]
        offset = np.abs((start - start[0])[1:, 1])
        assert np.all(moved[offset > 0.01] > 0.015)
        # held at its first points again, it goes back
        cloth.hold_at("left", start)
        simulation.step(100)
        assert np.max(np.linalg.norm(cloth.vertices()[held] - start, axis=1)) < 0.01
        with pytest.raises(ArgumentValueError, match="held vertices"):
            cloth.hold_at("left", start[:1])
        cloth.release("left")
        # let go, nothing is re-anchored
        turn.update(grasped)
        assert cloth.grasped("left") == []


def test_carry_frames_turn_the_patch_often_and_pass_every_fifth_call_on():
    seen, frames = [], []

    class Turn:
        arm = "left"

        def update(self, point):
            seen.append(point.copy())

    assert carry_frames(frames.append, None, None) == {"on_frame": frames.append}
    run = carry_frames(frames.append, Turn(), lambda arm: np.eye(4))
    assert run["frame_period_s"] == TURN_PERIOD_S
    for call in range(2 * TURNS_PER_FRAME):
        run["on_frame"](call)
    assert len(seen) == 2 * TURNS_PER_FRAME
    assert frames == [TURNS_PER_FRAME - 1, 2 * TURNS_PER_FRAME - 1]


def test_the_turn_reaches_the_fold_steps_and_is_a_flag():
    assert FoldConfig().step_options().turn_patch is False
    assert FoldConfig.from_mapping({"turn_patch": True}).step_options().turn_patch is True
    for bad in (1, "yes", None):
        with pytest.raises(ConfigError, match=r"FoldConfig\.turn_patch"):
            FoldConfig(turn_patch=bad)


def test_the_folds_of_the_turn_roles_turn_their_patch():
    from graphcloth.pipeline.folding import _FoldTask

    config = FoldConfig.from_mapping(
        {"turn_roles": ["sleeve_left", "sleeve_right"], "pinch_roles": ["hem_left"]}
    )
    assert config.turn_roles == ("sleeve_left", "sleeve_right")
    task = _FoldTask(None, config, "short-sleeve-top", 0, None, None)
    # short sleeve top: both sleeves, then both hem corners (the first of them pinched)
    assert [task._options(k).turn_patch for k in range(4)] == [True, True, False, False]
    assert [task._options(k).grasp_vertices for k in range(4)] == [None, None, 1, None]
    assert _FoldTask(None, config, "trousers", 0, None, None)._options(0).turn_patch is False
    assert _FoldTask(None, config, None, 0, None, None)._options(0).turn_patch is False
    # turn_patch turns every fold's patch
    every = _FoldTask(None, FoldConfig(turn_patch=True), "trousers", 0, None, None)
    assert every._options(1).turn_patch is True
    for bad in ("sleeve_left", ("sleeve",), (1,)):
        with pytest.raises(ConfigError, match=r"FoldConfig\.turn_roles"):
            FoldConfig(turn_roles=bad)
