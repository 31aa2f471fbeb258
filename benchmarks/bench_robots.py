"""Speed of the robots layer: FK, IK, collision checks, MuJoCo stepping and rendering.

Each figure comes with a ratio against a peer measured in the same run: Pinocchio FK of the
whole robot (vs one arm), the CLIK loop of Pinocchio's inverse-kinematics example (vs our
solver), the whole robot's collision pairs (vs one arm's), stepping Baxter alone (vs the
workcell), RGB rendering (vs depth).
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np
import pinocchio as pin

from robots.baxter import load_baxter
from robots.kinematics import IKError, solve_ik
from robots.mujoco_baxter import baxter_spec
from robots.rendering import CameraRenderer
from robots.scene import OVERHEAD_CAMERA, Workcell, workcell_obstacles, workcell_spec
from robots.simulation import Simulation


def _rate(function, n: int) -> float:
    start = time.perf_counter()
    for i in range(n):
        function(i)
    return n / (time.perf_counter() - start)


def _pinocchio_example_clik(robot, target: np.ndarray, q0: np.ndarray) -> bool:
    """The CLIK loop of Pinocchio's inverse-kinematics example: success = within limits."""
    model, data = robot.model, robot.model.createData()
    frame = robot.grasp_frame(robot.arm)
    desired = pin.SE3(target[:3, :3], target[:3, 3])
    q = q0.copy()
    for _ in range(1000):
        pin.forwardKinematics(model, data, q)
        current = pin.updateFramePlacement(model, data, frame)
        error_pose = current.actInv(desired)
        error = pin.log(error_pose).vector
        if np.linalg.norm(error) < 1e-4:
            # the example ignores joint limits: count only solutions a robot could use
            return robot.within_limits(q)
        jacobian = pin.computeFrameJacobian(model, data, q, frame)
        jacobian = -pin.Jlog6(error_pose.inverse()) @ jacobian
        v = -jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-12 * np.eye(6), error)
        q = pin.integrate(model, q, v * 0.1)
    return False


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args(argv)
    scale = 1 if args.quick else 5
    rng = np.random.default_rng(0)
    full, left = load_baxter(), load_baxter("left")
    scene_left = left.add_obstacles(workcell_obstacles(Workcell()))
    scene_full = full.add_obstacles(workcell_obstacles(Workcell()))

    q_left = [left.random_configuration(rng) for _ in range(200)]
    q_full = [left.to_full_q(q) for q in q_left]
    data_left, data_full = left.model.createData(), full.model.createData()
    fk_arm = _rate(lambda i: left.forward_kinematics(q_left[i % 200], data=data_left), 2000 * scale)
    fk_full = _rate(
        lambda i: full.forward_kinematics(q_full[i % 200], arm="left", data=data_full), 2000 * scale
    )
    print(
        f"FK: {fk_arm:,.0f}/s one arm, {fk_full:,.0f}/s whole robot (ratio {fk_arm / fk_full:.2f})"
    )

    targets = [left.forward_kinematics(q) for q in q_left[: 40 * scale]]
    solved = 0

    def ours(i):
        nonlocal solved
        try:
            solve_ik(left, targets[i], rng=i)
            solved += 1
        except IKError:
            pass

    ik_ours = _rate(ours, len(targets))
    peer_solved = 0

    def peer(i):
        nonlocal peer_solved
        peer_solved += _pinocchio_example_clik(left, targets[i], left.neutral())

    ik_peer = _rate(peer, len(targets))
    n = len(targets)
    print(
        f"IK: {ik_ours:,.1f} solves/s, success {solved / n:.1%}; Pinocchio-example CLIK "
        f"{ik_peer:,.1f}/s, success {peer_solved / n:.1%} (speed ratio {ik_ours / ik_peer:.2f})"
    )

    buffers_arm, buffers_full = scene_left.create_data(), scene_full.create_data()
    col_arm = _rate(lambda i: scene_left.in_collision(q_left[i % 200], buffers_arm), 1000 * scale)
    col_full = _rate(lambda i: scene_full.in_collision(q_full[i % 200], buffers_full), 1000 * scale)
    pairs_arm = len(scene_left.collision_model.collisionPairs)
    pairs_full = len(scene_full.collision_model.collisionPairs)
    print(
        f"collision checks (workcell): {col_arm:,.0f}/s one arm ({pairs_arm} pairs), "
        f"{col_full:,.0f}/s whole robot ({pairs_full} pairs) (ratio {col_arm / col_full:.2f})"
    )

    with tempfile.TemporaryDirectory() as cache:
        start = time.perf_counter()
        workcell_model = workcell_spec(cache=cache).compile()
        cold = time.perf_counter() - start
        start = time.perf_counter()
        robot_model = baxter_spec(cache=cache).compile()
        warm = time.perf_counter() - start
    print(f"MuJoCo build: {cold:.2f} s with mesh conversion, {warm:.2f} s from the cache")
    rates = {}
    for name, model in (("Baxter alone", robot_model), ("workcell", workcell_model)):
        sim = Simulation(model, full.full_joint_names)
        sim.set_joint_positions(full.neutral())
        rates[name] = _rate(lambda i, sim=sim: sim.step(), 2000 * scale)
    print(
        f"MuJoCo: {rates['workcell']:,.0f} steps/s workcell, {rates['Baxter alone']:,.0f} "
        f"steps/s Baxter alone (ratio {rates['workcell'] / rates['Baxter alone']:.2f}); "
        f"real-time factor {rates['workcell'] * workcell_model.opt.timestep:.1f}"
    )

    sim = Simulation(workcell_model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    with CameraRenderer(workcell_model, 480, 640) as renderer:
        renderer.rgb(sim.data, OVERHEAD_CAMERA)
        rgb = _rate(lambda i: renderer.rgb(sim.data, OVERHEAD_CAMERA), 5 * scale)
        depth = _rate(lambda i: renderer.depth(sim.data, OVERHEAD_CAMERA), 5 * scale)
        segmentation = _rate(lambda i: renderer.segmentation(sim.data, OVERHEAD_CAMERA), 5 * scale)
    print(
        f"render 480x640 (CPU, EGL): RGB {rgb:.1f} fps, depth {depth:.1f} fps, segmentation "
        f"{segmentation:.1f} fps (RGB / depth {rgb / depth:.2f})"
    )


if __name__ == "__main__":
    main()
