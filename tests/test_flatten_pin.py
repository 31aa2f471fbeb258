"""The pinned pull: the other arm holds the garment behind the pick while one arm pulls."""

import numpy as np
import pytest

from graphcloth.pipeline.config import ConfigError
from graphcloth.pipeline.flatten_config import FlattenConfig
from planners.motion import MotionPlanningError


def test_the_pin_distance_is_positive_and_needs_the_robot_only_transits():
    assert FlattenConfig().pin_behind_m is None
    assert FlattenConfig(pin_behind_m=0.08).step_options().pin_behind_m == 0.08
    for bad in (0.0, -0.05, float("inf")):
        with pytest.raises(ConfigError, match="pin_behind_m must be in"):
            FlattenConfig(pin_behind_m=bad)
    with pytest.raises(ConfigError, match="pin_behind_m needs robot_only_transits"):
        FlattenConfig(pin_behind_m=0.08, robot_only_transits=False)
    with pytest.raises(ConfigError, match="pin_behind_m must be in"):
        FlattenConfig(by_category={"trousers": {"pin_behind_m": -1.0}})


@pytest.fixture(scope="module")
def trousers(cache):
    from graphcloth.pipeline.scene import make_scene

    with make_scene("trousers", seed=0, state="flat", cache=cache) as scene:
        yield scene, scene.observe()


def _on_garment(observation, point) -> bool:
    col, row = observation.camera.world_to_pixel(np.asarray(point)[None, :])[0, :2]
    return bool(observation.mask[int(row), int(col)])


def _garment_point(observation, fraction: float) -> np.ndarray:
    """The garment's surface point at a share of its pixels' column range, on its middle row."""
    from graphcloth.pipeline.perception import surface_point

    rows, cols = np.nonzero(observation.mask)
    row = int(np.median(rows))
    on_row = cols[rows == row]
    col = int(on_row.min() + fraction * (on_row.max() - on_row.min()))
    return surface_point(observation, (float(col), float(row)))


def test_the_pins_lie_on_the_garment_behind_the_pick_or_nowhere(trousers):
    from graphcloth.pipeline.step_pin import PIN_NEAREST_SHARE, pin_arms, pin_points

    scene, observation = trousers
    pick = _garment_point(observation, 0.5)
    place = pick + np.array([0.0, 0.05, 0.0])
    pins = pin_points(observation, pick, place, 0.08, scene.table_top_z)
    assert len(pins) >= 2
    for pin in pins:
        assert _on_garment(observation, pin) and pin[2] >= scene.table_top_z
        # within the nearest share of the asked distance (each point seen again from the
        # view's depth: within a pixel, about 2 mm), never ahead of the pick
        offset = pin[:2] - pick[:2]
        assert PIN_NEAREST_SHARE * 0.08 - 0.003 <= np.linalg.norm(offset) <= 0.08 + 0.003
        assert offset[1] < 0.003
    # the first straight against the pull (-y): the arm on the pin's side pins
    offset = pins[0][:2] - pick[:2]
    assert offset[1] < 0 and abs(offset[0]) < 0.003
    assert pin_arms(pick, pins[0]) == ("left", "right")
    assert pin_arms(pick, pick + [0.0, 0.1, 0.0]) == ("right", "left")
    # a pull from far off the garment has nothing of it behind its pick
    outside = pick + np.array([0.0, 1.0, 0.0])
    assert pin_points(observation, outside, outside + [0.0, 0.05, 0.0], 0.08, 0.0) == []
    assert pin_points(observation, pick, pick, 0.08, scene.table_top_z) == []
    with pytest.raises(ValueError, match="behind_m"):
        pin_points(observation, pick, place, 0.0, scene.table_top_z)


def test_the_pull_is_planned_around_the_pinning_arm(trousers):
    from graphcloth.pipeline.step_pin import pin_points, plan_pin

    scene, observation = trousers
    pick = _garment_point(observation, 0.5)
    # a pull towards the right (-y) pinned on the left of its pick by the left arm
    pin_target = pin_points(
        observation, pick, pick - np.array([0.0, 0.05, 0.0]), 0.04, scene.table_top_z
    )[0]
    assert pin_target[1] > pick[1]
    pin = plan_pin(
        scene.planners["left"], pin_target, start=scene.arm_q("left"), home=scene.home["left"],
        pull_arm="right", workcell=scene.workcell, timeout_s=1.0, seed=3,
    )  # fmt: skip
    assert pin.arm == "left"
    # the pin arm's grasp frame ends on the pinch
    frame = scene.planners["left"].robot.forward_kinematics(pin.q)[:3, 3]
    assert np.linalg.norm(frame - pin_target) < 0.005
    assert np.allclose(pin.to_pin.positions[-1], pin.q)
    assert np.allclose(pin.away.positions[0], pin.q)
    assert np.allclose(pin.away.positions[-1], scene.home["left"])
    # the right arm reaching for the pinch itself is free with the left arm parked, and in
    # collision with the left arm where it pins
    free = scene.planners["right"]
    q = free.solve_ik(pin_target + np.array([0.0, 0.0, 0.01]), q0=free.robot.neutral(), rng=1)
    assert not free.robot.in_collision(q)
    assert pin.pull_planner.robot.in_collision(q)
    with pytest.raises(MotionPlanningError, match="collision"):
        pin.pull_planner.check_start(q)


@pytest.mark.slow
def test_a_pinned_pull_holds_the_garment_at_the_pin_and_both_arms_come_home(cache):
    # about 30 s on 2 loaded cores: the scene, two views and one pinned pull
    from graphcloth.pipeline.flattening import run_flatten_episode
    from graphcloth.pipeline.scene import make_scene

    # tuning seed 19's first pull (towards the robot, on the left): its pin straight behind
    # leaves the forearms crossing, the one turned 45 degrees is pinned by the right arm
    config = FlattenConfig(max_steps=1, by_category={"trousers": {"pin_behind_m": 0.15}})
    with make_scene("trousers", seed=19, state="displaced", cache=cache) as scene:
        before = scene.cloth.vertices().copy()
        result = run_flatten_episode(scene, config, rng=20)
        after = scene.cloth.vertices()
        for arm in ("left", "right"):
            assert scene.cloth.grasped(arm) == []
            assert np.abs(scene.arm_q(arm) - scene.home[arm]).max() < 0.05
    (step,) = result.steps
    assert step.reason is None and step.arm == "left" and step.pin_m is not None
    assert step.to_json()["pin_m"] == step.pin_m
    pin = np.asarray(step.pin_m)
    near_pin = np.linalg.norm(before[:, :2] - pin[:2], axis=1) < 0.02
    held = before[step.grasped_vertex]
    assert near_pin.any() and np.linalg.norm(pin[:2] - held[:2]) > 0.1
    moved = np.linalg.norm((after - before)[:, :2], axis=1)
    # the pinched cloth stays where it was while the held vertex is carried
    assert moved[near_pin].max() < 0.01 and moved[step.grasped_vertex] > 0.03
    assert result.errors[1] < result.errors[0]
