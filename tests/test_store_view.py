"""The storage task's widened overhead view (``StoreConfig.view_widening``): the same pixels
per metre, reaching over both baskets' outer walls, where cloth over an outer wall gets an area
on the rim that the plain view cuts at the image's side."""

import dataclasses

import mujoco
import numpy as np
import pytest
from test_store_scene import _moved

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_scene import StoreScene


@pytest.fixture(scope="module")
def scene():
    # a 1-item quick scene (about 10 s of CPU), its view 1.45 times as wide as the image size
    config = StoreConfig(
        items=1, edge_length=0.08, image_size=(160, 120), video_size=(32, 32), reach_x=None,
        view_widening=1.45,
    )  # fmt: skip
    with StoreScene(config) as built:
        yield built


def _plain_view(scene):
    """The view of the same overhead camera at the image size, unwidened."""
    from robots.pile_view import PileRenderer
    from robots.scene import OVERHEAD_CAMERA

    width, height = scene.config.image_size
    with PileRenderer(scene.simulation.model, height, width) as renderer:
        return renderer.render(scene.simulation.data, OVERHEAD_CAMERA, scene.pile)


def _onto(scene, target):
    """Move the scene's only item so that its (x, y) centre and lowest point are ``target``
    (its slide joints); returns the saved qpos."""
    item = scene.pile.vertices()[0]
    return _moved(scene, np.asarray(target) - [*item[:, :2].mean(axis=0), item[:, 2].min()])


def test_the_widened_view_keeps_the_scale_and_sees_the_outer_walls(scene):
    wide, plain = scene.view(), _plain_view(scene)
    assert scene.config.view_size == (232, 120)
    assert wide.rgb.shape == (120, 232, 3) and plain.rgb.shape == (120, 160, 3)
    assert wide.camera.focal == pytest.approx(plain.camera.focal)
    for view, sees in ((plain, False), (wide, True)):
        world = view.camera.depth_to_points(view.depth)
        tops = np.isclose(world[..., 2], scene.rim_z, atol=1e-3)
        # the outer walls' tops: 1 cm thick, at |y| 0.71-0.72 m
        outer = tops & (np.abs(world[..., 1]) > scene.baskets["left"][1][1] - 0.01)
        assert outer.any() == sees
        assert (outer & (world[..., 1] > 0)).any() == (outer & (world[..., 1] < 0)).any()


def test_cloth_over_an_outer_wall_gets_an_area_on_its_rim_in_the_widened_view(scene):
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask
    from graphcloth.segment.felzenszwalb import FelzenszwalbSegmenter

    low, high = scene.baskets["right"]
    # the item lying flat just above the rim, across the right basket's outer wall (y -0.72 m)
    saved = _onto(scene, [(low[0] + high[0]) / 2.0, low[1], scene.rim_z + 0.004])
    try:
        wide, plain = scene.view(), _plain_view(scene)
    finally:
        scene.simulation.data.qpos[:] = saved
        mujoco.mj_forward(scene.simulation.model, scene.simulation.data)
    task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
    segmenter = FelzenszwalbSegmenter()
    found = {}
    for name, view in (("plain", plain), ("wide", wide)):
        assert scene.on_rim(view.depth, view.camera)[view.labels > 0].any(), name
        labels = np.asarray(segmenter.segment(view.rgb, view.depth).labels)
        found[name] = task._areas(view, labels, rim=True) > 0
    # cut by the plain image's side, the item's segment is taken for the table
    assert not found["plain"].any()
    cloth = wide.labels > 0
    assert found["wide"].any() and cloth[found["wide"]].mean() > 0.9
    with pytest.raises(ValueError, match="view_widening"):
        dataclasses.replace(scene.config, view_widening=0.9)


def test_the_cloth_across_a_walls_top_is_grasped_from_the_rim_first_when_asked(scene):
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask

    view = scene.view()
    # a flat sheet 6 mm over the rim: the camera looks straight down, so it is seen at one depth
    sheet = view.camera.pose[2, 3] - (scene.rim_z + 0.006)
    world = view.camera.depth_to_points(np.full(view.depth.shape, sheet, dtype=np.float32))
    x, y = world[..., 0], world[..., 1]
    low, high = scene.baskets["right"]
    along = (x > low[0] + 0.08) & (x < high[0] - 0.08)
    # item 1 lies across the outer wall's top; item 2 is heaped inside along the pile-side
    # wall, within the rim band, off the wall's top (a stored item)
    across = along & (y > low[1] - 0.02) & (y < low[1] + 0.08)
    heaped = along & (y > high[1] - 0.035) & (y < high[1] - 0.018)
    assert across.sum() > 10 and heaped.sum() > 5
    depth = view.depth.copy()
    depth[across | heaped] = sheet
    labels = np.zeros(depth.shape, dtype=np.int32)
    labels[across], labels[heaped] = 1, 2
    covered = dataclasses.replace(view, depth=depth, labels=labels.astype(np.uint8))
    top = scene.on_wall_top(depth, view.camera)
    assert top[across].any() and not top[heaped].any()
    assert not scene.on_wall_top(view.depth, view.camera).any(), "the bare tops"
    default = scene.config
    found = {}
    try:
        for asked in (False, True):
            scene.config = dataclasses.replace(default, rim_across=asked)
            task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
            found[asked] = set(np.unique(task._areas(covered, labels, rim=True))) - {0}
            # with nothing across a wall's top, what is on the rim is taken as before
            alone = np.where(labels == 2, 2, 0)
            assert set(np.unique(task._areas(covered, alone, rim=True))) == {0, 2}
    finally:
        scene.config = default
    assert found == {False: {1, 2}, True: {1}}


def test_the_table_is_segmented_as_in_the_plain_view_and_the_rims_over_the_whole(scene):
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask
    from graphcloth.segment.felzenszwalb import FelzenszwalbSegmenter

    segmenter = FelzenszwalbSegmenter()
    wide, plain = scene.view(), _plain_view(scene)
    task = _StoreTask(scene, segmenter, 1, StoreResult(items=1), None, None)
    table, rims = task._labels(wide)
    first = (wide.rgb.shape[1] - plain.rgb.shape[1]) // 2
    middle = slice(first, first + plain.rgb.shape[1])
    assert not table[:, :first].any() and not table[:, middle.stop :].any()
    plain_labels = segmenter.segment(plain.rgb).labels
    np.testing.assert_array_equal(table[:, middle], plain_labels)
    np.testing.assert_array_equal(rims, segmenter.segment(wide.rgb).labels)
    # the table's areas are the plain view's, pixel for pixel
    np.testing.assert_array_equal(
        task._areas(wide, table)[:, middle], task._areas(plain, plain_labels)
    )
    # over the whole widened image the table's colour is the floor's: bare table is an area
    bare = (task._areas(wide, rims) > 0) & (wide.labels == 0)
    assert bare.sum() > 50
