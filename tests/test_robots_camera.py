"""Cameras and the workcell: projection round trips, rendered depth, masks, scene obstacles."""

import mujoco
import numpy as np
import pytest

from robots.baxter import load_baxter
from robots.camera import PinholeCamera, look_at, overhead_camera
from robots.obstacles import Obstacle
from robots.rendering import CameraRenderer, body_masks, camera_from_mujoco
from robots.scene import (
    OVERHEAD_CAMERA,
    Basket,
    Cart,
    Workcell,
    workcell_obstacles,
    workcell_spec,
)
from robots.simulation import Simulation

MARKER = np.array([0.95, 0.25, -0.15 + 0.02])  # centre of a 2 cm ball resting on the table


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    spec = workcell_spec(cache=tmp_path_factory.mktemp("mesh_cache"))
    marker = spec.worldbody.add_body(name="marker", pos=MARKER.tolist())
    marker.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.02, 0, 0], rgba=[0, 1, 0, 1])
    model = spec.compile()
    full = load_baxter()
    sim = Simulation(model, full.full_joint_names)
    sim.set_joint_positions(full.neutral())
    with CameraRenderer(model, 480, 640) as renderer:
        rgb = renderer.rgb(sim.data, OVERHEAD_CAMERA)
        depth = renderer.depth(sim.data, OVERHEAD_CAMERA)
        geoms = renderer.segmentation(sim.data, OVERHEAD_CAMERA)
    camera = camera_from_mujoco(model, sim.data, OVERHEAD_CAMERA, height=480, width=640)
    return model, rgb, depth, geoms, camera


def test_pixel_world_round_trip():
    camera = PinholeCamera(640, 480, 60.0, look_at([0.2, -0.1, 1.0], [0.9, 0.1, -0.15]))
    rng = np.random.default_rng(2)
    u, v = rng.uniform(0, 639, 50), rng.uniform(0, 479, 50)
    depth = rng.uniform(0.6, 3.0, 50)
    points = camera.pixel_to_world(u, v, depth)
    np.testing.assert_allclose(camera.world_to_pixel(points), np.stack([u, v, depth], 1))
    centre = camera.pixel_to_world(319.5, 239.5, 1.0)
    axis = -camera.pose[:3, 2]
    np.testing.assert_allclose(centre, camera.pose[:3, 3] + axis, atol=1e-12)


def test_depth_image_back_projects_every_seen_pixel():
    camera = PinholeCamera(8, 6, 60.0, look_at([0.2, -0.1, 1.0], [0.9, 0.1, -0.15]))
    depth = np.random.default_rng(3).uniform(0.6, 3.0, (6, 8))
    depth[1, 2], depth[4, 5], depth[0, 7] = np.nan, 0.0, np.inf
    points = camera.depth_to_points(depth)
    assert points.shape == (6, 8, 3)
    unseen = np.zeros((6, 8), dtype=bool)
    unseen[1, 2] = unseen[4, 5] = unseen[0, 7] = True
    assert np.all(np.isnan(points[unseen])) and np.all(np.isfinite(points[~unseen]))
    rows, cols = np.nonzero(~unseen)
    pixels = camera.world_to_pixel(points[rows, cols])
    np.testing.assert_allclose(pixels, np.stack([cols, rows, depth[rows, cols]], 1), atol=1e-9)
    with pytest.raises(ValueError, match="image"):
        camera.depth_to_points(depth.ravel())


def test_default_camera_matches_the_workcell(rendered):
    _, rgb, depth, _, camera = rendered
    assert rgb.shape == (480, 640, 3) and rgb.dtype == np.uint8
    assert depth.shape == (480, 640) and depth.dtype == np.float32
    expected = Workcell().overhead()
    np.testing.assert_allclose(camera.pose, expected.pose, atol=1e-6)
    assert camera.fovy_deg == pytest.approx(60.0)
    # the table top is 1.3 m below the camera: metric depth straight down
    assert depth[240, 320] == pytest.approx(1.3, abs=1e-3)


