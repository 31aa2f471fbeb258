"""The storage scene: its table mask (the baskets' walls seen from above are not table to pick
from, the cloth on the table is), the cloth over a basket's rim that is grasped again, the items
fallen off the table, where the gripper lets go and the table that reaches towards Baxter."""

import dataclasses

import mujoco
import numpy as np
import pytest
from store_items import ONE_ITEM, move_item

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_grasp import _cloth_under
from graphcloth.pipeline.store_scene import FALLEN_DEPTH, StoreScene
from graphcloth.pipeline.workcell import STORAGE_TABLE_X


@pytest.fixture(scope="module")
def scene():
    # the camera above the pile sees the faces of both baskets' inner walls (y = -0.42 and
    # 0.42 m), 1-12 cm above the table, and their tops
    with StoreScene(ONE_ITEM) as built:
        yield built


def _world(view) -> np.ndarray:
    return view.camera.depth_to_points(view.depth)


def _lowered(scene, drop: float):
    """Move the scene's only item ``drop`` m down (its slide joints); returns the saved qpos."""
    model, data = scene.simulation.model, scene.simulation.data
    saved = data.qpos.copy()
    for body in scene.pile.clothes[0].body_ids:
        first = model.body_jntadr[body]
        for joint in range(first, first + model.body_jntnum[body]):
            if np.allclose(model.jnt_axis[joint], [0.0, 0.0, 1.0]):
                data.qpos[model.jnt_qposadr[joint]] -= drop
    mujoco.mj_kinematics(model, data)
    return saved


def _restore(scene, saved: np.ndarray) -> None:
    scene.simulation.data.qpos[:] = saved
    mujoco.mj_kinematics(scene.simulation.model, scene.simulation.data)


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
    assert not scene.fallen().any()
    saved = _lowered(scene, FALLEN_DEPTH + 0.05)
    try:
        assert scene.fallen().all()
        assert not scene.stored().any()
    finally:
        _restore(scene, saved)
    assert not scene.fallen().any()


def test_the_gripper_lets_go_towards_the_back_wall_and_outwards_when_asked(scene):
    default = scene.config
    dx, outward = default.release_offset
    assert dx < 0.0 and outward == 0.0
    for arm in ("left", "right"):
        center, release = scene.basket_xy(arm), scene.release_xy(arm)
        low, high = scene.baskets[arm]
        assert np.all(release > low[:2]) and np.all(release < high[:2])
        assert release == pytest.approx(center + [dx, 0.0])
    scene.config = dataclasses.replace(default, release_offset=(dx, 0.03))
    try:
        for arm in ("left", "right"):
            center, release = scene.basket_xy(arm), scene.release_xy(arm)
            # away from the pile (y = 0): further out than the centre
            assert abs(release[1]) == pytest.approx(abs(center[1]) + 0.03)
    finally:
        scene.config = default


def test_the_release_is_set_by_the_contents_under_the_fixed_release_point(scene):
    from graphcloth.pipeline.store_carry import scene_heights

    # world points on a 1 cm grid over the baskets: a 2 cm heap 2 cm under the right rim, 3 cm
    # from its fixed release point towards the outer wall, the rest of the basket 9 cm lower;
    # the left basket empty
    xs, ys = np.meshgrid(np.arange(0.45, 0.81, 0.01), np.arange(-0.75, 0.76, 0.01))
    fixed = scene.release_xy("right")
    heap_xy = fixed + np.array([0.0, -0.03])
    heap = np.hypot(xs - heap_xy[0], ys - heap_xy[1]) < 0.011
    floor = scene.table_top_z + 0.012
    z = np.where(heap & (ys < 0), scene.rim_z - 0.02, floor)
    world = np.stack([xs, ys, z], axis=-1)
    item = (np.abs(xs - 0.65) < 0.05) & (np.abs(ys) < 0.05)  # hangs 7 cm from its middle
    point = np.array([0.65, 0.0, scene.table_top_z + 0.05])
    heights = scene_heights(scene, world, item, point)
    assert heights["right"].contents_z == pytest.approx(scene.rim_z - 0.02)
    assert heights["left"].contents_z == pytest.approx(floor)
    assert heights["right"].release_z > heights["left"].release_z


def test_a_sweeping_release_moves_along_x_and_away_from_the_pile(scene):
    default = scene.config
    for arm in ("left", "right"):
        assert not scene.sweep_xy(arm).any()
    scene.config = dataclasses.replace(
        default, release_offset=(0.05, 0.0), release_sweep=(0.1, 0.04)
    )
    try:
        for arm in ("left", "right"):
            sweep, center = scene.sweep_xy(arm), scene.basket_xy(arm)
            assert sweep[0] == pytest.approx(0.1)
            # away from the pile (y = 0): the sweep's start nearer the pile than its end
            start, end = scene.release_xy(arm) - sweep, scene.release_xy(arm)
            assert abs(end[1]) - abs(start[1]) == pytest.approx(0.04)
            assert abs(end[1]) == pytest.approx(abs(center[1]))
    finally:
        scene.config = default


