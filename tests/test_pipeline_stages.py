"""Pipeline stages that simulate no cloth motion: table region, segmentation and depth of a rendered
workcell, grasp targets, coverage, placement error, trajectory execution with gripper events,
the straight and arc carries of a pick and place, the top-layer grasp."""

import mujoco
import numpy as np
import pytest

from graphcloth.pipeline.grasping import MIN_GRASP_HEIGHT, choose_arm, grasp_targets
from graphcloth.pipeline.perception import (
    Observation,
    PerceptionError,
    segment_garment,
    surface_point,
    table_region,
)
from graphcloth.pipeline.results import EpisodeResult, StepResult
from graphcloth.pipeline.scene import SceneConfig
from graphcloth.pipeline.scoring import covered_area, placement_error
from graphcloth.pipeline.workcell import pipeline_spec, pipeline_workcell
from planners.motion import (
    Carry,
    MotionPlanner,
    arc_waypoints,
    execute_trajectory,
    gravity_fold_waypoints,
    pick_and_place,
)
from planners.task import Plan, Step, Target
from robots.baxter import PARKED_POSE, arm_joint_names, load_baxter
from robots.cloth import Cloth, Fabric, add_garment
from robots.mujoco_baxter import grasp_site_name
from robots.rendering import CameraRenderer
from robots.scene import OVERHEAD_CAMERA, workcell_obstacles
from robots.simulation import Simulation

GARMENT_XY = (0.68, 0.0)
#: A thin red slab standing in for a flat garment: centre (x, y), half sizes, metres.
SLAB_CENTRE = (0.70, 0.05)
SLAB_HALF = (0.08, 0.12)


@pytest.fixture(scope="module")
def workcell():
    return pipeline_workcell(GARMENT_XY)


@pytest.fixture(scope="module")
def world(workcell, cache):
    """Compiled workcell with a red slab on the table, both arms parked, and one overhead view."""
    spec = pipeline_spec(workcell, cache=cache)
    slab = spec.worldbody.add_body(name="slab")
    geom = slab.add_geom()
    geom.type = mujoco.mjtGeom.mjGEOM_BOX
    geom.size = [*SLAB_HALF, 0.002]
    geom.pos = [*SLAB_CENTRE, workcell.table.top_z + 0.002]
    geom.rgba = [0.8, 0.1, 0.1, 1.0]
    geom.contype = geom.conaffinity = 0
    model = spec.compile()
    robot = load_baxter()
    sim = Simulation(model, robot.full_joint_names)
    q = robot.reference_q.copy()
    names = list(robot.full_joint_names)
    for arm in ("left", "right"):
        for name, value in zip(arm_joint_names(arm), PARKED_POSE[arm], strict=True):
            q[names.index(name)] = value
    sim.set_joint_positions(q)
    camera = workcell.overhead()
    with CameraRenderer(model, camera.height, camera.width) as renderer:
        rgb = renderer.rgb(sim.data, OVERHEAD_CAMERA)
        depth = renderer.depth(sim.data, OVERHEAD_CAMERA)
    return sim, camera, rgb, depth


def test_table_region_sees_only_the_table(workcell):
    camera = workcell.overhead()
    rows, cols = table_region(camera, workcell.table, margin=0.03)
    corners_uv = [(cols.start, rows.start), (cols.stop - 1, rows.stop - 1)]
    height = camera.pose[2, 3] - workcell.table.top_z
    for u, v in corners_uv:
        x, y, _ = camera.pixel_to_world(u, v, height)
        assert workcell.table.x_range[0] + 0.03 - 0.005 <= x <= workcell.table.x_range[1]
        assert workcell.table.y_range[0] <= y <= workcell.table.y_range[1]
    with pytest.raises(ValueError, match="margin"):
        table_region(camera, workcell.table, margin=-0.01)