def test_rendered_marker_back_projects_to_its_position(rendered):
    _, rgb, depth, _, camera = rendered
    green = (rgb[..., 1] > 150) & (rgb[..., 0] < 80) & (rgb[..., 2] < 80)
    assert green.sum() > 20
    rows, cols = np.nonzero(green)
    u, v = cols.mean(), rows.mean()
    point = camera.pixel_to_world(u, v, depth[int(round(v)), int(round(u))])
    top_of_ball = MARKER + [0.0, 0.0, 0.02]
    assert np.linalg.norm(point - top_of_ball) < 0.005
    projected = camera.world_to_pixel(MARKER)
    assert np.hypot(projected[0] - u, projected[1] - v) < 1.5


def test_segmentation_masks_cover_the_right_objects(rendered):
    model, _, _, geoms, camera = rendered
    masks = body_masks(model, geoms, ["table", "basket", "marker", "base"])
    assert not np.any(masks["table"] & masks["basket"])
    u, v, _ = camera.world_to_pixel([1.2, -0.3, -0.15])
    assert masks["table"][int(round(v)), int(round(u))]
    basket = Basket()
    u, v, _ = camera.world_to_pixel([*basket.center_xy, -0.15 + basket.wall])
    assert masks["basket"][int(round(v)), int(round(u))]
    u, v, _ = camera.world_to_pixel(MARKER)
    assert masks["marker"][int(round(v)), int(round(u))]
    assert masks["base"].sum() > 1000  # Baxter's arms below the camera
    with pytest.raises(ValueError, match="no body"):
        body_masks(model, geoms, ["chair"])


def test_scene_obstacles_match_mujoco_geometry(rendered):
    model = rendered[0]
    obstacles = workcell_obstacles(Workcell())
    for obstacle in obstacles:
        geom = model.geom(obstacle.name)
        if obstacle.shape == "box":
            np.testing.assert_allclose(model.geom_size[geom.id], np.array(obstacle.size) / 2)
        np.testing.assert_allclose(model.geom_pos[geom.id], obstacle.position)
    names = [obstacle.name for obstacle in obstacles]
    assert {"table_top", "basket_floor", "floor"} <= set(names)
    assert model.body(model.geom("basket_floor").bodyid[0]).name == "basket"


def test_cart_and_extra_obstacles_are_in_both_worlds(tmp_path):
    post = Obstacle("post", "cylinder", (0.05, 0.4), (1.3, 0.6, 0.05))
    workcell = Workcell(basket=None, cart=Cart(), obstacles=(post,))
    model = workcell_spec(workcell, cache=tmp_path).compile()
    robot = load_baxter("right").add_obstacles(workcell_obstacles(workcell))
    for name in ("cart_floor", "cart_wall_front", "post"):
        assert name in robot.obstacle_names
        assert model.geom(name).id >= 0
    cart = Cart()
    floor = model.geom("cart_floor").id
    assert model.geom_pos[floor][2] == pytest.approx(-0.924 + cart.wall / 2)
    assert model.body(model.geom_bodyid[floor]).name == "cart"
    with pytest.raises(ValueError, match="must not overlap the table"):
        Workcell(cart=Cart(center_xy=(0.9, 0.0)))
    with pytest.raises(ValueError, match="names repeat"):
        Workcell(obstacles=(Obstacle("table_top", "sphere", (0.1,), (2.0, 0.0, 0.0)),))


def test_planning_model_sees_the_table():
    left = load_baxter("left").add_obstacles(workcell_obstacles(Workcell()))
    assert not left.in_collision(left.neutral())
    # reach straight down through the table top
    from robots.kinematics import solve_ik

    free = load_baxter("left")
    below = solve_ik(free, np.array([0.7, 0.25, -0.25]), mode="top_down", rng=0)
    assert left.in_collision(below.q)


def test_bad_camera_and_scene_inputs():
    camera = overhead_camera([0.9, 0.0, -0.15], 1.3)
    with pytest.raises(ValueError, match="behind the camera"):
        camera.world_to_pixel([0.9, 0.0, 2.0])
    with pytest.raises(ValueError, match="positive"):
        camera.pixel_to_world(10, 10, -1.0)
    with pytest.raises(ValueError, match="field of view"):
        PinholeCamera(640, 480, 0.0, np.eye(4))
    with pytest.raises(ValueError, match="on the table"):
        Workcell(basket=Basket(center_xy=(2.0, 0.0)))
    with pytest.raises(ValueError, match="parallel"):
        look_at([0, 0, 1], [0, 0, 0], up=(0, 0, 1))
