"""The floor reach of bin picking: the URDF's finger boxes reach below the fingertip pads and
stop a top-down descent 2 mm (the planner's clearance) short of where the pads would be; boxes
trimmed to the fingers' meshes let the pads go down to the clearance, under a garment lying
flat on the cart's floor."""

import numpy as np
import pinocchio as pin
import pytest

from robots.checks import ArgumentValueError

PADS = ("r_gripper_l_finger_tip_0", "r_gripper_r_finger_tip_0")
BOXES = ("r_gripper_l_finger_0", "r_gripper_r_finger_0")


def _lowest_z(robot, q, names):
    """Lowest world z of the named box or cylinder geometries at ``q``, m."""
    data, geometry_data = robot.model.createData(), pin.GeometryData(robot.collision_model)
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, robot.collision_model, geometry_data)
    lowest = np.inf
    for name in names:
        index = robot.collision_model.getGeometryId(name)
        shape = robot.collision_model.geometryObjects[index].geometry
        pose = geometry_data.oMg[index]
        if hasattr(shape, "halfSide"):
            corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
            points = corners * np.asarray(shape.halfSide)
        else:  # a cylinder along its z: the rims of its two ends
            angles = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
            rim = np.stack([np.cos(angles), np.sin(angles)], axis=1) * shape.radius
            points = np.concatenate(
                [
                    np.column_stack([rim, np.full(64, z)])
                    for z in (-shape.halfLength, shape.halfLength)
                ]
            )
        lowest = min(lowest, float((points @ pose.rotation.T + pose.translation)[:, 2].min()))
    return lowest


def test_trimmed_finger_boxes_end_above_the_pads_the_urdf_ones_below():
    from robots.baxter import load_baxter
    from robots.kinematics import solve_ik

    urdf = load_baxter("right", finger_boxes="urdf")
    mesh = load_baxter("right")
    # pointing down over the cart (one kinematics: the models differ in two boxes only)
    q = solve_ik(urdf, np.array([0.6, -0.4, -0.3]), mode="top_down", rng=0).q
    pads = _lowest_z(urdf, q, PADS)
    assert _lowest_z(mesh, q, PADS) == pytest.approx(pads, abs=1e-9)  # the pads untouched
    # the URDF's finger boxes reach 1.65 mm below the pads, the trimmed ones end 4.2 mm above
    assert _lowest_z(urdf, q, BOXES) == pytest.approx(pads - 0.00165, abs=2e-4)
    assert _lowest_z(mesh, q, BOXES) == pytest.approx(pads + 0.0042, abs=2e-4)


def test_finger_boxes_must_be_a_known_model():
    from robots.baxter import load_baxter

    with pytest.raises(ArgumentValueError, match="finger_boxes"):
        load_baxter("right", finger_boxes="mesh2")


#: Grasp frame over the floor at the first close of every failed pick of held-out carts 127
#: and 144 (bin7's runs, ``closed_frame_m``): the episodes' arm closed 0.44-0.56 mm above the
#: 2.4 cm it was sent to, too little for a bob step (IK steps are 1 mm or more).
FAILED_CLOSE = 0.0245


def _floor_pick(middle_pick, lowest_grasp: float, seed: int):
    """One pick of a cart's single garment, lying flat on the floor, as the episode makes it:
    the pinch descent's fingertips at the garment's middle pixel (the grasp frame no lower
    than :data:`FAILED_CLOSE`), close, bob down to ``lowest_grasp``. Returns (items held, the
    garment's highest vertex over the floor, m)."""
    from graphcloth.pipeline.bin_bob import bob_down
    from graphcloth.pipeline.bin_config import BinPickConfig
    from graphcloth.pipeline.bin_scene import BinScene
    from robots.pile_grasp import BAXTER_GRIPPER

    config = BinPickConfig(
        items=1, image_size=(160, 120), video_size=(96, 72), seed=seed, rest_cap_s=0.0,
        motion="planner", lowest_grasp=lowest_grasp,
    )  # fmt: skip
    with BinScene(config) as scene:
        floor = scene.cart.floor_z
        _, approach, run, close, release = middle_pick(
            scene, lambda tip: max(tip + BAXTER_GRIPPER.pad_length / 2, floor + FAILED_CLOSE)
        )
        run(approach)
        held = close()
        if not held:
            held = bob_down(
                scene.planner, scene.arm_q, float(scene.grasp_site()[2, 3]),
                floor + lowest_grasp, config.bob_step, run=run, close=close, release=release,
            ).items  # fmt: skip
        return held, float(scene.pile.all_vertices()[:, 2].max()) - floor


@pytest.mark.parametrize("seed", [3])
def test_a_flat_garment_on_the_cart_floor_is_picked_only_with_the_lower_reach(middle_pick, seed):
    from graphcloth.pipeline.bin_config import BinPickConfig

    assert BinPickConfig().lowest_grasp == 0.021
    before, top = _floor_pick(middle_pick, 0.024, seed)
    assert top < 0.004  # the premise: one flat layer (mesh 3 mm up), nothing standing
    assert before == ()  # the old reach: no room to bob, the fingertips over the mesh
    after, _ = _floor_pick(middle_pick, 0.021, seed)
    assert after == (0,)


def test_the_urdf_finger_boxes_block_the_descent_to_the_new_lowest_grasp():
    from planners.motion import MotionPlanner, MotionPlanningError
    from robots.baxter import load_baxter
    from robots.cart import cart_workcell
    from robots.scene import workcell_obstacles

    workcell = cart_workcell()
    floor = workcell.cart.floor_z
    center = np.array([0.6, -0.4])  # the cart's middle
    for boxes, blocked in (("urdf", True), ("mesh", False)):
        robot = load_baxter("right", finger_boxes=boxes)
        planner = MotionPlanner(robot.add_obstacles(workcell_obstacles(workcell)))
        start = planner.solve_ik(np.array([*center, floor + 0.024]), rng=0)
        down = np.array([0.0, 0.0, -0.003])  # to the new lowest grasp, 2.1 cm
        if blocked:  # a finger box comes within the planner's 2 mm clearance of the floor
            with pytest.raises(MotionPlanningError):
                planner.cartesian_path(start, down, step=0.001)
        else:
            path = planner.cartesian_path(start, down, step=0.001)
            end = robot.forward_kinematics(path[-1])[:3, 3]
            assert end[2] - floor == pytest.approx(0.021, abs=2e-4)
