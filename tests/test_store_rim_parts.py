"""Cloth over a basket's wall that the segmentation gives no area (Felzenszwalb's table removal
drops every segment touching the image's border, as the baskets' contents do): with
``StoreConfig.rim_parts`` its connected parts near the walls are areas of their own, and the
one seen on a rim is grasped again from inside the basket."""

import dataclasses
import types
from dataclasses import replace

import mujoco
import numpy as np
import pytest
from store_items import ONE_ITEM, move_item

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_scene import RIM_PARTS_REACH, StoreScene


@pytest.fixture(scope="module")
def scene():
    with StoreScene(ONE_ITEM) as built:
        yield built


def _task(scene, segmenter=None):
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask

    return _StoreTask(scene, segmenter, 1, StoreResult(items=1), None, None)


def test_unlabelled_cloth_over_a_wall_gets_a_rim_area_near_the_walls_only(scene):
    view = scene.view()
    world = view.camera.depth_to_points(view.depth)
    x, y, z = world[..., 0], world[..., 1], world[..., 2]
    low, high = scene.baskets["right"]
    floor = (x > low[0]) & (x < high[0]) & (y > low[1]) & (y < high[1])
    floor &= np.isclose(z, scene.table_top_z + scene.workcell.basket.wall, atol=1e-3)
    # an item over the pile-side wall (6 mm on its top) lying 2 cm deep inside along it, and
    # a second one alone by the outer wall; the segmentation gives neither an area
    wall = np.isclose(z, scene.rim_z, atol=1e-3) & (y > high[1] - 0.03) & (x > low[0])
    inner = floor & (y > high[1] - 0.16)
    alone = floor & (y < low[1] + 0.12)
    depth = view.depth.copy()
    depth[wall] -= 0.006
    depth[inner | alone] -= 0.02
    covered = replace(view, depth=depth)
    none = np.zeros(depth.shape, dtype=np.int32)
    task = _task(scene)
    assert not task._areas(covered, none, rim=True).any(), "no labels, no rim area"
    parts = task._rim_parts(covered, none)
    rim = task._areas(covered, parts, rim=True)
    assert rim[wall].all()
    # its part inside the basket, joined to the rim, is grasped from
    joined = np.isin(rim, np.unique(rim[wall])) & inner & ~wall
    assert joined.sum() > 20
    assert not rim[alone].any(), "the item inside alone (no cloth on a rim) is left"
    # none of the basket's middle, farther than RIM_PARTS_REACH from every wall
    shown = view.camera.depth_to_points(depth)
    middle = np.all(
        (shown[..., :2] > low[:2] + RIM_PARTS_REACH)
        & (shown[..., :2] < high[:2] - RIM_PARTS_REACH),
        axis=-1,
    )
    assert (inner & middle).any() and not rim[inner & middle].any()
    # what the segmentation labels keeps its label
    labelled = np.where(wall, 3, 0).astype(np.int32)
    kept = task._rim_parts(covered, labelled)
    assert (kept[wall] == 3).all() and (kept[inner & ~wall] > 3).any()


def test_an_item_over_a_wall_without_an_area_is_grasped_again_only_with_rim_parts(scene):
    from graphcloth.pipeline.results import EpisodeResult

    default = scene.config
    item = scene.pile.vertices()[0]
    low, high = scene.baskets["right"]
    # the item flat 1 cm over the rim, across the right basket's pile-side wall
    target = np.array([(low[0] + high[0]) / 2.0, high[1], scene.rim_z + 0.01])
    saved = move_item(scene, target - [*item[:, :2].mean(axis=0), item[:, 2].min()])
    blind = types.SimpleNamespace(
        segment=lambda rgb, depth: types.SimpleNamespace(labels=np.zeros(depth.shape, int))
    )
    # the renderer's labels off the table: the item gets an area on the rim, none on the table
    shown = scene.view()
    off_table = np.where(scene.on_table(shown.depth, shown.camera), 0, shown.labels)
    on_rim = types.SimpleNamespace(
        segment=lambda rgb, depth: types.SimpleNamespace(labels=off_table.astype(int))
    )
    executed = []
    seen = {}
    try:
        for asked, segmenter in ((False, blind), (True, blind), (True, on_rim)):
            scene.config = dataclasses.replace(
                default, rim_parts=asked, rest_cap_s=0.0, strategy="filter_chain",
                stored_share=1.0,
            )  # fmt: skip
            task = _task(scene, segmenter)
            task._execute = lambda k, pick, *rest, asked=asked: executed.append((asked, pick.world))
            episode = EpisodeResult("store", None)
            record = task.run_step(0, episode)
            assert (record is not None) == asked, episode.stopped
            seen[segmenter is on_rim] = task.result
    finally:
        mujoco.mj_forward(scene.simulation.model, scene.simulation.data)
        scene.simulation.data.qpos[:] = saved
        mujoco.mj_forward(scene.simulation.model, scene.simulation.data)
        scene.config = default
    (asked, world), _ = executed
    blinded = seen[False]
    assert asked and blinded.grasps[0].rim and blinded.grasps[0].rim_part
    assert blinded.to_json()["rim_part_grasps"] == 1
    # where the segmentation's areas give a rim grasp, the option does not act: the defaults'
    assert seen[True].grasps[0].rim and not seen[True].grasps[0].rim_part
    assert seen[True].to_json()["rim_part_grasps"] == 0
    margin = default.basket_margin
    assert np.all(world[:2] > low[:2] + margin - 0.005) and np.all(
        world[:2] < high[:2] - margin + 0.005
    )
    with pytest.raises(ValueError, match="rim_parts"):
        StoreConfig(rim_parts=1)