def test_segmentation_finds_the_slab_and_nothing_else(world, workcell):
    _, camera, rgb, _ = world
    mask = segment_garment(rgb, table_region(camera, workcell.table))
    corners = np.array(
        [
            [SLAB_CENTRE[0] + sx * SLAB_HALF[0], SLAB_CENTRE[1] + sy * SLAB_HALF[1], -0.146]
            for sx in (-1, 1)
            for sy in (-1, 1)
        ]
    )
    uv = camera.world_to_pixel(corners)[:, :2]
    expected = np.zeros_like(mask)
    low, high = np.round(uv.min(axis=0)).astype(int), np.round(uv.max(axis=0)).astype(int)
    expected[low[1] : high[1] + 1, low[0] : high[0] + 1] = True
    iou = (mask & expected).sum() / (mask | expected).sum()
    assert iou > 0.9


def test_segmentation_of_an_empty_table_is_an_error(workcell, world):
    _, camera, rgb, _ = world
    table_only = rgb.copy()
    rows, cols = table_region(camera, workcell.table)
    # a part of the table with no slab in it
    left = slice(cols.start, cols.start + 60)
    with pytest.raises(PerceptionError, match="no garment"):
        segment_garment(table_only, (rows, left))


def test_surface_point_reads_the_rendered_depth(world, workcell):
    _, camera, rgb, depth = world
    mask = segment_garment(rgb, table_region(camera, workcell.table))
    observation = Observation(rgb, depth, mask, camera)
    on_slab = np.array([0.72, 0.1, workcell.table.top_z + 0.004])
    u, v, _ = camera.world_to_pixel(on_slab)
    np.testing.assert_allclose(surface_point(observation, (u, v)), on_slab, atol=3e-3)
    on_table = np.array([0.62, -0.2, workcell.table.top_z])
    u, v, _ = camera.world_to_pixel(on_table)
    np.testing.assert_allclose(surface_point(observation, (u, v)), on_table, atol=3e-3)
    with pytest.raises(PerceptionError, match="outside"):
        surface_point(observation, (-5.0, 10.0))


def test_grasp_targets_pinch_below_the_surface_but_not_into_the_table():
    table = -0.15
    targets = grasp_targets(np.array([0.7, 0.1, -0.10]), np.array([0.7, 0.0, -0.148]), table)
    np.testing.assert_allclose(targets.pick, [0.7, 0.1, -0.105])
    # the pinched cloth is released 1 cm above the place surface: the frame 5 mm lower
    # than that, as it was 5 mm below the surface at the pick
    np.testing.assert_allclose(targets.place, [0.7, 0.0, max(-0.148 + 0.005, table + 0.025)])
    # a thin layer is held from 2.5 cm above the table, 1.9 cm above its surface: released
    # with its surface 1 cm above the place surface, the frame goes 2.9 cm above that
    thin = grasp_targets(np.array([0.7, 0.1, table + 0.006]), np.array([0.7, 0.0, -0.1]), table)
    np.testing.assert_allclose(thin.pick, [0.7, 0.1, table + MIN_GRASP_HEIGHT])
    np.testing.assert_allclose(thin.place, [0.7, 0.0, -0.1 + 0.01 + MIN_GRASP_HEIGHT - 0.006])
    assert targets.arm == "left"
    assert choose_arm(np.array([0.7, -0.2, 0.0]), np.array([0.7, 0.05, 0.0])) == "right"
    with pytest.raises(ValueError, match="3-vectors"):
        grasp_targets(np.zeros(2), np.zeros(3), table)


def test_covered_area_of_a_flat_and_a_folded_sheet():
    x, y = np.meshgrid(np.arange(0.0, 0.2001, 0.01), np.arange(0.0, 0.1001, 0.01))
    flat = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    area = covered_area(flat, cell=0.0025, radius=0.01)
    # the sheet (0.02 m^2) plus a rim of about the radius
    assert 0.02 < area < 0.02 + 0.6 * 0.01 + 0.01
    folded = flat.copy()
    folded[folded[:, 0] > 0.1, 0] = 0.2 - folded[folded[:, 0] > 0.1, 0]
    assert covered_area(folded, cell=0.0025, radius=0.01) == pytest.approx(area / 2, rel=0.15)
    with pytest.raises(ValueError, match="shape"):
        covered_area(np.zeros((0, 3)))


