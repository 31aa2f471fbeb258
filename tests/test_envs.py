"""The Gymnasium environments: registered, pass the env checker, and act through the episodes'
own motion planning and simulation.

Scenes are small but real: a coarse cloth mesh (5 cm edges), no self-collision, 160 x 120
overhead images and a short settle, so that a reset takes a few seconds on 2 cores.
"""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import graphcloth.envs
from graphcloth.envs import ENV_IDS


@pytest.fixture(scope="module")
def scene_options(tmp_path_factory):
    return {
        "edge_length": 0.05, "self_collision": False, "settle_s": 0.3,
        "cache": str(tmp_path_factory.mktemp("env_mesh_cache")),
    }  # fmt: skip


def _make(task, scene_options, **kwargs):
    return gymnasium.make(ENV_IDS[task], scene_options=scene_options, **kwargs).unwrapped


@pytest.mark.parametrize("task", ["fold", "flatten"])
def test_env_checker_passes(task, scene_options):
    env = _make(task, scene_options)
    try:
        check_env(env, skip_render_check=True)
    finally:
        env.close()


def test_ids_are_registered_on_import():
    assert graphcloth.envs.ENV_IDS == {
        "fold": "graphcloth/GarmentFold-v0", "flatten": "graphcloth/GarmentFlatten-v0"
    }  # fmt: skip
    for env_id in ENV_IDS.values():
        assert env_id in gymnasium.registry


def test_fold_step_runs_the_planned_fold_and_scores_its_node(scene_options):
    env = _make("fold", scene_options, category="trousers")
    try:
        observation, start = env.reset(seed=5)
        assert observation["rgb"].shape == (120, 160, 3) and observation["rgb"].dtype == np.uint8
        assert observation["depth"].shape == (120, 160)
        assert start["category"] == "trousers" and start["coverage"] == pytest.approx(1.0)
        action = env.planned_action()
        before = env.scene.cloth.vertices().copy()
        # laid as the fold task lays trousers, the far edge within Baxter's top-down reach
        # (at SceneConfig's defaults, as flattening lays them, it lies at x 0.88 m)
        assert before[:, 0].max() <= 0.825
        after, reward, terminated, truncated, info = env.step(action)
        # the pick-and-place ran and moved the cloth: the held part travelled and the view
        # changed (whether this fold lands well is the accuracy question of the episodes, not
        # of the env; on this 5 cm mesh the coverage, cells within 1 cm of a vertex, can stay
        # within 0.2 % of its start after a fold)
        assert info["reason"] is None
        assert np.linalg.norm(env.scene.cloth.vertices() - before, axis=1).max() > 0.05
        assert not np.array_equal(after["rgb"], observation["rgb"])
        # the reward is the study's node placement: 1 exactly when the held vertex ended
        # within the place radius
        assert info["placement_error_m"] is not None
        assert reward == float(info["placement_error_m"] <= env.config.place_radius)
        assert info["placed"] is (reward == 1.0)
        assert not terminated and not truncated
    finally:
        env.close()


def test_a_pick_off_the_garment_fails_without_moving_and_truncates(scene_options):
    env = _make("fold", scene_options, max_steps=1, render_mode="rgb_array")
    try:
        observation, _ = env.reset(seed=2)
        # the robot view (640 x 480) beside the overhead view
        frame = env.render()
        assert frame.shape == (480, 1280, 3) and frame.dtype == np.uint8
        rows, columns = np.nonzero(~env.observation.mask)
        corner = np.array([columns[0], rows[0], 80, 60], np.float32)
        after, reward, terminated, truncated, info = env.step(corner)
        assert "not on the garment" in info["reason"]
        assert reward == 0.0 and not terminated and truncated
        np.testing.assert_array_equal(after["depth"], observation["depth"])
    finally:
        env.close()


def test_flatten_reward_is_the_change_of_the_flatten_score(scene_options):
    env = _make("flatten", scene_options)
    try:
        _, start = env.reset(seed=4)
        assert start["error_px"] > env.flat_error_px
        _, reward, _, _, info = env.step(env.planned_action())
        assert info["error_px"] is not None
        expected = (start["error_px"] - info["error_px"]) / start["error_px"]
        assert reward == pytest.approx(expected)
        # after the first step the score so far is that step's reward
        assert info["score"] == pytest.approx(reward)
    finally:
        env.close()


def test_the_flatten_env_lays_trousers_as_scene_config_does(scene_options):
    """The fold task's layout (the trousers moved and shrunk within reach) is not the
    flattening's: its trousers lie centred where :class:`SceneConfig` puts them."""
    from graphcloth.pipeline.scene import SceneConfig

    env = _make("flatten", scene_options, category="trousers")
    try:
        env.reset(seed=5)
        default = SceneConfig("trousers")
        assert env.scene.config.far_edge_x is None
        assert env.scene.config.max_half_length == default.max_half_length
        assert env.scene.position == pytest.approx(default.position)
    finally:
        env.close()


def test_bad_input_is_refused(scene_options):
    fold = _make("fold", scene_options)
    with pytest.raises(gymnasium.error.ResetNeeded):
        fold.step(np.zeros(4, np.float32))
    with pytest.raises(ValueError, match="unknown category"):
        _make("fold", scene_options, category="hat")
    with pytest.raises(ValueError, match="cannot start flat"):
        _make("flatten", scene_options, state="flat")
    with pytest.raises(ValueError, match="scene_options cannot set 'seed'"):
        _make("fold", {"seed": 3})
    with pytest.raises(ValueError, match="max_steps"):
        _make("fold", scene_options, max_steps=0)
    with pytest.raises(ValueError, match="unknown reset option"):
        fold.reset(seed=0, options={"colour": "red"})
    fold.reset(seed=0)
    try:
        with pytest.raises(ValueError, match="outside the image"):
            fold.step(np.array([10, 10, 400, 10], np.float32))
        with pytest.raises(ValueError, match="shape"):
            fold.step(np.zeros(3, np.float32))
        with pytest.raises(ValueError, match="finite"):
            fold.step(np.array([np.nan, 0, 0, 0], np.float32))
    finally:
        fold.close()


def test_importing_the_envs_is_light_and_changes_no_environment_variable():
    import subprocess
    import sys

    code = (
        "import os, sys; before = dict(os.environ); import graphcloth.envs; "
        "print(dict(os.environ) == before, "
        "[m for m in ('torch', 'mujoco', 'ompl', 'pinocchio') if m in sys.modules])"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "True []"
