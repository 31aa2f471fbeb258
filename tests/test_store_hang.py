"""The held cloth's hanging length seen over the basket (``StoreConfig.hang_view``): the lowest
cloth under the fingers in the hang view's depth image, and the release it sets."""

import dataclasses

import mujoco
import numpy as np
import pytest

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_hang import (
    HANG_VIEW_FINGERS,
    HANG_VIEW_GAP,
    hanging_bottom,
    seen_release_z,
)

GRASP = np.array([0.59, 0.57, 0.40])


def _points(*xyz):
    """A (1, N, 3) image of world points, with one invalid pixel."""
    return np.array([[*xyz, (np.nan, np.nan, np.nan)]], dtype=float)


def test_the_lowest_cloth_under_the_fingers_is_found_and_the_rest_left_out():
    points = _points(
        (0.60, 0.58, 0.20),  # the held cloth's lower end
        (0.58, 0.50, 0.30),  # the held cloth higher up
        (0.59, 0.57, GRASP[2] - HANG_VIEW_FINGERS / 2),  # the fingers
        (0.59, 0.90, 0.05),  # beyond the radius: the table, other cloth
        (0.62, 0.55, -0.02),  # the basket's rim and contents, under the floor
    )
    assert hanging_bottom(points, GRASP, floor_z=0.0) == pytest.approx(0.20)
    # what hangs lower than the floor only is not seen
    assert hanging_bottom(points, GRASP, floor_z=0.35) is None
    assert hanging_bottom(points[:, 2:3], GRASP, floor_z=0.0) is None
    with pytest.raises(ValueError, match="points"):
        hanging_bottom(points[0], GRASP, floor_z=0.0)
    with pytest.raises(ValueError, match="grasp"):
        hanging_bottom(points, GRASP[:2], floor_z=0.0)


def test_the_seen_lower_end_is_set_down_over_the_contents():
    # 0.18 m hanging from 0.40 m over contents at -0.10 m: opened at -0.10 + 0.18 + the gap
    z, hang = seen_release_z(
        0.22, grasp_z=0.40, contents_z=-0.10, lowest_release=0.04, planned_z=0.35
    )
    assert hang == pytest.approx(0.18)
    assert z == pytest.approx(-0.10 + 0.18 + HANG_VIEW_GAP)
    # a short hang: the fingers stay lowest_release over the contents
    z, _ = seen_release_z(0.39, grasp_z=0.40, contents_z=-0.10, lowest_release=0.04, planned_z=0.3)
    assert z == pytest.approx(-0.06)
    # a hang longer than the way down: no higher than the grasp frame is now
    z, _ = seen_release_z(-0.2, grasp_z=0.40, contents_z=0.0, lowest_release=0.04, planned_z=0.3)
    assert z == pytest.approx(0.40)
    # nothing seen: the planned release
    assert seen_release_z(
        None, grasp_z=0.40, contents_z=0.0, lowest_release=0.04, planned_z=0.3
    ) == (0.3, None)
    with pytest.raises(ValueError, match="lower end"):
        seen_release_z(0.5, grasp_z=0.40, contents_z=0.0, lowest_release=0.04, planned_z=0.3)


def test_hang_view_needs_the_straight_hanging_lowering():
    assert StoreConfig(hang_view=True).hang_view
    with pytest.raises(ValueError, match="hang_view"):
        StoreConfig(hang_view=True, carry="fixed", timing="stop")
    with pytest.raises(ValueError, match="hang_view"):
        StoreConfig(hang_view=True, release_sweep=(0.05, 0.0))
    with pytest.raises(ValueError, match="hang_view"):
        StoreConfig(hang_view=1)


@pytest.fixture(scope="module")
def scene():
    from store_items import ONE_ITEM

    from graphcloth.pipeline.store_scene import StoreScene

    with StoreScene(ONE_ITEM) as built:
        yield built