def test_placement_error_is_horizontal():
    assert placement_error(np.array([0.0, 0.0, 0.05]), np.array([0.03, 0.04, 0.0])) == (
        pytest.approx(0.05)
    )


def test_trajectory_runs_with_gripper_events_at_the_planned_poses(world, workcell):
    sim, _, _, _ = world
    planner = MotionPlanner(load_baxter("left").add_obstacles(workcell_obstacles(workcell)))
    pick = np.array([0.72, 0.12, workcell.table.top_z + 0.03])
    place = np.array([0.66, 0.04, workcell.table.top_z + 0.03])
    motion = pick_and_place(planner, pick, place, start=np.array(PARKED_POSE["left"]), rng=3)
    seen = []

    def on_gripper(event, simulation):
        site = simulation.site_pose(grasp_site_name("left"))[:3, 3]
        seen.append((event.action, site, simulation.gripper_opening("left")))

    frames = []
    began = sim.time
    report = execute_trajectory(
        motion.trajectory,
        sim,
        on_gripper_event=on_gripper,
        on_frame=lambda simulation: frames.append(simulation.time - began),
        gripper_dwell_s=0.3,
    )
    assert [action for action, _, _ in seen] == ["close", "open"]
    np.testing.assert_allclose(seen[0][1], pick, atol=0.01)
    np.testing.assert_allclose(seen[1][1], place, atol=0.01)
    assert seen[0][2] < 0.2  # the fingers had shut before the close callback
    assert seen[1][2] < 0.2  # and still held before the open callback
    assert report.max_tracking_error < 0.05
    assert report.times[-1] == pytest.approx(motion.trajectory.duration + 0.6, abs=0.01)
    # a frame every 0.2 s of simulated time, the gripper dwells included
    np.testing.assert_allclose(frames, 0.2 * np.arange(1, len(frames) + 1), atol=1e-6)
    assert len(frames) == int(report.times[-1] / 0.2 + 1e-6)


def _parked(sim: Simulation) -> None:
    robot = load_baxter()
    q = robot.reference_q.copy()
    names = list(robot.full_joint_names)
    for arm in ("left", "right"):
        for name, value in zip(arm_joint_names(arm), PARKED_POSE[arm], strict=True):
            q[names.index(name)] = value
    sim.set_joint_positions(q)


def test_a_carry_timed_through_its_waypoints_is_short_and_tracked(world, workcell):
    sim, _, _, _ = world
    _parked(sim)
    planner = MotionPlanner(load_baxter("left").add_obstacles(workcell_obstacles(workcell)))
    pick = np.array([0.72, 0.14, workcell.table.top_z + 0.03])
    place = np.array([0.68, -0.02, workcell.table.top_z + 0.03])
    start = np.array(PARKED_POSE["left"])
    stopped = pick_and_place(planner, pick, place, start=start, carry="arc", rng=3)
    carry = Carry("arc", speed=0.2, acceleration=0.5)
    through = pick_and_place(
        planner, pick, place, start=start, carry=carry, rng=3, timing="through"
    )
    close, open_ = (event.time for event in through.trajectory.gripper_events)
    stopped_close, stopped_open = (event.time for event in stopped.trajectory.gripper_events)
    # the carry stopped at each of its ~30 IK waypoints; through them it takes a fraction
    assert open_ - close < 0.4 * (stopped_open - stopped_close)
    # the grasp point keeps to the carry's speed limit
    times = np.linspace(close, open_, 400)
    tool = np.array([planner.robot.forward_kinematics(q)[:3, 3] for q in
                     through.trajectory.sample(times).positions])  # fmt: skip
    speeds = np.linalg.norm(np.diff(tool, axis=0), axis=1) / np.diff(times)
    assert speeds.max() <= 0.2 * 1.02
    seen = []

    def on_gripper(event, simulation):
        seen.append(simulation.site_pose(grasp_site_name("left"))[:3, 3])

    report = execute_trajectory(through.trajectory, sim, on_gripper_event=on_gripper)
    np.testing.assert_allclose(seen[0], pick, atol=0.01)
    np.testing.assert_allclose(seen[1], place, atol=0.01)
    assert report.max_tracking_error < 0.05


