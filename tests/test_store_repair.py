"""The repair pick (``StoreConfig.wall_repair``): an item left hanging over a basket's wall,
which the pile's camera proposes nothing on, is found as a segment of the basket view over the
wall and grasped there, outside the basket first; carried over the wall into the basket."""

import dataclasses
import types

import mujoco
import numpy as np
import pytest
from store_items import ONE_ITEM, move_item

from graphcloth.pipeline.store_carry import CarryHeights
from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_repair import crossing_items, repair_heights, repair_parts
from graphcloth.pipeline.store_scene import OUTSIDE_MARGIN, StoreScene
from graphcloth.segment.felzenszwalb import FelzenszwalbSegmenter
from robots.checks import ArgumentValueError


class _BlindOverPile:
    """Labels nothing in the first picture of each step (the pile's view: Felzenszwalb's
    table removal dropped every segment there on the held-out piles' stops), Felzenszwalb's
    segments in the basket views after it."""

    def __init__(self) -> None:
        self.felzenszwalb, self.calls = FelzenszwalbSegmenter(), 0

    def segment(self, rgb, depth):
        self.calls += 1
        if self.calls == 1:
            return types.SimpleNamespace(labels=np.zeros(depth.shape, int))
        return self.felzenszwalb.segment(rgb)


def test_a_segment_over_a_wall_and_inside_or_beside_the_basket_is_an_item_hanging_over_it():
    labels = np.zeros((6, 8), int)
    labels[1:5, 0:4] = 1  # over the wall (column 3) and inside (columns 0-2)
    labels[1:5, 5:8] = 2  # beside the basket only, on the table
    labels[0, 0:3] = 3  # stored, dipping two pixels over the wall's top
    over = np.zeros(labels.shape, bool)
    over[:, 3] = True
    over[0, 1:3] = True
    inside = np.zeros(labels.shape, bool)
    inside[:, :3] = True
    outside = np.zeros(labels.shape, bool)
    outside[:, 5:] = True
    found = crossing_items(labels, over, inside, outside, min_over_px=2)
    assert [c.label for c in found] == [1]
    assert (found[0].over_px, found[0].inside_px, found[0].outside_px) == (4, 12, 0)
    # the one lying more outside first, though less of it is over the wall
    labels[1:5, 4] = 2
    over[1:4, 4] = True
    found = crossing_items(labels, over, inside, outside, min_over_px=2)
    assert [c.label for c in found] == [2, 1]
    assert found[0].over_px < found[1].over_px and found[0].share_out == 1.0
    parts = repair_parts(labels, found[0], over, inside, outside)
    assert [name for name, _ in parts] == ["outside", "adjoining"]
    assert np.array_equal(parts[0][1] > 0, (labels == 2) & outside)
    assert np.array_equal(parts[1][1] > 0, (labels == 1) & inside)
    # an item parted at the wall's edge: its part inside, a segment of its own, adjoins its
    # cloth over the wall more than the other segment inside does
    labels = np.zeros((8, 8), int)
    labels[:, 6:] = 1  # over the wall (column 6) and outside (7)
    labels[0:6, 3:6] = 2  # inside, along the wall
    labels[6:8, 3:6] = 3  # inside, along the wall's last two rows
    over = np.zeros(labels.shape, bool)
    over[:, 6] = True
    inside = np.zeros(labels.shape, bool)
    inside[:, :6] = True
    outside = np.zeros(labels.shape, bool)
    outside[:, 7] = True
    (crossing,) = crossing_items(labels, over, inside, outside, min_over_px=2)
    parts = dict(repair_parts(labels, crossing, over, inside, outside))
    assert list(parts) == ["outside", "adjoining"]
    assert np.array_equal(parts["adjoining"], np.where(labels == 2, 2, 0))
    with pytest.raises(ArgumentValueError, match="over must have shape"):
        crossing_items(labels, over[:3], inside, outside, min_over_px=2)
    with pytest.raises(ArgumentValueError, match="min_over_px"):
        crossing_items(labels, over, inside, outside, min_over_px=0)


def test_the_repair_carry_rises_by_the_hidden_drape_and_keeps_its_release():
    low = CarryHeights(hang=0.2, carry_z=0.05, release_z=-0.05)
    high = CarryHeights(hang=0.2, carry_z=0.40, release_z=0.1)
    raised = repair_heights(
        {"left": low, "right": high}, drape=0.12, rim_z=-0.03, clearance=0.06, highest_z=0.43
    )
    assert raised["left"].carry_z == pytest.approx(-0.03 + 0.2 + 0.12 + 0.06)
    assert raised["left"].release_z == low.release_z
    assert raised["right"].carry_z == pytest.approx(0.40)  # already higher
    capped = repair_heights({"left": low}, drape=0.5, rim_z=-0.03, clearance=0.06, highest_z=0.3)
    assert capped["left"].carry_z == pytest.approx(0.3)
    with pytest.raises(ArgumentValueError, match="drape"):
        repair_heights({"left": low}, drape=-0.1, rim_z=0.0, clearance=0.06, highest_z=0.4)


