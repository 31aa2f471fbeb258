"""Cloth hanging over a basket's outer wall, beyond the pile camera's view (|y| <= 0.64 m at
the rim; the outer walls lie at |y| = 0.72 m): with ``StoreConfig.wall_view`` the overhead
camera, moved over each basket, sees it on the wall's top and outside, and its part inside
the basket is grasped again."""

import dataclasses
import types

import mujoco
import numpy as np
import pytest
from store_items import ONE_ITEM, move_item

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_scene import WALL_VIEW_REACH, StoreScene


@pytest.fixture(scope="module")
def scene():
    with StoreScene(ONE_ITEM) as built:
        yield built


#: A segmentation that labels nothing (Felzenszwalb's table removal drops the segments that
#: touch the image's border, as the baskets' contents do): the pile's view proposes no area.
_BLIND = types.SimpleNamespace(
    segment=lambda rgb, depth: types.SimpleNamespace(labels=np.zeros(depth.shape, int))
)


def _task(scene, segmenter=None):
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask

    return _StoreTask(scene, segmenter, 1, StoreResult(items=1), None, None)


def _restore(scene, saved):
    scene.simulation.data.qpos[:] = saved
    mujoco.mj_forward(scene.simulation.model, scene.simulation.data)


def _over_outer_wall(scene):
    """Move the item flat 1 cm over the rim, its middle on the right basket's outer wall."""
    item = scene.pile.vertices()[0]
    low, high = scene.baskets["right"]
    target = np.array([(low[0] + high[0]) / 2.0, low[1], scene.rim_z + 0.01])
    return move_item(scene, target - [*item[:, :2].mean(axis=0), item[:, 2].min()])


def test_the_basket_view_sees_cloth_over_the_outer_wall_that_the_pile_view_does_not(scene):
    low, high = scene.baskets["right"]
    saved = _over_outer_wall(scene)
    try:
        pile_view = scene.view()
        view = scene.wall_view("right")
        other = scene.wall_view("left")
    finally:
        _restore(scene, saved)

    # the pile's camera sees none of it outside the wall; the basket view does
    def seen_y(shown):
        return shown.camera.depth_to_points(shown.depth)[shown.labels > 0][:, 1]

    assert seen_y(pile_view).min() > low[1] + 0.05
    assert seen_y(view).min() < low[1] - 0.01
    over = scene.over_walls(view.depth, view.camera, "right")
    assert over.sum() > 20
    assert not scene.over_walls(other.depth, other.camera, "left").any()
    parts = scene.wall_parts(view.depth, view.camera, "right")
    inside = parts.astype(bool) & scene.in_basket(view.depth, view.camera)
    assert inside.sum() > 20
    # the part inside lies within WALL_VIEW_REACH of the cloth over the walls (the quick
    # item, 0.37 m long, crosses the front and back walls too), basket_margin from them
    world = view.camera.depth_to_points(view.depth)
    points, hung = world[inside][:, :2], world[over][:, :2]
    gaps = np.linalg.norm(points[:, None] - hung[None], axis=-1).min(axis=1)
    assert gaps.max() <= WALL_VIEW_REACH + 1e-6
    margin = scene.config.basket_margin
    assert np.all(points >= low[:2] + margin - 1e-6) and np.all(points <= high[:2] - margin)
    # not the cloth on the outer wall's side of the basket's middle farther than that
    alone = scene.in_basket(view.depth, view.camera) & ~parts.astype(bool)
    assert alone.sum() > 20
    # the cloth over the wall shares its label (a carry lifts its hanging length)
    assert set(np.unique(parts[over])) - {0} <= set(np.unique(parts[inside]))


def test_cloth_alone_inside_gives_no_wall_part_and_cloth_on_a_wall_top_gives_one(scene):
    view = scene.wall_view("right")  # the item lies on the table between the baskets
    assert not scene.wall_parts(view.depth, view.camera, "right").any()
    world = view.camera.depth_to_points(view.depth)
    x, y, z = world[..., 0], world[..., 1], world[..., 2]
    low, high = scene.baskets["right"]
    wall = scene.workcell.basket.wall
    floor = (x > low[0] + wall) & (x < high[0] - wall) & (y > low[1] + wall) & (y < high[1] - wall)
    floor &= np.isclose(z, scene.table_top_z + wall, atol=1e-3)
    # cloth 2 cm deep over the whole floor: stored cloth, over no wall
    depth = view.depth.copy()
    depth[floor] -= 0.02
    assert scene.in_basket(depth, view.camera).sum() > 100
    assert not scene.over_walls(depth, view.camera, "right").any()
    assert not scene.wall_parts(depth, view.camera, "right").any()
    # and 6 mm of cloth on the outer wall's top, 0.1 m of it along x: that wall is hung over
    # (the wall's outer half: cloth 6 mm over it is seen along the ray, still over the wall)
    top = np.isclose(z, scene.rim_z, atol=1e-3) & (y < low[1] + wall / 2)
    top &= np.abs(x - 0.63) < 0.05
    assert top.sum() >= 4
    depth[top] -= 0.006
    parts = scene.wall_parts(depth, view.camera, "right")
    assert parts[top].all()
    shown = view.camera.depth_to_points(depth)
    inside = parts.astype(bool) & ~top
    assert inside.sum() > 10
    assert np.all(shown[inside][:, 1] < low[1] + scene.config.basket_margin + WALL_VIEW_REACH)
    assert not parts[floor & (y > low[1] + 0.15)].any(), "not the stored cloth farther in"


