"""Garments as MuJoCo cloth: meshing, spawning, settling, grasping, masks, bad input."""

import cv2
import mujoco
import numpy as np
import pytest

from robots.baxter import load_baxter
from robots.checks import StateError
from robots.cloth import (
    Cloth,
    ClothSolver,
    Fabric,
    add_garment,
    crumple,
    drag,
    render_objects,
    settle,
)
from robots.cloth_mesh import OutlineError, triangulate_outline
from robots.geometry import signed_area
from robots.kinematics import solve_ik
from robots.mujoco_baxter import grasp_site_name
from robots.rendering import CameraRenderer
from robots.scene import OVERHEAD_CAMERA, Workcell, workcell_spec
from robots.simulation import Simulation, SimulationError, step_checked

TABLE_Z = Workcell().table.top_z
#: A U-shaped outline (a concave "trousers" silhouette), metres: 0.3 x 0.3 with a 0.1 x 0.18 notch.
U_SHAPE = np.array(
    [
        [-0.15, -0.15],
        [0.15, -0.15],
        [0.15, 0.15],
        [0.05, 0.15],
        [0.05, -0.03],
        [-0.05, -0.03],
        [-0.05, 0.15],
        [-0.15, 0.15],
    ]
)
U_KEYPOINTS = {"leg_left": (-0.15, 0.15), "leg_right": (0.15, 0.15), "waist_mid": (0.0, -0.15)}
# a T-shirt outline (the silhouette of a short sleeve top), metres
T_SHIRT = np.array(
    [
        [-0.08, -0.3],
        [0.08, -0.3],
        [0.25, -0.25],
        [0.4, -0.08],
        [0.27, 0.02],
        [0.25, -0.03],
        [0.26, 0.3],
        [-0.26, 0.3],
        [-0.25, -0.03],
        [-0.27, 0.02],
        [-0.4, -0.08],
        [-0.25, -0.25],
    ]
)


def _scene(cache, outline, **kwargs):
    spec = workcell_spec(cache=cache)
    garment = add_garment(spec, outline, **kwargs)
    return spec.compile(), garment


# --- meshing -------------------------------------------------------------------------------


def test_mesh_follows_a_concave_outline():
    mesh, keep = triangulate_outline(U_SHAPE, 0.04, keep_points=list(U_KEYPOINTS.values()))
    area = 0.3 * 0.3 - 0.1 * 0.18
    # the mesh covers the polygon exactly: no triangle bridges the notch, none is missing
    assert mesh.triangle_areas.sum() == pytest.approx(area, rel=1e-6)
    assert np.all(mesh.triangle_areas > 0)  # counter-clockwise
    centroids = mesh.vertices[mesh.triangles].mean(axis=1)
    in_notch = (np.abs(centroids[:, 0]) < 0.05) & (centroids[:, 1] > -0.03)
    assert not np.any(in_notch)
    np.testing.assert_allclose(mesh.vertices[keep], list(U_KEYPOINTS.values()), atol=1e-9)
    # every outline corner is a mesh vertex, and boundary points are about 4 cm apart
    for corner in U_SHAPE:
        assert np.min(np.linalg.norm(mesh.vertices - corner, axis=1)) < 1e-9
    ring = mesh.vertices[mesh.boundary]
    steps = np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1)
    assert steps.max() <= 0.04 + 1e-9
    assert signed_area(ring) == pytest.approx(area, rel=1e-6)
    edges = np.linalg.norm(
        mesh.vertices[mesh.triangles] - mesh.vertices[np.roll(mesh.triangles, 1, axis=1)], axis=2
    )
    assert 0.02 < np.median(edges) < 0.05


def test_mesh_lumps_the_area_at_the_vertices():
    mesh, _ = triangulate_outline(T_SHIRT, 0.05)
    assert mesh.vertex_areas().sum() == pytest.approx(mesh.triangle_areas.sum(), rel=1e-9)
    # corners turning less than CORNER_ANGLE_DEG may be cut by a chord: a small area change
    assert mesh.triangle_areas.sum() == pytest.approx(abs(signed_area(T_SHIRT)), rel=5e-3)
    # clockwise input gives the same, counter-clockwise mesh
    flipped, _ = triangulate_outline(T_SHIRT[::-1], 0.05)
    assert np.all(flipped.triangle_areas > 0)
    assert flipped.triangle_areas.sum() == pytest.approx(mesh.triangle_areas.sum(), rel=1e-9)