def _arm_over_basket(scene, arm):
    """Put ``arm`` (by IK, top-down) with its grasp frame 0.3 m over its basket's release
    point; return the qpos from before."""
    from robots.baxter import arm_joint_names

    saved = scene.simulation.data.qpos.copy()
    planner = scene.planner(arm)
    target = np.array([*scene.release_xy(arm), scene.rim_z + 0.3])
    q = planner.solve_ik(target, q0=scene.arm_q(arm), rng=0)
    names = list(scene.simulation.joint_names)
    full = scene.simulation.joint_positions()
    for name, value in zip(arm_joint_names(arm), q, strict=True):
        full[names.index(name)] = value
    scene.simulation.set_joint_positions(full)
    mujoco.mj_forward(scene.simulation.model, scene.simulation.data)
    return saved


def _hang_under(scene, arm, top, hang):
    """Set the item's vertices into a vertical sheet under ``arm``'s grasp frame, its top edge
    ``top`` (m) under it and ``hang`` (m) long, facing the hang view (its length along the
    table's x hangs down); return its lowest vertex z."""
    model, data = scene.simulation.model, scene.simulation.data
    grasp = scene.grasp_site(arm)[:3, 3]
    flat = scene.pile.vertices()[0]
    down = (flat[:, 0] - flat[:, 0].min()) / np.ptp(flat[:, 0])
    target = np.column_stack(
        [
            np.full(len(flat), grasp[0]),
            grasp[1] + flat[:, 1] - flat[:, 1].mean(),
            grasp[2] - top - hang * down,
        ]
    )
    shift = target - flat
    for vertex, body in enumerate(scene.pile.clothes[0].body_ids):
        first = model.body_jntadr[body]
        for joint in range(first, first + model.body_jntnum[body]):
            axis = int(np.flatnonzero(np.isclose(model.jnt_axis[joint], 1.0))[0])
            data.qpos[model.jnt_qposadr[joint]] += shift[vertex, axis]
    mujoco.mj_forward(model, data)
    return float(target[:, 2].min())


def test_the_hang_view_sees_how_far_the_cloth_hangs_under_the_fingers(scene):
    floor = scene.rim_z + 0.01
    pile_camera = scene.view().camera.pose
    saved = _arm_over_basket(scene, "left")
    try:
        grasp = scene.grasp_site("left")[:3, 3]
        view = scene.hang_view("left")
        # level, in front of the grasp frame, looking back along world -x
        middle = (grasp[2] + scene.rim_z) / 2
        assert view.camera.pose[:3, 3] == pytest.approx([grasp[0] + 0.8, grasp[1], middle])
        # the item lies on the table: nothing hangs under the gripper
        assert hanging_bottom(view.camera.depth_to_points(view.depth), grasp, floor) is None
        lowest = _hang_under(scene, "left", 0.03, 0.15)
        assert lowest == pytest.approx(grasp[2] - 0.18)
        view = scene.hang_view("left")
        bottom = hanging_bottom(view.camera.depth_to_points(view.depth), grasp, floor)
        # within about two of the view's pixels (8 mm each at 0.8 m) and the cloth's radius
        assert bottom == pytest.approx(lowest, abs=0.02)
        # the parked right arm has nothing under its fingers
        other = scene.hang_view("right")
        right = scene.grasp_site("right")[:3, 3]
        assert hanging_bottom(other.camera.depth_to_points(other.depth), right, floor) is None
    finally:
        scene.simulation.data.qpos[:] = saved
        mujoco.mj_forward(scene.simulation.model, scene.simulation.data)
    # the camera was put back
    assert np.allclose(scene.view().camera.pose, pile_camera)


