"""MuJoCo Baxter: agreement with Pinocchio, mesh cache, MJCF export, tracking, grippers."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from robots.baxter import load_baxter
from robots.kinematics import solve_ik
from robots.mesh_cache import CACHE_ENV, cache_dir
from robots.mujoco_baxter import baxter_spec, grasp_site_name, write_mjcf
from robots.scene import Workcell, workcell_spec
from robots.simulation import Simulation, SimulationError


@pytest.fixture(scope="module")
def workcell_model(cache):
    return workcell_spec(Workcell(), cache=cache).compile()


def test_gripper_frames_agree_with_pinocchio(cache, full):
    model = baxter_spec(cache=cache).compile()
    sim = Simulation(model, full.full_joint_names)
    rng = np.random.default_rng(11)
    for _ in range(100):
        q = full.random_configuration(rng)
        sim.set_joint_positions(q)
        for arm in ("left", "right"):
            expected = full.forward_kinematics(q, arm=arm)
            got = sim.site_pose(grasp_site_name(arm))
            assert np.linalg.norm(got[:3, 3] - expected[:3, 3]) < 1e-3
            angle = np.linalg.norm(pin.log3(got[:3, :3].T @ expected[:3, :3]))
            assert np.degrees(angle) < 0.1


def test_limits_and_masses_follow_the_urdf(cache):
    model = baxter_spec(cache=cache).compile()
    joint = model.joint("left_e1")
    np.testing.assert_allclose(model.jnt_range[joint.id], [-0.05, 2.618])
    assert model.body("left_upper_shoulder").mass[0] == pytest.approx(5.70044)
    actuator = model.actuator("left_w0")
    np.testing.assert_allclose(model.actuator_forcerange[actuator.id], [-15.0, 15.0])


def test_mesh_cache_location_and_reuse(cache, monkeypatch, tmp_path):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    assert cache_dir() == tmp_path / "meshes"
    assert cache_dir(cache) == cache / "meshes"
    files = sorted((cache / "meshes").glob("*.stl"))
    assert len(files) >= 10
    stamps = [f.stat().st_mtime_ns for f in files]
    baxter_spec(cache=cache)
    assert [f.stat().st_mtime_ns for f in sorted((cache / "meshes").glob("*.stl"))] == stamps


def test_mjcf_file_reloads(cache, tmp_path):
    spec = workcell_spec(cache=cache)
    path = tmp_path / "workcell.xml"
    write_mjcf(spec, path)
    reloaded = mujoco.MjModel.from_xml_path(str(path))
    compiled = spec.compile()
    assert (reloaded.nq, reloaded.nu, reloaded.ngeom) == (compiled.nq, compiled.nu, compiled.ngeom)


def test_smooth_trajectory_is_tracked_within_10_mrad(workcell_model, full):
    sim = Simulation(workcell_model, full.full_joint_names)
    start = full.neutral()
    sim.set_joint_positions(start)
    names = [f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
    columns = [full.full_joint_names.index(n) for n in names]
    times = np.linspace(0.0, 2.0, 101)
    # a smooth swing of every joint of the left arm, 0.3 rad peak, starting and ending at rest
    profile = 0.3 * (1 - np.cos(np.pi * times / 2.0)) / 2
    positions = start[columns] + profile[:, None] * np.array([1, -1, 1, 1, -1, 1, 1])
    result = sim.track(times, positions, names)
    assert result.actual.shape == (1000, 7)
    assert result.max_error < 0.01
    np.testing.assert_allclose(sim.joint_positions()[columns], positions[-1], atol=0.01)


def test_gripper_closes_and_opens_symmetrically(workcell_model, full):
    sim = Simulation(workcell_model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    sim.set_gripper("left", 0.0)
    sim.hold(0.5)
    assert sim.gripper_opening("left") < 0.05
    sim.set_gripper("left", 1.0)
    sim.hold(0.5)
    assert sim.gripper_opening("left") > 0.95
    q = sim.joint_positions()
    left = q[full.full_joint_names.index("l_gripper_l_finger_joint")]
    right = q[full.full_joint_names.index("l_gripper_r_finger_joint")]
    assert right == pytest.approx(-left, abs=1e-3)
    with pytest.raises(ValueError, match="opening"):
        sim.set_gripper("left", 1.5)


def test_gripper_pressed_on_table_reports_contact(workcell_model, full):
    sim = Simulation(workcell_model, full.full_joint_names)
    left = load_baxter("left")
    table_top = Workcell().table.top_z
    solution = solve_ik(left, np.array([0.7, 0.25, table_top - 0.005]), mode="top_down", rng=0)
    sim.set_joint_positions(left.to_full_q(solution.q))
    sim.step(2)
    touching = [c for c in sim.contacts() if "table_top" in (c.geom1, c.geom2)]
    assert touching
    assert any(c.normal_force > 0 for c in touching)
    assert {c.body1 for c in touching} | {c.body2 for c in touching} & {
        "l_gripper_l_finger_tip",
        "l_gripper_r_finger_tip",
    }


def test_divergence_is_raised(workcell_model, full):
    sim = Simulation(workcell_model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    sim.data.qvel[:] = np.nan
    with pytest.raises(SimulationError, match="non-finite"):
        sim.step()
    sim.set_joint_positions(full.neutral())
    sim.data.qvel[:] = 500.0
    with pytest.raises(SimulationError, match="exceeds"):
        sim.step()


def test_bad_simulation_inputs(workcell_model, full):
    sim = Simulation(workcell_model, full.full_joint_names)
    with pytest.raises(ValueError, match="shape"):
        sim.set_joint_positions(np.zeros(7))
    with pytest.raises(ValueError, match="strictly increasing"):
        sim.track([0.0, 0.0], np.zeros((2, 1)), ["left_s0"])
    with pytest.raises(ValueError, match="does not drive"):
        sim.track([0.0, 1.0], np.zeros((2, 1)), ["left_elbow"])
    with pytest.raises(ValueError, match="no joint named"):
        Simulation(workcell_model, ["left_elbow"])