def test_robot_state_copies_between_scenes_with_the_same_robot(world, workcell, cache):
    sim, _, _, _ = world
    _parked(sim)
    sim.data.qvel[: sim.model.nv] = 0.01
    other = Simulation(pipeline_spec(workcell, cache=cache).compile(), sim.joint_names)
    other.copy_robot_state(sim)
    np.testing.assert_array_equal(other.joint_positions(), sim.joint_positions())
    np.testing.assert_array_equal(other.joint_velocities(), sim.joint_velocities())
    np.testing.assert_array_equal(other.data.ctrl, sim.data.ctrl)
    # the site poses follow: the copy ran the kinematics
    site = grasp_site_name("left")
    np.testing.assert_allclose(other.site_pose(site), sim.site_pose(site), atol=1e-12)
    lacking = Simulation(other.model, sim.joint_names[:-1])
    with pytest.raises(ValueError, match="lacks the joints"):
        Simulation(other.model, sim.joint_names).copy_robot_state(lacking)
    _parked(sim)


def test_results_json_holds_the_required_fields():
    plan = Plan("fold", "vest", (640, 480), (Step(Target(1, (1.0, 2.0)), Target(0, (3, 4))),) * 2)
    result = EpisodeResult("fold", "vest", plan=plan, place_radius_m=0.03)
    result.steps = [
        StepResult(0, 1, 0, (1.0, 2.0), (3.0, 4.0), placed_correctly=True, error_m=0.01),
        StepResult(1, 1, 0, (1.0, 2.0), (3.0, 4.0), reason="motion planning: timeout"),
    ]
    document = result.to_json()
    assert document["correct_fraction"] == 0.5
    for key in ("pick_node", "place_node", "placed_correctly", "error_m", "reason"):
        assert key in document["steps"][0]
    result.unstable = "diverged"
    assert result.to_json()["correct_fraction"] is None


def _sideways(points: np.ndarray, pick: np.ndarray, place: np.ndarray) -> np.ndarray:
    """Horizontal distances (K,) of points (K, 3) from the vertical plane through pick, place."""
    direction = (place - pick)[:2] / np.linalg.norm((place - pick)[:2])
    offsets = points[:, :2] - pick[:2]
    return np.abs(offsets[:, 0] * direction[1] - offsets[:, 1] * direction[0])


def _held_path(sim, trajectory, start) -> np.ndarray:
    """Run a left-arm pick and place from ``start``; the grasp point while closed (K, 3)."""
    q = sim.joint_positions()
    q[[list(sim.joint_names).index(n) for n in arm_joint_names("left")]] = start
    sim.set_joint_positions(q)
    holding = []
    held_path = []

    def on_gripper(event, simulation):
        holding.append(event.action == "close")

    def on_frame(simulation):
        if holding and holding[-1]:
            held_path.append(simulation.site_pose(grasp_site_name("left"))[:3, 3].copy())

    execute_trajectory(trajectory, sim, on_gripper_event=on_gripper, on_frame=on_frame)
    assert holding == [True, False]
    return np.array(held_path)


