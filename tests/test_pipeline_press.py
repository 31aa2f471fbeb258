"""The press of a fold's crease (:mod:`graphcloth.pipeline.press`): a pad at the closed
fingertips that meets the cloth only while it presses."""

import mujoco
import numpy as np
import pytest

from graphcloth.pipeline.config import ConfigError, FoldConfig
from graphcloth.pipeline.grasping import choose_arm
from graphcloth.pipeline.press import crease_top, pad_geom_name, pads_touching, plan_press
from graphcloth.pipeline.scene import make_scene
from graphcloth.pipeline.step_execution import crease_height, press_flap
from robots.baxter import arm_joint_names


def _fold_by_hand(scene, vertex, place, seconds=1.6):
    """Carry ``vertex`` over a half circle onto ``place`` with the cloth's drag pin (no arm),
    let it go and let it settle: a fold with the crease the 4 cm mesh leaves."""
    cloth, simulation = scene.cloth, scene.simulation
    start = cloth.vertices()[vertex].copy()
    middle, half = 0.5 * (start + place), 0.5 * np.linalg.norm(place[:2] - start[:2])
    cloth.pin_vertex(vertex, start)
    steps = int(seconds / simulation.model.opt.timestep)
    for k in range(1, steps + 1):
        angle = np.pi * k / steps
        point = middle + 0.5 * (start - place) * np.cos(angle)
        point[2] = start[2] + half * np.sin(angle)
        cloth.move_pin(point)
        simulation.step()
    cloth.unpin()
    scene.settle(1.0)


def test_the_press_touches_the_fold_and_lowers_its_crease(cache):
    with make_scene("short-sleeve-top", seed=0, cache=cache) as scene:
        cloth, simulation, model = scene.cloth, scene.simulation, scene.simulation.model
        vertices = cloth.vertices()
        # the garment's far hem corner folded 20 cm towards Baxter, over the body
        far = int(np.argmax(vertices[:, 0] + 0.2 * vertices[:, 1]))
        pick = vertices[far].copy()
        place = pick + np.array([-0.2, 0.0, 0.0])
        _fold_by_hand(scene, far, place)
        node = cloth.vertices()[far]
        # the closed gripper stands where a fold's release leaves it, 3.5 cm over the node
        arm = choose_arm(pick, place)
        planner = scene.planners[arm]
        release = np.array([node[0], node[1], scene.table_top_z + 0.035])
        release_q = planner.solve_ik(release, q0=scene.arm_q(arm))
        names = list(simulation.joint_names)
        q = simulation.joint_positions()
        for name, value in zip(arm_joint_names(arm), release_q, strict=True):
            q[names.index(name)] = value
        simulation.set_joint_positions(q)
        simulation.set_gripper(arm, 0.0)
        scene.settle(0.3)
        # the crease's top: the flap's highest vertex between the fold line and the place
        vertices = cloth.vertices()
        top = crease_top(vertices, pick, release, place)
        fold = 0.5 * (pick + release)
        assert top[2] - scene.table_top_z > 0.02  # the crease stands as an arch
        assert np.linalg.norm(top[:2] - place[:2]) < np.linalg.norm(fold[:2] - place[:2])
        press = plan_press(
            planner, release_q, release, top, scene.table_top_z + 0.006, scene.table_top_z
        )
        np.testing.assert_allclose(press.point[:2], top[:2])
        before = crease_height(scene, press.point)
        reading = press_flap(scene, arm, press, FoldConfig(press_crease=True).step_options())
        assert reading.contacts > 0
        np.testing.assert_allclose(reading.crease_before_m, before)
        assert reading.crease_after_m < before - 0.005
        # the pad touches nothing once the press is over, and the arm ends over the point
        pad = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, pad_geom_name(arm))
        assert model.geom_conaffinity[pad] == 0 and model.geom_contype[pad] == 0
        simulation.step(50)
        assert not np.any(simulation.data.contact.geom == pad)
        # the way back ends where the step's retreat starts
        np.testing.assert_allclose(press.back.positions[-1], release_q)
        np.testing.assert_allclose(press.down.positions[0], release_q)


def test_pads_are_refused_where_the_model_has_none(cache):
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    with pytest.raises(ValueError, match="no press pad"), pads_touching(model, "left"):
        pass


def test_the_press_needs_the_robot_only_transits_and_a_hold_of_no_negative_length():
    assert FoldConfig(press_crease=True).step_options().press_crease
    assert not FoldConfig().step_options().press_crease
    with pytest.raises(ConfigError, match="robot_only_transits"):
        FoldConfig(press_crease=True, robot_only_transits=False)
    with pytest.raises(ConfigError, match="press_crease"):
        FoldConfig(press_crease=1)
    with pytest.raises(ConfigError, match="press_hold_s"):
        FoldConfig(press_crease=True, press_hold_s=-1.0)


def test_the_crease_top_is_the_flaps_highest_vertex_short_of_the_node():
    pick, release, place = np.array([0.4, 0, 0.03]), np.array([0.0, 0, 0.03]), np.zeros(3)
    vertices = np.array(
        [
            [0.01, 0.0, 0.05],  # nearer the place than the node's clearance
            [0.05, 0.0, 0.03],
            [0.12, 0.01, 0.04],  # the top
            [0.25, 0.0, 0.09],  # beyond the fold line, on the body
            [0.10, 0.06, 0.08],  # beside the flap
        ]
    )
    np.testing.assert_allclose(crease_top(vertices, pick, release, place), vertices[2])
    # no vertex on the flap: its middle
    np.testing.assert_allclose(crease_top(vertices[3:], pick, release, place), [0.1, 0, 0])
    with pytest.raises(ValueError, match="no flap"):
        crease_top(vertices, np.array([0.02, 0, 0]), np.array([0.0, 0, 0]), place)
