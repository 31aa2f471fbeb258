"""The look at the held cloth right after the lift (``StoreConfig.hang_lift``): the carry's
height set from the hang seen over the pick, the rest of the carry planned from the lift's
end; and the looks that wait while the seen cloth still moves (``StoreConfig.hang_wait_s``)."""

from dataclasses import replace

import numpy as np
import pytest

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_hang import HANG_LIFT_RESTING, held_cloth, lift_carry_z, still
from robots.checks import ArgumentValueError

GRASP = np.array([0.65, 0.05, 0.20])


def test_the_held_cloth_is_what_hangs_under_the_fingers_over_the_floor():
    points = np.array(
        [[(0.66, 0.06, 0.0), (0.64, 0.0, 0.10), (0.65, 0.05, 0.19), (0.65, 0.40, 0.0),
          (0.60, 0.05, -0.12), (np.nan, np.nan, np.nan)]]
    )  # fmt: skip
    seen = held_cloth(points, GRASP, floor_z=-0.10)
    # the cloth's two points; not the fingers (1 cm under the frame), the table beyond the
    # radius, the pile under the floor, the invalid pixel
    assert seen.tolist() == [[0.66, 0.06, 0.0], [0.64, 0.0, 0.10]]
    assert held_cloth(points, GRASP, floor_z=0.05).tolist() == [[0.64, 0.0, 0.10]]
    with pytest.raises(ArgumentValueError, match="points"):
        held_cloth(points[0], GRASP, floor_z=0.0)