def test_carry_moves_the_held_cloth_along_a_straight_line(world, workcell):
    sim, _, _, _ = world
    planner = MotionPlanner(load_baxter("left").add_obstacles(workcell_obstacles(workcell)))
    pick = np.array([0.62, 0.05, workcell.table.top_z + 0.03])
    place = np.array([0.52, 0.12, workcell.table.top_z + 0.03])
    start = np.array(PARKED_POSE["left"])
    motion = pick_and_place(
        planner, pick, place, start=start, carry=Carry("line", lift_height=0.03), rng=3
    )
    path = _held_path(sim, motion.trajectory, start)
    assert len(path) >= 5
    # horizontal distance of every held pose from the pick -> place line: an OMPL transit
    # swung 8 cm off it in a flattening step
    assert _sideways(path, pick, place).max() < 0.01
    # and never higher than the lift above the pick (plus tracking error)
    assert path[:, 2].max() < pick[2] + 0.03 + 0.01
    np.testing.assert_allclose(motion.end_q, motion.trajectory.positions[-1])
    with pytest.raises(ValueError, match="lift_height"):
        Carry("line", lift_height=0.0)


def test_drag_carry_keeps_the_held_cloth_at_the_grasp_height(world, workcell):
    sim, _, _, _ = world
    planner = MotionPlanner(load_baxter("left").add_obstacles(workcell_obstacles(workcell)))
    pick = np.array([0.62, 0.05, workcell.table.top_z + 0.03])
    place = np.array([0.55, 0.10, workcell.table.top_z + 0.03])
    start = np.array(PARKED_POSE["left"])
    motion = pick_and_place(planner, pick, place, start=start, carry="drag", rng=3)
    assert len(motion.transits) == 1  # only the way to the pick is planned by OMPL
    path = _held_path(sim, motion.trajectory, start)
    assert _sideways(path, pick, place).max() < 0.01
    # no lift: the grasp point stays at the pick's height (tracking error aside)
    assert np.abs(path[:, 2] - pick[2]).max() < 0.01


def test_arc_turns_the_pick_over_onto_the_place_about_their_midpoint():
    pick = np.array([0.6, 0.2, -0.12])
    place = np.array([0.7, 0.0, -0.10])
    points = arc_waypoints(pick, place, step=0.01)
    np.testing.assert_allclose(points[-1], place, atol=1e-12)
    assert np.linalg.norm(points[0] - pick) > 0.0
    steps = np.linalg.norm(np.diff(np.vstack([pick, points]), axis=0), axis=1)
    assert steps.max() <= 0.01 + 1e-9
    # in the vertical plane through both points, at the radius from the fold line's midpoint
    np.testing.assert_allclose(_sideways(points, pick, place), 0.0, atol=1e-12)
    direction = (place - pick)[:2] / np.linalg.norm((place - pick)[:2])
    radius = 0.5 * np.linalg.norm((place - pick)[:2])

    def along_and_rise(points):
        along = (points[:, :2] - 0.5 * (pick + place)[:2]) @ direction
        blended = pick[2] + (along / (2 * radius) + 0.5) * (place[2] - pick[2])
        return along, points[:, 2] - blended

    along, rise = along_and_rise(points)
    np.testing.assert_allclose(along**2 + rise**2, radius**2, rtol=1e-9)
    # capped: a half ellipse no higher than asked
    along, rise = along_and_rise(arc_waypoints(pick, place, height=0.03))
    assert 0.03 - 1e-3 < rise.max() <= 0.03 + 1e-9
    np.testing.assert_allclose((along / radius) ** 2 + (rise / 0.03) ** 2, 1.0, rtol=1e-9)
    with pytest.raises(ValueError, match="too close"):
        arc_waypoints(pick, pick + np.array([0.001, 0.0, 0.05]))
    with pytest.raises(ValueError, match="height"):
        arc_waypoints(pick, place, height=0.0)