@pytest.fixture(scope="module")
def scene():
    with StoreScene(ONE_ITEM) as built:
        yield built


def _restore(scene, saved):
    scene.simulation.data.qpos[:] = saved
    scene.simulation.data.qvel[:] = 0.0
    mujoco.mj_forward(scene.simulation.model, scene.simulation.data)


def _over_wall(scene, arm, y_wall, lift=0.01):
    """Move the item flat ``lift`` m over the rim, its middle on the wall of ``arm``'s basket
    at world y ``y_wall``."""
    item = scene.pile.vertices()[0]
    low, high = scene.baskets[arm]
    target = np.array([(low[0] + high[0]) / 2.0, y_wall, scene.rim_z + lift])
    return move_item(scene, target - [*item[:, :2].mean(axis=0), item[:, 2].min()])


def _task(scene, segmenter):
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.storing import _StoreTask

    return _StoreTask(scene, segmenter, 1, StoreResult(items=1), None, None)


def test_an_item_over_the_outer_wall_is_grasped_outside_the_basket_only_with_wall_repair(scene):
    from graphcloth.pipeline.results import EpisodeResult

    default = scene.config
    low, high = scene.baskets["right"]
    saved = _over_wall(scene, "right", low[1])
    executed = []
    results = {}
    try:
        for asked in (False, True):
            scene.config = dataclasses.replace(
                default, wall_repair=asked, rest_cap_s=0.0, strategy="filter_chain",
                stored_share=1.0,
            )  # fmt: skip
            task = _task(scene, _BlindOverPile())
            task._execute = lambda k, pick, tip, heights, *rest: executed.append((pick, heights))
            episode = EpisodeResult("store", None)
            record = task.run_step(0, episode)
            assert (record is not None) == asked, episode.stopped
            if not asked:
                assert "repair picks" not in episode.stopped
            results[asked] = task.result
    finally:
        _restore(scene, saved)
        scene.config = default
    ((pick, heights),) = executed
    grasp = results[True].grasps[0]
    assert grasp.repair_part == "outside" and grasp.rim and not grasp.wall_view
    assert results[True].to_json()["repair_grasps"] == 1
    # on the table beyond the outer wall, the fingers clear of its face, along the basket
    world = np.asarray(pick.world)
    assert world[1] < low[1] - OUTSIDE_MARGIN + 0.005
    assert low[0] - 0.05 < world[0] < high[0] + 0.05
    # carried over the rim by the hang seen and the basket's height hidden down the wall
    right = heights["right"]
    drape = scene.workcell.basket.size[2]
    assert right.carry_z >= scene.rim_z + right.hang + drape + default.carry_clearance - 1e-9
    with pytest.raises(ValueError, match="wall_repair"):
        StoreConfig(wall_repair="yes")


def test_a_failed_repair_pick_is_not_tried_again_there(scene):
    from graphcloth.pipeline.results import EpisodeResult

    default = scene.config
    low, _ = scene.baskets["right"]
    saved = _over_wall(scene, "right", low[1])
    picked = []
    try:
        scene.config = dataclasses.replace(
            default, wall_repair=True, rest_cap_s=0.0, strategy="filter_chain",
            stored_share=1.0,
        )  # fmt: skip
        task = _task(scene, None)

        def fail(k, pick, tip, heights, outcome, record):
            picked.append((np.array(pick.world), outcome.repair_part))
            outcome.success = False

        task._execute = fail
        for k in range(2):
            task.segmenter = _BlindOverPile()
            task.run_step(k, EpisodeResult("store", None))
    finally:
        _restore(scene, saved)
        scene.config = default
    assert len(task.wall_failed) == len(picked) >= 1 and not task.failed
    if len(picked) == 2:
        assert np.hypot(*(picked[1][0][:2] - picked[0][0][:2])) > default.failed_radius - 0.005


def test_an_item_settled_over_the_pile_side_wall_is_carried_into_the_basket(scene):
    # one settled 1-item scene and one real grasp, carry and release (about a minute of CPU)
    from graphcloth.pipeline.results import EpisodeResult

    default = scene.config
    low, high = scene.baskets["right"]
    saved = _over_wall(scene, "right", high[1], lift=0.02)
    try:
        scene.config = dataclasses.replace(
            default, wall_repair=True, strategy="filter_chain", max_attempts=1
        )  # fmt: skip
        scene.pile.settle(scene.simulation, 1.5, min_seconds=0.5)
        share = scene.basket_shares()[0]
        assert 0.2 < share < default.stored_share, "the item hangs over the wall"
        task = _task(scene, _BlindOverPile())
        record = task.run_step(0, EpisodeResult("store", None))
        assert record is not None
        (grasp,) = task.result.grasps
        stored = scene.stored()[0]
    finally:
        _restore(scene, saved)
        scene.config = default
    assert grasp.repair_part is not None and grasp.held_items == [0]
    assert stored, (grasp.repair_part, grasp.carry, grasp.reason)