def test_the_table_behind_a_basket_is_grasped_from_when_asked(scene):
    default = scene.config
    view = scene.view()
    world = _world(view)
    x, y = world[..., 0], world[..., 1]
    low, high = scene.baskets["right"]
    behind = (x >= 0.39) & (x < 0.445) & (y > low[1] + 0.01) & (y < high[1] - 0.01)
    middle = (x >= 0.39) & (x < 0.44) & (np.abs(y) < 0.2)  # in front of Baxter
    assert behind.sum() > 10 and middle.sum() > 10, "the table behind the basket is in view"
    try:
        scene.config = dataclasses.replace(default, reach_x=(0.45, 0.78))
        banded = scene.on_table(view.depth, view.camera)
        scene.config = dataclasses.replace(default, reach_x=(0.45, 0.78), reach_behind=0.38)
        reaching = scene.on_table(view.depth, view.camera)
    finally:
        scene.config = default
    assert not banded[behind].any() and reaching[behind].all()
    assert not reaching[middle].any()
    # beyond the band's far end nothing changes
    assert (reaching & (x > 0.78)).sum() == 0
    with pytest.raises(ValueError, match="reach_behind"):
        StoreConfig(reach_x=None, reach_behind=0.38)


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
    # a sweep starting over 0.1 m from the centre (0.05 - 0.16 along x), or with the fixed carry
    with pytest.raises(ValueError, match="release_sweep"):
        StoreConfig(release_offset=(0.05, 0.0), release_sweep=(0.16, 0.0))
    with pytest.raises(ValueError, match="release_sweep"):
        StoreConfig(carry="fixed", timing="stop", release_sweep=(0.1, 0.0))
    swept = StoreConfig(release_offset=(0.05, 0.0), release_sweep=(0.13, 0.0))
    assert StoreConfig.from_mapping(swept.to_json()) == swept


def test_an_episode_with_every_item_left_on_the_floor_stops_and_says_so(scene):
    from graphcloth.pipeline.results import EpisodeResult
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask

    saved = _lowered(scene, 0.5)
    try:
        task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
        record = EpisodeResult("store", None)
        assert task.run_step(0, record) is None
        assert "items [0] fell off the table onto the floor" in record.stopped
        assert not task.result.grasps, "no grasp tried"
    finally:
        _restore(scene, saved)


def test_cloth_over_a_rim_gets_a_pick_on_the_rim(scene):
    from dataclasses import replace

    from graphcloth.pipeline.store_pinch import StorePinch
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import LOWEST_GRASP_HEIGHT, _StoreTask

    view = scene.view()
    world = _world(view)
    # cloth 6 mm thick over the top of the right basket's pile-side wall, its own area
    low, high = scene.baskets["right"]
    wall = np.isclose(world[..., 2], scene.rim_z, atol=1e-3) & (world[..., 1] > high[1] - 0.03)
    assert wall.sum() > 20
    depth = view.depth.copy()
    depth[wall] -= 0.006
    labels = np.where(wall, 1, 0).astype(np.int32)
    covered = replace(view, depth=depth, labels=labels.astype(np.uint8))
    task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
    assert not task._areas(covered, labels).any(), "not table"
    rim = task._areas(covered, labels, rim=True)
    assert (rim > 0).sum() == wall.sum()
    pinch = StorePinch.of_view(
        covered, labels, layer_spacing=0.006,
        lowest_grasp_z=scene.table_top_z + LOWEST_GRASP_HEIGHT,
    )  # fmt: skip
    plan, reason = task._plan(rim, covered, pinch, 10)
    assert plan is not None, reason
    x, y = (int(round(c)) for c in plan.steps[0].pick.xy)
    assert wall[y, x]
    assert plan.steps[0].world[2] == pytest.approx(scene.rim_z + 0.006, abs=0.003)


def test_cloth_over_a_wall_is_picked_from_its_part_inside_the_basket(scene):
    from dataclasses import replace

    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask

    view = scene.view()
    world = _world(view)
    x, y, z = world[..., 0], world[..., 1], world[..., 2]
    low, high = scene.baskets["right"]
    margin = scene.config.basket_margin
    floor = (x > low[0]) & (x < high[0]) & (y > low[1]) & (y < high[1])
    floor &= np.isclose(z, scene.table_top_z + scene.workcell.basket.wall, atol=1e-3)
    assert floor.sum() > 50, "the right basket's floor is in view"
    assert not scene.in_basket(view.depth, view.camera).any(), "a bare floor is no cloth"
    # an item over the pile-side wall: 6 mm on its top, lying 2 cm deep inside along it
    wall = np.isclose(z, scene.rim_z, atol=1e-3) & (y > high[1] - 0.03) & (x > low[0])
    inner = floor & (y > high[1] - 0.16)
    depth = view.depth.copy()
    depth[wall] -= 0.006
    depth[inner] -= 0.02
    # a second item lies inside alone, by the far wall: stored, not picked again
    alone = floor & (y < low[1] + 0.12)
    depth[alone] -= 0.02
    labels = np.zeros(depth.shape, dtype=np.int32)
    labels[wall | inner], labels[alone] = 1, 2
    covered = replace(view, depth=depth, labels=labels.astype(np.uint8))
    seen = scene.in_basket(depth, view.camera)
    seen_world = view.camera.depth_to_points(depth)[seen]
    assert seen[inner].any() and seen[alone].any()
    # only where the open fingers clear the walls
    assert np.all(seen_world[:, 1] > low[1] + margin)
    assert np.all(seen_world[:, 1] < high[1] - margin)
    task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
    assert not task._areas(covered, labels).any(), "none of it is table"
    rim = task._areas(covered, labels, rim=True)
    assert set(np.unique(rim)) == {0, 1}, "the item inside alone is left"
    assert (rim[inner] == 1).sum() == (seen & inner).sum() > 0
    assert (rim[wall] == 1).all()