def test_gravity_fold_rises_as_far_as_it_is_from_the_fold_line():
    pick = np.array([0.6, 0.2, -0.12])
    place = np.array([0.7, 0.0, -0.10])
    points = gravity_fold_waypoints(pick, place, step=0.01)
    np.testing.assert_allclose(points[-1], place, atol=1e-12)
    steps = np.linalg.norm(np.diff(np.vstack([pick, points]), axis=0), axis=1)
    assert steps.max() <= 0.01 + 1e-9 and steps.min() > 0.0
    np.testing.assert_allclose(_sideways(points, pick, place), 0.0, atol=1e-12)
    direction = (place - pick)[:2] / np.linalg.norm((place - pick)[:2])
    radius = 0.5 * np.linalg.norm((place - pick)[:2])
    along = (points[:, :2] - 0.5 * (pick + place)[:2]) @ direction
    blended = pick[2] + (along / (2 * radius) + 0.5) * (place[2] - pick[2])
    # the held part hangs straight down onto the fold line: rise + distance from it = radius
    np.testing.assert_allclose(points[:, 2] - blended + np.abs(along), radius, atol=1e-12)
    # the apex is a waypoint, over the fold line
    top = np.argmax(points[:, 2] - blended)
    assert abs(along[top]) < 1e-12
    # capped: a flat top at the height asked, its ends waypoints
    low = gravity_fold_waypoints(pick, place, height=0.03)
    along = (low[:, :2] - 0.5 * (pick + place)[:2]) @ direction
    rise = low[:, 2] - (pick[2] + (along / (2 * radius) + 0.5) * (place[2] - pick[2]))
    np.testing.assert_allclose(rise, np.minimum(radius - np.abs(along), 0.03), atol=1e-12)
    assert np.isclose(along, -(radius - 0.03)).any() and np.isclose(along, radius - 0.03).any()
    with pytest.raises(ValueError, match="too close"):
        gravity_fold_waypoints(pick, pick + np.array([0.001, 0.0, 0.05]))
    with pytest.raises(ValueError, match="height"):
        gravity_fold_waypoints(pick, place, height=-0.01)


def test_arc_carry_lifts_the_held_cloth_over_in_the_vertical_plane(world, workcell):
    sim, _, _, _ = world
    planner = MotionPlanner(load_baxter("left").add_obstacles(workcell_obstacles(workcell)))
    pick = np.array([0.60, 0.18, workcell.table.top_z + 0.03])
    place = np.array([0.68, 0.04, workcell.table.top_z + 0.03])
    start = np.array(PARKED_POSE["left"])
    motion = pick_and_place(planner, pick, place, start=start, carry="arc", rng=3)
    path = _held_path(sim, motion.trajectory, start)
    assert _sideways(path, pick, place).max() < 0.01
    # the top of the arc: half the 16 cm between pick and place, above the middle
    radius = 0.5 * np.linalg.norm((place - pick)[:2])
    top = path[np.argmax(path[:, 2])]
    assert abs(top[2] - (pick[2] + radius)) < 0.01
    assert np.linalg.norm(top[:2] - 0.5 * (pick + place)[:2]) < 0.015
    with pytest.raises(ValueError, match="carry"):
        pick_and_place(planner, pick, place, start=start, carry="fling")


def test_a_slid_back_arc_passes_the_place_and_comes_back_onto_it(workcell):
    robot = load_baxter("left").add_obstacles(workcell_obstacles(workcell))
    planner = MotionPlanner(robot)
    pick = np.array([0.60, 0.18, workcell.table.top_z + 0.03])
    place = np.array([0.68, 0.04, workcell.table.top_z + 0.03])
    along = np.append((place - pick)[:2] / np.linalg.norm((place - pick)[:2]), 0.0)
    start = np.array(PARKED_POSE["left"])
    carry = Carry("arc", slide_back=0.03)
    motion = pick_and_place(planner, pick, place, start=start, carry=carry, rng=3, timing="through")
    close, release = motion.trajectory.gripper_events
    times = np.linspace(close.time, release.time, 400)
    positions, _ = motion.trajectory.sample(times)
    columns = [motion.trajectory.joint_names.index(n) for n in arm_joint_names("left")]
    held = np.array([robot.forward_kinematics(q[columns])[:3, 3] for q in positions])
    beyond = (held - place) @ along
    # 3 cm past the place at its height, then back onto it
    assert beyond.max() == pytest.approx(0.03, abs=0.003)
    assert abs(held[np.argmax(beyond), 2] - place[2]) < 0.003
    np.testing.assert_allclose(held[-1], place, atol=0.003)
    plain = pick_and_place(planner, pick, place, start=start, carry="arc", rng=3, timing="through")
    close, release = plain.trajectory.gripper_events
    positions, _ = plain.trajectory.sample(np.linspace(close.time, release.time, 400))
    held = np.array([robot.forward_kinematics(q[columns])[:3, 3] for q in positions])
    assert ((held - place) @ along).max() < 0.003
    with pytest.raises(ValueError, match="slide_back"):
        Carry("line", slide_back=0.03)
    with pytest.raises(ValueError, match="slide_back"):
        Carry("arc", slide_back=-0.01)