@pytest.mark.parametrize(
    ("outline", "message"),
    [
        ([[0.0, 0.0], [0.1, 0.0]], "at least 3"),
        ([[0.0, 0.0], [0.2, 0.2], [0.2, 0.0], [0.0, 0.2]], "not a simple polygon"),
        ([[0.0, 0.0], [0.1, 0.0], [np.nan, 0.1]], "non-finite"),
        ([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]], "no area"),
        ([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]], "shape"),
    ],
)
def test_bad_outlines_are_rejected(outline, message):
    with pytest.raises(OutlineError, match=message):
        triangulate_outline(outline, 0.02)


def test_edge_length_must_fit_the_outline():
    with pytest.raises(OutlineError, match="too coarse"):
        triangulate_outline(U_SHAPE, 0.2)
    with pytest.raises(OutlineError, match="positive"):
        triangulate_outline(U_SHAPE, 0.0)


# --- spawning ------------------------------------------------------------------------------


def test_garment_is_placed_on_the_table_in_the_given_pose(cache):
    model, garment = _scene(
        cache, U_SHAPE, keypoints_m=U_KEYPOINTS, position=(1.0, 0.2), yaw=np.pi / 2
    )
    cloth = Cloth(model, mujoco.MjData(model), garment)
    # yaw 90 deg: outline +x -> world +y, outline +y -> world -x
    keypoints = cloth.keypoints()
    np.testing.assert_allclose(keypoints["waist_mid"][:2], [1.15, 0.2], atol=1e-9)
    np.testing.assert_allclose(keypoints["leg_right"][:2], [0.85, 0.35], atol=1e-9)
    vertices = cloth.vertices()
    assert np.all(vertices[:, 2] > TABLE_Z)
    assert np.all(vertices[:, 2] < TABLE_Z + 0.01)
    total_mass = model.body_mass[cloth.body_ids].sum()
    area = 0.3 * 0.3 - 0.1 * 0.18
    assert total_mass == pytest.approx(area * Fabric().mass_per_area, rel=1e-6)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_DISCRETE


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"position": (1.4, 0.0)}, "not on the table"),
        ({"position": (0.7, -0.6)}, "overlaps the basket"),
        ({"height": TABLE_Z}, "inside the table"),
        ({"grasp_bodies": {"left": "no_such_body"}}, "not in the spec"),
    ],
)
def test_bad_placements_are_rejected(cache, kwargs, message):
    spec = workcell_spec(cache=cache)
    with pytest.raises(ValueError, match=message):
        add_garment(spec, U_SHAPE, **kwargs)


def test_bad_fabrics_and_duplicate_names_are_rejected(cache):
    with pytest.raises(ValueError, match="poisson"):
        Fabric(poisson=0.5)
    with pytest.raises(ValueError, match="mass_per_area"):
        Fabric(mass_per_area=0.0)
    spec = workcell_spec(cache=cache)
    add_garment(spec, U_SHAPE, position=(1.0, 0.3))
    with pytest.raises(ValueError, match="already has a garment"):
        add_garment(spec, U_SHAPE, position=(1.0, -0.2))
    with pytest.raises(OutlineError, match="simple polygon"):
        add_garment(spec, [[0, 0], [0.2, 0.2], [0.2, 0], [0, 0.2]], name="bowtie")


# --- physics -------------------------------------------------------------------------------