def test_cloth_hanging_down_a_walls_face_marks_the_cloth_inside_along_that_wall(scene):
    from dataclasses import replace

    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.store_scene import HANGING_HEIGHT, OVERHANG_REACH
    from graphcloth.pipeline.storing import _StoreTask

    view = scene.view()
    world = _world(view)
    x, y, z = world[..., 0], world[..., 1], world[..., 2]
    low, high = scene.baskets["right"]
    top = scene.table_top_z
    floor = (x > low[0]) & (x < high[0]) & (y > low[1]) & (y < high[1])
    floor &= np.isclose(z, top + scene.workcell.basket.wall, atol=1e-3)
    # cloth lying all over the basket's floor, 2 cm deep: stored, nothing hangs over a wall
    depth = view.depth.copy()
    depth[floor] -= 0.02
    assert not scene.over_wall(depth, view.camera).any()
    # cloth lying on the table along the pile-side wall's face, under the hanging height
    beside = np.isclose(z, top, atol=1e-3) & (y > high[1]) & (y < high[1] + 0.04)
    beside &= (x > low[0]) & (x < high[0])
    assert beside.sum() > 10
    lying = depth.copy()
    lying[beside] -= 0.01
    assert not scene.over_wall(lying, view.camera).any(), "lying on the table is no overhang"
    # cloth hanging down the pile-side wall's face: seen 1 cm nearer the camera than the face,
    # which puts it off the face, towards the pile
    face = np.isclose(y, high[1], atol=1e-4) & (z > top + HANGING_HEIGHT + 0.01)
    assert face.sum() > 10, "the face is in view"
    hanging = depth.copy()
    hanging[face] -= 0.01
    marked = scene.over_wall(hanging, view.camera)
    assert marked.any()
    seen = view.camera.depth_to_points(hanging)[marked]
    # inside the basket, along that wall only, where the open fingers clear the walls
    assert np.all(seen[:, 1] >= high[1] - OVERHANG_REACH - 1e-9)
    assert np.all(seen[:, 1] < high[1] - scene.config.basket_margin)
    assert marked[floor & (y > high[1] - 0.1) & (y < high[1] - 0.06)].any()
    assert not marked[floor & (y < high[1] - OVERHANG_REACH - 0.01)].any()
    # the episode grasps there again once the table is clear (one area over the floor)
    labels = np.where(floor, 1, 0).astype(np.int32)
    covered = replace(view, depth=hanging, labels=labels.astype(np.uint8))
    task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
    rim = task._areas(covered, labels, rim=True)
    assert (rim == 1).sum() == marked.sum()


def test_cloth_inside_a_basket_is_grasped_again_only_when_asked(scene):
    from graphcloth.pipeline.results import EpisodeResult
    from graphcloth.pipeline.storing import StoreResult, _StoreTask

    default = scene.config
    item = scene.pile.vertices()[0]
    low, high = scene.baskets["right"]
    # the item lying on the right basket's floor, partly beyond its front wall
    floor = scene.table_top_z + scene.workcell.basket.wall
    # from the back wall on, its part beyond the front wall outside the reach band
    size = item.max(axis=0) - item.min(axis=0)
    target = np.array(
        [low[0] + 0.01 + size[0] / 2.0, high[1] - 0.005 - size[1] / 2.0, floor + 0.004]
    )
    saved = move_item(scene, target - [*item[:, :2].mean(axis=0), item[:, 2].min()])
    executed = []
    try:
        for asked in (False, True):
            scene.config = dataclasses.replace(
                default, regrasp_inside=asked, wall_repair=False, rest_cap_s=0.0,
                segmentation="oracle", stored_share=1.0, reach_x=(0.45, 0.78),
            )  # fmt: skip
            assert not scene.stored().any()
            task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
            task._execute = lambda k, pick, *rest, asked=asked: executed.append((asked, pick.world))
            episode = EpisodeResult("store", None)
            record = task.run_step(0, episode)
            assert (record is not None) == asked, episode.stopped
    finally:
        _restore(scene, saved)
        scene.config = default
    # without it the episode stops, nothing left to grasp; with it the pick lies inside
    ((asked, world),) = executed
    assert asked and np.all(world[:2] > low[:2]) and np.all(world[:2] < high[:2])
    assert task.result.grasps[0].rim