def test_a_slide_back_out_of_reach_falls_back_to_the_plain_arc(workcell):
    from graphcloth.pipeline.config import FoldConfig
    from graphcloth.pipeline.step_targets import first_reachable

    planner = MotionPlanner(load_baxter("left").add_obstacles(workcell_obstacles(workcell)))
    start = np.array(PARKED_POSE["left"])
    options = FoldConfig(slide_back=0.03).step_options()
    z = workcell.table.top_z + 0.03
    # 3 cm past a place 0.83 m out the left arm's top-down reach ends; the place it reaches
    for x, slid in ((0.78, 0.03), (0.83, 0.0)):
        pick, place = np.array([x - 0.3, 0.1, z]), np.array([x, 0.1, z])
        _, release, carry = first_reachable(
            planner, pick, [place], start=start, options=options, seed=3
        )
        np.testing.assert_array_equal(release, place)
        assert carry.slide_back == slid and carry.kind == "arc"


def test_scene_config_rejects_bad_sizes():
    with pytest.raises(ValueError, match="max_half_length"):
        SceneConfig("trousers", max_half_length=0.0)
    with pytest.raises(ValueError, match="state"):
        SceneConfig("trousers", state="folded")
    with pytest.raises(ValueError, match="cloth_damping"):
        SceneConfig("trousers", cloth_damping=-0.01)


def test_a_top_layer_grasp_holds_only_the_upper_layer(workcell, cache):
    spec = pipeline_spec(workcell, cache=cache)
    square = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    garment = add_garment(spec, square, position=(0.7, 0.0), fabric=Fabric(edge_length=0.03))
    model = spec.compile()
    cloth = Cloth(model, mujoco.MjData(model), garment)
    rest = cloth.vertices()
    # lift the half x > 0.7 by one layer (6 mm), as if folded over the other half
    upper = np.flatnonzero(rest[:, 0] > 0.7)
    cloth.data.qpos[cloth._qpos[upper, 2]] += 0.006
    pose = np.eye(4)
    pose[:3, 3] = [0.7, 0.0, rest[0, 2] + 0.02]
    every_layer = cloth.grasp("left", pose, radius=0.05)
    assert set(every_layer) - set(upper)
    cloth.release("left")
    top = cloth.grasp("left", pose, radius=0.05, top_layer=0.004)
    assert top and set(top) <= set(upper)
    cloth.release("left")
    with pytest.raises(ValueError, match="top_layer"):
        cloth.grasp("left", pose, top_layer=0.0)