def test_a_grasp_with_the_hang_view_sets_the_cloth_down_by_the_length_seen():
    import dataclasses

    from store_items import ONE_ITEM

    from graphcloth.pipeline.results import EpisodeResult
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.pipeline.storing import _StoreTask

    config = dataclasses.replace(
        ONE_ITEM, hang_view=True, strategy="filter_chain", segmentation="oracle"
    )
    with StoreScene(config) as scene:
        task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
        assert task.run_step(0, EpisodeResult("store", None)) is not None
        (grasp,) = task.result.grasps
    carry = grasp.carry
    # the length seen is the length hung (the simulation's record at the open)
    assert carry["seen_hang"] == pytest.approx(grasp.hung_m, abs=0.02)
    assert carry["release_z"] == pytest.approx(
        carry["contents_z"] + carry["seen_hang"] + HANG_VIEW_GAP, abs=1e-3
    )
    # lower than the estimate from the pile's depth image would have let go
    assert carry["release_z"] < min(carry["contents_z"] + carry["hang"], carry["carry_z"] - 0.05)
    assert grasp.stored_items == [0]
    low, high = grasp.held_box_m[:2], grasp.held_box_m[2:]
    assert np.all(np.less(low, high))


def test_a_grasp_looking_after_the_lift_carries_at_the_hang_seen_there():
    import dataclasses

    from store_items import ONE_ITEM

    from graphcloth.pipeline.results import EpisodeResult
    from graphcloth.pipeline.store_results import StoreResult
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.pipeline.storing import _StoreTask

    config = dataclasses.replace(
        ONE_ITEM, hang_view=True, hang_lift=True, hang_wait_s=0.5, strategy="filter_chain",
        segmentation="oracle",
    )  # fmt: skip
    with StoreScene(config) as scene:
        task = _StoreTask(scene, None, 1, StoreResult(items=1), None, None)
        assert task.run_step(0, EpisodeResult("store", None)) is not None
        (grasp,) = task.result.grasps
        rim_z = scene.rim_z
    carry = grasp.carry
    # seen over the pick as over the basket, and as hung at the open
    assert carry["lift_hang"] == pytest.approx(grasp.hung_m, abs=0.02)
    assert carry["seen_hang"] == pytest.approx(grasp.hung_m, abs=0.02)
    # carried by the length seen over the rim, not by the estimate from the pile's image
    assert carry["carry_z"] == pytest.approx(rim_z + carry["lift_hang"] + 0.06, abs=1e-3)
    assert abs(carry["carry_z"] - (rim_z + carry["hang"] + 0.06)) > 0.01
    assert grasp.stored_items == [0]


def test_the_look_waits_while_the_seen_cloth_moves(scene):
    from graphcloth.pipeline.store_grasp import _look
    from graphcloth.pipeline.store_hang import HANG_WAIT_STEP

    data = scene.simulation.data
    floor = scene.rim_z + 0.01
    config = scene.config
    saved = _arm_over_basket(scene, "left")
    velocities = data.qvel.copy()
    joints = scene.planner("left").robot.joint_names
    try:
        scene.config = dataclasses.replace(config, hang_view=True, hang_wait_s=0.5)
        q = scene.arm_q("left")
        # nothing under the gripper: still at the second look, one step on
        began = data.time
        assert len(_look(scene, "left", floor, q, joints, None)) == 0
        assert data.time - began == pytest.approx(HANG_WAIT_STEP, abs=0.01)
        # a sheet let go of under it falls: looked at again until it lies still (out of the
        # view under the floor), several steps on, no longer than the wait
        _hang_under(scene, "left", 0.03, 0.15)
        began = data.time
        _look(scene, "left", floor, q, joints, None)
        assert 2 * HANG_WAIT_STEP - 0.01 < data.time - began <= 0.5 + 0.01
        # with no wait: one look, no time
        scene.config = config
        began = data.time
        _look(scene, "left", floor, q, joints, None)
        assert data.time == began
    finally:
        scene.config = config
        data.qpos[:] = saved
        data.qvel[:] = velocities
        mujoco.mj_forward(scene.simulation.model, data)