def test_dropped_garment_settles_flat_without_nan(cache, full):
    fabric = Fabric(edge_length=0.05)
    model, garment = _scene(cache, U_SHAPE, position=(1.0, 0.2), height=TABLE_Z + 0.15,
                            fabric=fabric)  # fmt: skip
    sim = Simulation(model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    cloth = Cloth(model, sim.data, garment)
    elapsed = settle(sim, 2.0, cloth=cloth, rest_speed=0.02)
    cloth.check_finite()
    vertices = cloth.vertices()
    assert elapsed > 0.3  # it had to fall 15 cm first
    assert np.max(np.linalg.norm(cloth.velocities(), axis=1)) < 0.05
    # flat on the table within 1 cm, drifted less than 2 cm sideways
    assert np.all(np.abs(vertices[:, 2] - (TABLE_Z + fabric.radius)) < 0.01)
    assert np.max(np.abs(vertices[:, :2] - garment.rest_vertices[:, :2])) < 0.02
    # the cloth's contacts are reported by the flex's name (or the touching vertex's body)
    touching = [c for c in sim.contacts() if "table_top" in (c.geom1, c.geom2)]
    assert len(touching) >= garment.vertex_count
    cloth_names = {garment.name, *garment.vertex_bodies}
    assert all({c.geom1, c.geom2} == {"table_top", garment.name} for c in touching)
    assert all({c.body1, c.body2} - {"table"} <= cloth_names for c in touching)
    assert sum(c.normal_force for c in touching) == pytest.approx(
        model.body_mass[cloth.body_ids].sum() * 9.81, rel=0.2
    )


def test_drag_and_crumple_displace_the_garment_reproducibly(cache):
    model, garment = _scene(cache, U_SHAPE, position=(1.0, 0.2), grasp_bodies={})
    results = []
    for _ in range(2):
        data = mujoco.MjData(model)
        cloth = Cloth(model, data, garment)
        moved = drag((model, data), cloth, rng=3, distance=(0.1, 0.15), settle_s=0.5)
        results.append(cloth.vertices())
    np.testing.assert_allclose(results[0], results[1], atol=1e-9)
    shift = np.linalg.norm(moved.end[:2] - moved.start[:2])
    assert 0.07 < shift < 0.17  # the pulled vertex lags and springs back a little
    # on the table again: only the 5 cm lift or a fold (about one 5 cm edge high) rises above
    assert np.all(results[0][:, 2] < TABLE_Z + 0.1)
    assert np.max(np.linalg.norm(cloth.velocities(), axis=1)) < 0.2
    drops = crumple((model, data), cloth, rng=5, drops=1, margin=0.25, settle_s=1.0)
    assert len(drops) == 1
    cloth.check_finite()
    heights = cloth.vertices()[:, 2] - TABLE_Z
    # crumpled: no longer one flat layer, yet resting on the table
    assert heights.max() > 0.015
    assert heights.min() > -0.002
    with pytest.raises(ValueError, match="margin"):
        crumple((model, data), cloth, rng=0, margin=0.6)


SLEEP = int(mujoco.mjtEnableBit.mjENBL_SLEEP)


def test_solver_settings_reach_the_model_and_bad_ones_are_rejected(cache):
    model, _ = _scene(cache, U_SHAPE, position=(1.0, 0.2), grasp_bodies={})
    assert model.opt.tolerance == ClothSolver().tolerance
    assert not model.opt.enableflags & SLEEP
    assert model.opt.solver == mujoco.mjtSolver.mjSOL_CG  # piles' and carts' default
    fast = ClothSolver(tolerance=1e-6, sleep=True, timestep=0.004, method="newton")
    loose, garment = _scene(cache, U_SHAPE, position=(1.0, 0.2), grasp_bodies={}, solver=fast)
    assert loose.opt.tolerance == 1e-6
    assert loose.opt.enableflags & SLEEP
    assert loose.opt.timestep == 0.004
    assert loose.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    # the cloth's constraints' time constant follows the time step
    drag_id = mujoco.mj_name2id(loose, mujoco.mjtObj.mjOBJ_EQUALITY, garment.drag_equality)
    assert loose.eq_solref[drag_id, 0] == pytest.approx(0.008)
    bad_settings = (
        ({"tolerance": 0.0}, "tolerance"),
        ({"iterations": 0}, "iterations"),
        ({"sleep_tolerance": -1.0}, "sleep_tolerance"),
        ({"timestep": 0.0}, "timestep"),
        ({"method": "pgs"}, "method"),
    )
    for bad, message in bad_settings:
        with pytest.raises(ValueError, match=message):
            ClothSolver(**bad)
    with pytest.raises(TypeError, match="method"):
        ClothSolver(method=3)


def test_resting_cloth_sleeps_and_a_pin_wakes_it(cache):
    model, garment = _scene(
        cache, U_SHAPE, position=(1.0, 0.2), grasp_bodies={}, solver=ClothSolver(sleep=True)
    )
    data = mujoco.MjData(model)
    cloth = Cloth(model, data, garment)
    settle((model, data), 1.5)
    trees = model.body_treeid[cloth.body_ids]
    assert np.all(data.tree_asleep[trees] >= 0)  # at rest: asleep, no longer simulated
    start = cloth.vertices()[0]
    target = start + np.array([0.05, 0.0, 0.05])
    cloth.pin_vertex(0, start)
    for k in range(1, 201):
        cloth.move_pin(start + (target - start) * k / 200)
        step_checked(model, data)
    step_checked(model, data, 100)
    # the world-anchored pin does not wake the island by itself: the vertex would stay put
    assert np.all(data.tree_asleep[trees] < 0)
    assert np.linalg.norm(cloth.vertices()[0] - target) < 0.01


def test_cloth_meets_a_table_plane_once_per_vertex_and_rests_as_on_the_top(cache):
    heights, touching = {}, {}
    for plane in (False, True):
        model, garment = _scene(
            cache, U_SHAPE, position=(1.0, 0.2), height=TABLE_Z + 0.03, grasp_bodies={},
            robot_contact=False, table_plane=plane,
        )  # fmt: skip
        data = mujoco.MjData(model)
        cloth = Cloth(model, data, garment)
        settle((model, data), 1.5, cloth=cloth, rest_speed=0.005)
        heights[plane] = cloth.vertices()[:, 2]
        touching[plane] = [
            mujoco.mj_id2name(
                model, mujoco.mjtObj.mjOBJ_GEOM, c.geom[0] if c.geom[0] >= 0 else c.geom[1]
            )
            for c in data.contact[: data.ncon]
            if c.flex[0] < 0 or c.flex[1] < 0
        ]
    # the box meets each triangle at its corners, the plane each vertex once
    assert set(touching[False]) == {"table_top"}
    assert len(touching[False]) > 2 * garment.vertex_count
    assert touching[True] == [f"{garment.name}_table_plane"] * garment.vertex_count
    # at the same height, one cloth radius above the top
    np.testing.assert_allclose(heights[True], heights[False], atol=5e-4)
    np.testing.assert_allclose(heights[True], TABLE_Z + garment.fabric.radius, atol=1e-3)


def _self_contacts(data) -> int:
    return sum(1 for c in data.contact[: data.ncon] if c.flex[0] >= 0 and c.flex[1] >= 0)


def test_cloth_can_ignore_the_robot_but_not_itself(cache, full):
    left = load_baxter("left")
    pressed = solve_ik(left, np.array([0.75, 0.3, TABLE_Z + 0.012]), mode="top_down", rng=0)
    results = {}
    for robot_contact in (True, False):
        model, garment = _scene(cache, U_SHAPE, position=(0.75, 0.3), robot_contact=robot_contact)
        sim = Simulation(model, full.full_joint_names)
        cloth_bodies = {garment.name, *garment.vertex_bodies}
        # fingertips pressed 3 mm into the flat cloth
        sim.set_joint_positions(left.to_full_q(pressed.q))
        sim.step(2)
        gripper_on_cloth = any(
            {c.body1, c.body2} & cloth_bodies
            and (c.body1.startswith("l_gripper") or c.body2.startswith("l_gripper"))
            for c in sim.contacts()
        )
        sim.set_joint_positions(full.neutral())
        crumple(sim, Cloth(model, sim.data, garment), rng=5, margin=0.25, settle_s=0.3)
        results[robot_contact] = (gripper_on_cloth, _self_contacts(sim.data))
    assert results[True][0] and not results[False][0]
    assert results[True][1] > 0 and results[False][1] > 0


def test_divergence_of_the_cloth_is_raised(cache):
    model, garment = _scene(cache, U_SHAPE, position=(1.0, 0.2), grasp_bodies={})
    data = mujoco.MjData(model)
    cloth = Cloth(model, data, garment)
    data.qvel[model.body_dofadr[cloth.body_ids[0]]] = np.nan
    with pytest.raises(SimulationError):
        settle((model, data), 0.1)


def _lift_trajectory(start: np.ndarray, end: np.ndarray, duration: float):
    times = np.linspace(0.0, duration, 51)
    profile = (1 - np.cos(np.pi * times / duration)) / 2
    return times, start + profile[:, None] * (end - start)


def test_grasped_vertices_follow_the_gripper_and_are_released(cache, full):
    left = load_baxter("left")
    model, garment = _scene(cache, U_SHAPE, position=(0.75, 0.3))
    sim = Simulation(model, full.full_joint_names)
    cloth = Cloth(model, sim.data, garment)
    target = garment.rest_vertices[np.argmin(np.linalg.norm(
        garment.rest_vertices[:, :2] - [0.75, 0.3], axis=1))]  # fmt: skip
    above = solve_ik(left, target + [0.0, 0.0, 0.022], mode="top_down", rng=0)
    lifted = solve_ik(left, target + [0.0, 0.0, 0.2], mode="top_down", q0=above.q, rng=0)
    q = left.to_full_q(above.q)
    sim.set_joint_positions(q)
    sim.set_gripper("left", 0.0)
    sim.hold(0.2)
    site = grasp_site_name("left")
    held = cloth.grasp("left", sim.site_pose(site), radius=0.03)
    assert held and len(held) <= len(garment.grasp_equalities["left"])
    assert cloth.grasped("left") == held
    offsets = cloth.vertices()[held] - sim.site_pose(site)[:3, 3]
    names = [f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
    columns = [full.full_joint_names.index(n) for n in names]
    end = left.to_full_q(lifted.q)[columns]
    times, positions = _lift_trajectory(q[columns], end, 1.5)
    tracking = sim.track(times, positions, names)
    # the discrete integrator the cloth needs tracks as tightly as Baxter's own tests demand
    assert tracking.max_error < 0.01
    sim.hold(0.3)
    cloth.check_finite()
    # the held vertices keep their offset from the grasp point within 3 mm after an 18 cm lift
    drift = cloth.vertices()[held] - sim.site_pose(site)[:3, 3] - offsets
    assert np.max(np.linalg.norm(drift, axis=1)) < 0.003
    lifted_z = cloth.vertices()[held][:, 2]
    assert np.min(lifted_z) > TABLE_Z + 0.15
    with pytest.raises(StateError, match="already holds"):
        cloth.grasp("left", sim.site_pose(site))
    assert cloth.release("left") == held
    sim.set_gripper("left", 1.0)
    sim.hold(1.0)
    assert cloth.grasped("left") == []
    # released, the cloth falls: the held vertex ends on top of the heap it makes (the 30 cm
    # garment lifted by its middle piles up about 10 cm), far below where it was let go
    assert np.all(cloth.vertices()[held][:, 2] < lifted_z - 0.06)
    assert np.all(cloth.vertices()[:, 2] < TABLE_Z + 0.13)


def test_grasp_far_from_the_cloth_holds_nothing(cache):
    model, garment = _scene(cache, U_SHAPE, position=(1.0, 0.2))
    cloth = Cloth(model, mujoco.MjData(model), garment)
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.2, TABLE_Z + 0.3]
    assert cloth.grasp("right", pose) == []
    with pytest.raises(ValueError, match="no grasp constraints"):
        cloth.grasp("middle", pose)
    with pytest.raises(ValueError, match="radius"):
        cloth.grasp("right", pose, radius=-1.0)


def test_a_grasp_holds_the_nearest_vertices_it_is_told_to(cache):
    model, garment = _scene(cache, U_SHAPE, position=(1.0, 0.2))
    cloth = Cloth(model, mujoco.MjData(model), garment)
    vertices = cloth.vertices()
    pose = np.eye(4)
    pose[:3, 3] = vertices[len(vertices) // 2] + [0.004, 0.0, 0.02]
    distance = np.linalg.norm(vertices - pose[:3, 3], axis=1)
    order = np.argsort(distance, kind="stable")
    # a radius of two mesh edges reaches more vertices than the arm has slots
    slots = len(garment.grasp_equalities["right"])
    assert np.sum(distance <= 0.1) > slots
    assert cloth.grasp("right", pose, radius=0.1) == order[:slots].tolist()
    cloth.release("right")
    assert cloth.grasp("right", pose, radius=0.1, most=1) == [int(order[0])]
    assert cloth.grasped("right") == [int(order[0])]
    cloth.release("right")
    for bad in (0, slots + 1, 1.0, True):
        with pytest.raises(ValueError, match="most must be an integer"):
            cloth.grasp("right", pose, radius=0.1, most=bad)
    assert cloth.grasped("right") == []


# --- masks ---------------------------------------------------------------------------------


def test_rendered_mask_matches_the_projected_outline(cache, full):
    workcell = Workcell()
    model, garment = _scene(cache, T_SHIRT, position=(0.95, 0.0), yaw=np.pi / 2)
    sim = Simulation(model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    cloth = Cloth(model, sim.data, garment)
    camera = workcell.overhead()
    with CameraRenderer(model, camera.height, camera.width) as renderer:
        rendered = cloth.mask_from_segmentation(render_objects(renderer, sim.data, OVERHEAD_CAMERA))
    # the outline, placed as add_garment places it, projected through the pinhole model
    rotation = np.array([[0.0, -1.0], [1.0, 0.0]])
    world = np.column_stack([T_SHIRT @ rotation.T + [0.95, 0.0], np.full(len(T_SHIRT), TABLE_Z)])
    pixels = camera.world_to_pixel(world)[:, :2]
    expected = np.zeros((camera.height, camera.width), np.uint8)
    cv2.fillPoly(expected, [np.round(pixels * 16).astype(np.int32)], 1, shift=4)
    expected = expected.astype(bool)

    def iou(a, b):
        return np.count_nonzero(a & b) / np.count_nonzero(a | b)

    # the outline is ~37000 pixels with ~1000 on its boundary, where the cloth's 3 mm radius
    # (1 pixel) widens the render: IoU 0.93 allows that and a pixel of rasterisation each way
    assert np.count_nonzero(expected) > 30000
    assert iou(rendered, expected) > 0.93
    assert iou(cloth.mask_from_vertices(camera), expected) > 0.97
    with pytest.raises(ValueError, match="shape"):
        cloth.mask_from_segmentation(np.zeros((4, 4)))


def test_a_renderer_without_multisampling_draws_the_same_picture(cache, full):
    model, _ = _scene(cache, T_SHIRT, position=(0.95, 0.0), yaw=np.pi / 2)
    sim = Simulation(model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    camera = Workcell().overhead()
    samples = model.vis.quality.offsamples
    with CameraRenderer(model, camera.height, camera.width) as smooth:
        reference = smooth.rgb(sim.data, OVERHEAD_CAMERA).astype(int)
    with CameraRenderer(model, camera.height, camera.width, samples=0) as jagged:
        image = jagged.rgb(sim.data, OVERHEAD_CAMERA).astype(int)
    assert model.vis.quality.offsamples == samples  # lent to the context only
    # only edge pixels differ (anti-aliasing), by a few grey levels on average
    differs = np.any(image != reference, axis=2)
    assert 0 < np.count_nonzero(differs) < 0.1 * differs.size
    assert np.abs(image - reference).mean() < 3.0
    with pytest.raises(ValueError, match="samples"):
        CameraRenderer(model, camera.height, camera.width, samples=-1)