def test_cloth_is_still_where_its_lowest_point_and_centre_keep_within_a_centimetre():
    cloth = np.array([[0.6, 0.0, 0.0], [0.6, 0.0, 0.2], [0.7, 0.1, 0.1]])
    assert still(cloth, cloth + 0.004)
    # swung sideways: the lowest point's height kept, the centre moved 2 cm
    assert not still(cloth, cloth + [0.02, 0.0, 0.0])
    # the lower end rose 1.5 cm (the cloth swinging up), the centre 5 mm
    risen = cloth.copy()
    risen[0, 2] += 0.015
    assert not still(cloth, risen)
    # swung out of the view, or into it; nothing seen either time is still
    assert not still(cloth, np.zeros((0, 3)))
    assert not still(np.zeros((0, 3)), cloth)
    assert still(np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(ArgumentValueError, match="shape"):
        still(cloth[0], cloth)


def test_the_carry_height_is_set_from_the_hang_seen_over_the_pick():
    kwargs = dict(grasp_z=0.20, resting_z=-0.10, rim_z=-0.03, clearance=0.06, lowest_z=0.15,
                  highest_z=0.43)  # fmt: skip
    # 0.24 m seen hanging from 0.20 m: carried 0.06 m over the rim by that length
    carry_z, hang = lift_carry_z(-0.04, **kwargs)
    assert hang == pytest.approx(0.24)
    assert carry_z == pytest.approx(-0.03 + 0.24 + 0.06)
    # a short hang: no lower than the straight lift's least rise; a long one: the highest
    assert lift_carry_z(0.15, **kwargs) == (pytest.approx(0.15), pytest.approx(0.05))
    assert lift_carry_z(-0.25, **{**kwargs, "resting_z": -0.4}) == (0.43, pytest.approx(0.45))
    # the cloth still lying on the pile (its seen end at the pile), or nothing seen: it hangs
    # farther than seen, the carry goes to the highest
    assert lift_carry_z(-0.10 + HANG_LIFT_RESTING / 2, **kwargs) == (0.43, None)
    assert lift_carry_z(None, **kwargs) == (0.43, None)
    with pytest.raises(ArgumentValueError, match="lower end"):
        lift_carry_z(0.3, **kwargs)
    with pytest.raises(ArgumentValueError, match="lowest_z"):
        lift_carry_z(0.0, **{**kwargs, "lowest_z": 0.5})


def test_hang_lift_and_the_wait_need_the_hang_view():
    config = StoreConfig(hang_view=True, hang_lift=True, hang_wait_s=0.5)
    assert (config.hang_lift, config.hang_wait_s) == (True, 0.5)
    for bad in ({"hang_lift": True}, {"hang_wait_s": 0.3}):
        with pytest.raises(ArgumentValueError, match="hang_view"):
            StoreConfig(**bad)
    with pytest.raises(ArgumentValueError, match="hang_wait_s"):
        StoreConfig(hang_view=True, hang_wait_s=2.5)
    with pytest.raises(ArgumentValueError, match="hang_lift"):
        StoreConfig(hang_view=True, hang_lift=1)


def test_the_carry_goes_on_from_the_lift_at_the_height_set_there():
    from test_store_carry import _a_pick_and_its_carry, _right_arm_in_the_storage_workcell

    from graphcloth.pipeline.store_carry import carry_from_lift, lift_end_time, store_pick_place

    planner, top, release, start, carry = _right_arm_in_the_storage_workcell()
    pick, heights = _a_pick_and_its_carry(top)
    motion = store_pick_place(
        planner, pick, release, heights, start=start, carry=carry, rng=3, hold=True
    )

    def frame(q: np.ndarray) -> np.ndarray:
        return planner.robot.forward_kinematics(q)[:3, 3]

    # the straight lift ends over the pick at the carry height, at rest
    end = lift_end_time(motion.trajectory)
    (close,) = motion.trajectory.gripper_events
    assert close.time < end < motion.trajectory.duration
    up, rest = motion.trajectory.split(end)
    assert frame(up.positions[-1]) == pytest.approx([*pick[:2], heights.carry_z], abs=2e-3)
    assert np.all(up.velocities[-1] == 0.0)
    assert up.gripper_events == (close,) and rest.gripper_events == ()
    # the cloth seen hanging 0.1 m farther than estimated: 0.1 m higher from there
    for change in (0.1, -0.08):
        higher = replace(heights, carry_z=heights.carry_z + change)
        moved, over = carry_from_lift(
            planner, up.positions[-1], release, higher, carry=carry, rng=3
        )
        assert moved.positions[0] == pytest.approx(up.positions[-1])
        assert moved.gripper_events == ()
        assert frame(over) == pytest.approx([*release, higher.carry_z], abs=2e-3)
        assert over == pytest.approx(moved.positions[-1])
        path = np.array(
            [frame(moved.sample(t).positions) for t in np.linspace(0, moved.duration, 200)]
        )
        # over the pick it goes straight to the new height, and crosses the pile-side wall
        # (y -0.42 m) there
        rising = path[np.linalg.norm(path[:, :2] - pick[:2], axis=1) < 2e-3]
        assert rising[:, 2].max() == pytest.approx(max(higher.carry_z, heights.carry_z), abs=2e-3)
        crossing = path[np.abs(path[:, 1] + 0.42) < 0.05]
        assert len(crossing) and crossing[:, 2].min() > higher.carry_z - 0.05
    with pytest.raises(ArgumentValueError, match="straight"):
        carry_from_lift(
            planner, up.positions[-1], release, replace(heights, touch_z=heights.release_z),
            carry=carry,
        )  # fmt: skip
    with pytest.raises(ArgumentValueError, match="close"):
        lift_end_time(rest)


def test_the_shift_brings_the_seen_cloth_centre_under_the_fingers_within_reach():
    from graphcloth.pipeline.store_hang import HANG_CENTRE_REACH, centring_shift

    grasp = np.array([0.59, 0.57, 0.40])
    # the cloth hanging 3 cm behind the fingers in x and 2 cm outward in y: moved so
    cloth = np.array([[0.55, 0.59, 0.30], [0.57, 0.59, 0.20]])
    assert centring_shift(cloth, grasp) == pytest.approx([0.03, -0.02])
    # 8 cm behind and 5 cm aside (tuning pile 641): along that way, no farther than the reach
    far = centring_shift(cloth - [0.05, -0.03, 0.0], grasp)
    assert np.linalg.norm(far) == pytest.approx(HANG_CENTRE_REACH)
    assert far / np.linalg.norm(far) == pytest.approx(
        np.array([0.08, -0.05]) / np.hypot(0.08, 0.05)
    )
    # under a centimetre off, or nothing seen: no move
    assert np.all(centring_shift(cloth + [0.035, -0.025, 0.0], grasp) == 0.0)
    assert np.all(centring_shift(np.zeros((0, 3)), grasp) == 0.0)
    with pytest.raises(ArgumentValueError, match="shape"):
        centring_shift(cloth[0], grasp)


def test_the_pile_top_is_the_highest_cloth_near_the_pick_outside_the_baskets():
    from graphcloth.pipeline.store_carry import pile_top

    world = np.array(
        [[(0.65, 0.05, -0.08), (0.70, 0.10, -0.05), (0.65, 0.30, 0.0), (0.63, 0.44, -0.03),
          (np.nan, np.nan, np.nan)]]
    )  # fmt: skip
    baskets = [((0.48, 0.42, -0.14), (0.78, 0.72, -0.02))]
    pick = np.array([0.65, 0.25, -0.09])
    # the item 7 cm off (z -0.05) counts; the rim 19 cm off inside the basket does not
    assert pile_top(world, pick, 0.2, baskets) == pytest.approx(0.0)
    assert pile_top(world[:, [0, 1, 3]], pick, 0.2, baskets) == pytest.approx(-0.05)
    # nothing near: the pick's own height
    assert pile_top(world, pick + [0.0, -0.6, 0.0], 0.2, baskets) == pytest.approx(-0.09)


def test_a_release_can_move_level_before_it_lowers():
    from test_store_carry import _a_pick_and_its_carry, _right_arm_in_the_storage_workcell

    from graphcloth.pipeline.store_carry import release_motion, store_pick_place

    planner, top, release, start, carry = _right_arm_in_the_storage_workcell()
    pick, heights = _a_pick_and_its_carry(top)
    motion = store_pick_place(
        planner, pick, release, heights, start=start, carry=carry, rng=3, hold=True
    )
    q = motion.trajectory.positions[-1]

    def frame(t: float, trajectory) -> np.ndarray:
        return planner.robot.forward_kinematics(trajectory.sample(t).positions)[:3, 3]

    over = planner.robot.forward_kinematics(q)[:3, 3]
    down = release_motion(planner, q, 0.2, carry, shift=np.array([0.05, -0.03]))
    (opened,) = down.gripper_events
    assert frame(opened.time, down) == pytest.approx(over + [0.05, -0.03, -0.2], abs=2e-3)
    # level first: at the height over the basket until it is over the shifted point
    path = np.array([frame(t, down) for t in np.linspace(0.0, opened.time, 100)])
    level = path[path[:, 2] > over[2] - 1e-3]
    assert level[:, :2].max(axis=0)[0] == pytest.approx(over[0] + 0.05, abs=2e-3)
    # no shift: the straight release, the same motion
    assert release_motion(planner, q, 0.2, carry, shift=np.zeros(2)) == release_motion(
        planner, q, 0.2, carry
    )
    with pytest.raises(ArgumentValueError, match="shift"):
        release_motion(planner, q, 0.2, carry, shift=np.zeros(3))