def test_an_item_over_the_outer_wall_is_grasped_again_only_with_wall_view(scene):
    from graphcloth.pipeline.results import EpisodeResult

    default = scene.config
    low, high = scene.baskets["right"]
    saved = _over_outer_wall(scene)
    executed = []
    results = {}
    try:
        for asked in (False, True):
            scene.config = dataclasses.replace(
                default, wall_view=asked, rest_cap_s=0.0, strategy="filter_chain",
                stored_share=1.0,
            )  # fmt: skip
            task = _task(scene, _BLIND)
            task._execute = lambda k, pick, *rest: executed.append(pick.world)
            episode = EpisodeResult("store", None)
            record = task.run_step(0, episode)
            assert (record is not None) == asked, episode.stopped
            if not asked:
                assert "seen over the baskets" not in episode.stopped
            results[asked] = task.result
    finally:
        _restore(scene, saved)
        scene.config = default
    (world,) = executed
    grasp = results[True].grasps[0]
    assert grasp.rim and grasp.wall_view
    assert results[True].to_json()["wall_view_grasps"] == 1
    # inside the right basket, by its outer wall, no nearer to it than basket_margin
    margin = default.basket_margin
    assert low[0] + margin - 0.005 < world[0] < high[0] - margin + 0.005
    assert low[1] + margin - 0.005 < world[1] < low[1] + WALL_VIEW_REACH + 0.01
    with pytest.raises(ValueError, match="wall_view"):
        StoreConfig(wall_view=1)


def test_a_failed_wall_grasp_is_not_tried_again_there(scene):
    from graphcloth.pipeline.results import EpisodeResult

    default = scene.config
    saved = _over_outer_wall(scene)
    picked = []
    try:
        scene.config = dataclasses.replace(
            default, wall_view=True, rest_cap_s=0.0, strategy="filter_chain", stored_share=1.0
        )
        task = _task(scene, _BLIND)

        def fail(k, pick, tip, heights, outcome, record):
            picked.append(np.array(pick.world))
            outcome.success = False

        task._execute = fail
        for k in range(2):
            task.run_step(k, EpisodeResult("store", None))
    finally:
        _restore(scene, saved)
        scene.config = default
    assert len(task.wall_failed) >= 1 and not task.failed
    if len(picked) == 2:
        assert np.hypot(*(picked[1][:2] - picked[0][:2])) > default.failed_radius - 0.005


def test_the_part_with_the_most_cloth_over_a_wall_is_grasped_first(scene):
    """Both baskets show cloth 6 mm over their outer wall's top with cloth inside along it;
    the basket whose wall shows more of it is planned on, whichever it is."""
    bare = {arm: scene.wall_view(arm) for arm in scene.baskets}
    wall = scene.workcell.basket.wall

    def covered(arm, length):
        view = bare[arm]
        x, y, z = np.moveaxis(view.camera.depth_to_points(view.depth), -1, 0)
        low, high = scene.baskets[arm]
        outer = y < low[1] + wall / 2 if arm == "right" else y > high[1] - wall / 2
        top = np.isclose(z, scene.rim_z, atol=1e-3) & outer & (np.abs(x - 0.63) < length / 2)
        inner = (x > low[0] + wall) & (x < high[0] - wall) & (y > low[1] + wall)
        inner &= (y < high[1] - wall) & np.isclose(z, scene.table_top_z + wall, atol=1e-3)
        depth = view.depth.copy()
        depth[inner] -= 0.02
        depth[top] -= 0.006
        return dataclasses.replace(view, depth=depth)

    chosen = {}
    shown = scene.wall_view
    try:
        for longer in scene.baskets:
            views = {arm: covered(arm, 0.2 if arm == longer else 0.06) for arm in scene.baskets}
            scene.wall_view = views.__getitem__
            task = _task(scene, _BLIND)
            floor_z = scene.table_top_z + wall + 0.024
            plan, _, area, view, why = task._wall_plan(floor_z, 20)
            assert plan is not None, why
            chosen[longer] = next(arm for arm in views if views[arm] is view)
            assert area.any() and len(np.unique(area[area > 0])) == 1
    finally:
        scene.wall_view = shown
    assert chosen == {"right": "right", "left": "left"}
