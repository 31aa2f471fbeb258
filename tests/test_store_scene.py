"""The storage scene: its table mask (the baskets' walls seen from above are not table to pick
from, the cloth on the table is), the cloth over a basket's rim that is grasped again, the items
fallen off the table, where the gripper lets go and the table that reaches towards Baxter."""

import mujoco
import numpy as np
import pytest

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_scene import FALLEN_DEPTH, StoreScene
from graphcloth.pipeline.storing import _cloth_under
from graphcloth.pipeline.workcell import STORAGE_TABLE_X


@pytest.fixture(scope="module")
def scene():
    # a 1-item quick scene (about 10 s of CPU); the camera above the pile sees the faces of
    # both baskets' inner walls (y = -0.42 and 0.42 m), 1-12 cm above the table, and their
    # tops; no reach band, so every cloth pixel is table to pick from
    config = StoreConfig(
        items=1, edge_length=0.08, image_size=(160, 120), video_size=(32, 32), reach_x=None
    )
    with StoreScene(config) as built:
        yield built


def _world(view) -> np.ndarray:
    return view.camera.depth_to_points(view.depth)


def test_the_baskets_outer_wall_faces_are_left_out_and_the_cloth_kept(scene):
    view = scene.view()
    keep = scene.on_table(view.depth, view.camera)
    top = scene.table_top_z
    # the pile-side walls: the right basket's high y, the left basket's low y
    walls = (scene.baskets["right"][1][1], scene.baskets["left"][0][1])
    world = _world(view)
    raised = (world[..., 2] > top + 0.01) & (view.labels == 0)
    face = raised & np.isclose(world[..., 1:2], walls, atol=1e-4).any(axis=-1)
    assert face.sum() > 50, "the walls' faces are in view"
    assert not (keep & raised).any()
    cloth = view.labels > 0
    assert (keep & cloth).sum() == cloth.sum()


def test_cloth_on_a_baskets_rim_is_seen_there_and_the_bare_rim_is_not(scene):
    view = scene.view()
    world = _world(view)
    wall_tops = np.isclose(world[..., 2], scene.rim_z, atol=1e-3)
    assert wall_tops.sum() > 50, "the walls' tops are in view"
    assert not scene.on_rim(view.depth, view.camera).any(), "bare walls and table"
    # cloth 6 mm thick on the wall tops: seen 6 mm nearer the camera above them (the camera
    # looks down, so the depth along its axis drops by about that much)
    covered = view.depth.copy()
    covered[wall_tops] -= 0.006
    rim = scene.on_rim(covered, view.camera)
    assert rim[wall_tops].all()
    assert not (rim & ~wall_tops).any()
    # and it is not table to pick from
    assert not (scene.on_table(covered, view.camera) & wall_tops).any()


def test_an_item_below_the_table_top_has_fallen_off(scene):
    model, data = scene.simulation.model, scene.simulation.data
    saved = data.qpos.copy()
    assert not scene.fallen().any()
    cloth = scene.pile.clothes[0]
    try:
        for body in cloth.body_ids:
            first = model.body_jntadr[body]
            for joint in range(first, first + model.body_jntnum[body]):
                if np.allclose(model.jnt_axis[joint], [0.0, 0.0, 1.0]):
                    data.qpos[model.jnt_qposadr[joint]] -= FALLEN_DEPTH + 0.05
        mujoco.mj_kinematics(model, data)
        assert scene.fallen().all()
        assert not scene.stored().any()
    finally:
        data.qpos[:] = saved
        mujoco.mj_kinematics(model, data)
    assert not scene.fallen().any()


def test_the_gripper_lets_go_towards_the_back_and_outer_walls(scene):
    dx, outward = scene.config.release_offset
    assert dx < 0.0 and outward > 0.0
    for arm in ("left", "right"):
        center, release = scene.basket_xy(arm), scene.release_xy(arm)
        low, high = scene.baskets[arm]
        assert np.all(release > low[:2]) and np.all(release < high[:2])
        assert release[0] == pytest.approx(center[0] + dx)
        # away from the pile (y = 0): further out than the centre
        assert abs(release[1]) == pytest.approx(abs(center[1]) + outward)


def test_the_storage_table_reaches_towards_baxter(scene):
    assert scene.workcell.table.x_range == STORAGE_TABLE_X
    # the default table starts at x = 0.45, where the arms' top-down reach begins
    assert STORAGE_TABLE_X[0] < StoreConfig().reach_x[0] == 0.45


def test_the_cloth_under_open_pads_is_found_at_any_height(scene):
    item = scene.pile.vertices()[0]
    site = np.eye(4)
    site[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pointing down
    site[:3, 3] = [*item[:, :2].mean(axis=0), item[:, 2].max() + 0.2]
    under = _cloth_under(scene.pile, site)
    assert under is not None and under <= item[:, 2].max() + 1e-9
    assert under > scene.table_top_z
    site[:3, 3] = [2.0, 0.0, 0.0]  # off the table
    assert _cloth_under(scene.pile, site) is None


def test_store_config_refuses_a_release_off_the_basket_and_a_bad_rim_band():
    with pytest.raises(ValueError, match="release_offset"):
        StoreConfig(release_offset=(0.2, 0.0))
    with pytest.raises(ValueError, match="rim_band"):
        StoreConfig(rim_band=0.0)
    moved = StoreConfig(release_offset=(0.05, -0.02))
    assert StoreConfig.from_mapping(moved.to_json()) == moved