def test_a_miss_is_put_down_to_the_first_cause_the_step_met():
    from graphcloth.pipeline.scoring import CAUSES, failure_cause, misplacement

    clean = {"grasp_offset": 0.01, "gripper_error": 0.002, "release_error": 0.01,
             "place_drift": 0.005}  # fmt: skip
    cases = [
        ({"grasp_offset": 0.03}, "perception", "off the garment's edge"),
        ({"gripper_error": 0.02}, "motion", "let go"),
        ({"place_drift": 0.02}, "cloth", "under the place moved"),
        ({"release_error": 0.05}, "plan", "at the release"),
        ({}, "cloth", "moved after the release"),
    ]
    for change, cause, words in cases:
        found, reason = misplacement(0.06, radius=0.03, **{**clean, **change})
        assert found == cause and words in reason and "0.060" in reason
    # a perception miss outranks a slipping carry
    assert misplacement(0.06, radius=0.03, **{**clean, "grasp_offset": 0.03,
                                              "place_drift": 0.05})[0] == "perception"  # fmt: skip
    assert failure_cause("perception: the mask is empty") == "perception"
    assert failure_cause("motion planning: GoalUnreachable: no IK") == "motion"
    assert failure_cause("grasp slipped: the held vertex is 0.080 m from the gripper") == "cloth"
    assert {failure_cause(r) for r in ("nothing grasped: ...", "simulation unstable")} <= set(
        CAUSES
    )


def test_an_overfold_is_released_only_over_the_garment_and_a_short_release_comes_last(
    world, workcell
):
    from graphcloth.pipeline.config import FoldConfig
    from graphcloth.pipeline.step_targets import on_garment, releases_to_try

    _, camera, rgb, depth = world
    mask = segment_garment(rgb, table_region(camera, workcell.table))
    observation = Observation(rgb, depth, mask, camera)
    z = workcell.table.top_z + 0.02
    inside = np.array([SLAB_CENTRE[0], SLAB_CENTRE[1], z])
    # 2 cm beyond the slab's far edge along x: over the bare table
    beyond = np.array([SLAB_CENTRE[0] + SLAB_HALF[0] + 0.02, SLAB_CENTRE[1], z])
    assert on_garment(observation, inside)
    assert not on_garment(observation, beyond)
    assert not on_garment(observation, np.array([5.0, 5.0, z]))  # outside the image
    options = FoldConfig(overfold=0.015).step_options()
    shorts = options.short_releases_m
    assert len(shorts) >= 1 and all(0.0 < short < 0.03 for short in shorts)
    along_x = np.array([1.0, 0.0, 0.0])
    # a place in the slab's middle: over-folded first, then the place, then short of it
    pick = inside - 0.1 * along_x
    found = releases_to_try(observation, pick, inside, options)
    expected = [inside + 0.015 * along_x, inside] + [inside - s * along_x for s in shorts]
    np.testing.assert_allclose(np.array(found), np.array(expected), atol=1e-12)
    # a place on the slab's far edge: the over-fold would lie over the table, so it is left out
    edge = np.array([SLAB_CENTRE[0] + SLAB_HALF[0] - 0.003, SLAB_CENTRE[1], z])
    found = releases_to_try(observation, edge - 0.1 * along_x, edge, options)
    np.testing.assert_allclose(found[0], edge, atol=1e-12)
    assert len(found) == 1 + len(shorts)


def test_a_pick_and_place_splits_at_its_release_with_the_release_event_after_it():
    from graphcloth.pipeline.step_execution import split_at_release
    from planners.motion import GripperEvent, JointTrajectory

    times = np.array([0.0, 1.0, 2.0, 3.0])
    positions = np.array([[0.0], [1.0], [2.0], [3.0]])
    events = (GripperEvent(1.0, "left", "close"), GripperEvent(2.5, "left", "open"))
    whole = JointTrajectory(("j",), times, positions, np.zeros_like(positions), events)
    carry, away = split_at_release(whole)
    # the carry keeps only the grasp; the release opens the away part at its start
    assert [e.action for e in carry.gripper_events] == ["close"]
    assert carry.times[-1] == pytest.approx(2.5) == away.times[0]
    assert [(e.time, e.action) for e in away.gripper_events] == [(pytest.approx(2.5), "open")]
    np.testing.assert_allclose(carry.positions[-1], away.positions[0])
    assert away.times[-1] == 3.0
