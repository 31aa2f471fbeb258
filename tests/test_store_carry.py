"""The storage carry's heights: the hanging length seen in the overhead depth image, the
contents' top under the release, the transit over the rim by that length and the release
where it meets the contents."""

from dataclasses import replace

import numpy as np
import pytest

from graphcloth.pipeline.store_carry import (
    CarryHeights,
    carry_heights,
    carry_lifts,
    contents_top,
    hanging_length,
)
from robots.checks import ArgumentValueError


def _grid(z: float = 0.0) -> np.ndarray:
    """World points (40, 60, 3) of a 1 cm grid from (0, 0), all at height ``z``."""
    rows, cols = np.indices((40, 60))
    return np.stack([cols * 0.01, rows * 0.01, np.full(rows.shape, z)], axis=-1)


def test_the_hanging_length_is_the_farthest_seen_cloth_of_the_item():
    world = _grid()
    item = np.zeros((40, 60), dtype=bool)
    item[10:20, 10:40] = True  # 0.1-0.19 m by 0.1-0.39 m
    # grasped at one end, the far corner: (0.39, 0.19) from (0.1, 0.15)
    assert hanging_length(world, item, np.array([0.1, 0.15, 0.0])) == pytest.approx(
        np.hypot(0.29, 0.05)
    )
    # grasped in the middle it hangs about half as far
    middle = hanging_length(world, item, np.array([0.245, 0.145, 0.0]))
    assert middle == pytest.approx(np.hypot(0.145, 0.045), abs=1e-9)
    # invalid depth is no cloth
    world[10:20, 30:40] = np.nan
    assert hanging_length(world, item, np.array([0.1, 0.15, 0.0])) == pytest.approx(
        np.hypot(0.19, 0.05)
    )
    assert hanging_length(world, np.zeros((40, 60), dtype=bool), np.zeros(3)) == 0.0
    with pytest.raises(ArgumentValueError, match="shape"):
        hanging_length(world, item[:10], np.zeros(3))


def test_the_contents_top_is_the_highest_cloth_near_the_release_inside_the_box():
    world = _grid(0.01)  # a floor 1 cm up
    low, high = np.array([0.05, 0.05, 0.0]), np.array([0.45, 0.35, 0.12])
    xy = np.array([0.25, 0.2])
    assert contents_top(world, low, high, xy, 0.08) == pytest.approx(0.01)
    world[18:22, 23:27, 2] = 0.07  # a heap under the release
    world[2:4, 2:4, 2] = 0.11  # outside the box
    world[35:38, 40:44, 2] = 0.1  # inside, out of the radius
    assert contents_top(world, low, high, xy, 0.08) == pytest.approx(0.07)
    # nothing seen there: the floor of the box
    assert contents_top(world, low, high, np.array([2.0, 2.0]), 0.08) == pytest.approx(0.0)


def test_the_carry_clears_the_rim_by_the_hanging_length_and_lowers_onto_the_contents():
    common = dict(
        pick_z=0.05, rim_z=0.12, lift_height=0.25, clearance=0.06, lowest_release=0.04,
        highest_z=0.58,
    )  # fmt: skip
    long = carry_heights(0.2, contents_z=0.03, **common)
    assert long.carry_z == pytest.approx(0.12 + 0.2 + 0.06)
    # the hanging length meets the contents: let go 20 cm over them, above the rim
    assert long.release_z == pytest.approx(0.23)
    # a short item: at least the lift over the pick, let go low in the basket
    short = carry_heights(0.05, contents_z=0.03, **common)
    assert short.carry_z == pytest.approx(0.05 + 0.25)
    assert short.release_z == pytest.approx(0.08)
    assert carry_heights(0.01, contents_z=0.03, **common).release_z == pytest.approx(0.07)
    # a very long one: no higher than the arms reach, and the lowering still 5 cm long
    huge = carry_heights(0.6, contents_z=0.03, **common)
    assert huge.carry_z == pytest.approx(0.58)
    assert huge.release_z == pytest.approx(0.53)
    assert set(huge.to_json()) == {"hang", "carry_z", "release_z"}
    with pytest.raises(ArgumentValueError, match="hang"):
        carry_heights(-0.1, contents_z=0.03, **common)


def _right_arm_in_the_storage_workcell():
    """The right arm's planner in the storage workcell, the table top (m), the right basket's
    release point (x, y) 4 cm towards its back wall, the parked start and the storage carry."""
    from graphcloth.pipeline.workcell import STORAGE_BASKETS, storage_workcell
    from planners.motion import Carry, MotionPlanner
    from robots.baxter import PARKED_POSE, load_baxter
    from robots.scene import workcell_obstacles

    workcell = storage_workcell((160, 120))
    planner = MotionPlanner(load_baxter("right").add_obstacles(workcell_obstacles(workcell)))
    release = np.array(STORAGE_BASKETS["right"]) + [-0.04, 0.0]
    start = np.array(PARKED_POSE["right"])
    return (
        planner,
        workcell.table.top_z,
        release,
        start,
        Carry("transit", speed=0.2, acceleration=0.5),
    )


def _a_pick_and_its_carry(top: float):
    """A pick (world, m) on the table of top ``top`` where the right arm's straight lift from
    the IK solution clears the head (nearer the middle the elbow meets it; the episode then
    turns the gripper or takes the other arm), and its carry heights."""
    pick = np.array([0.75, -0.15, top + 0.04])
    heights = carry_heights(
        0.22, pick_z=pick[2], rim_z=top + 0.12, contents_z=top + 0.01, lift_height=0.25,
        clearance=0.06, lowest_release=0.04, highest_z=top + 0.58,
    )  # fmt: skip
    return pick, heights


def test_the_planned_carry_rises_to_its_height_and_lets_go_at_the_release():
    from graphcloth.pipeline.store_carry import store_pick_place
    from planners.motion import Carry

    planner, top, release, start, carry = _right_arm_in_the_storage_workcell()
    pick, heights = _a_pick_and_its_carry(top)
    assert heights.carry_z == pytest.approx(top + 0.4)
    motion = store_pick_place(planner, pick, release, heights, start=start, carry=carry, rng=3)
    trajectory = motion.trajectory
    close, opened = (event.time for event in trajectory.gripper_events)
    assert [e.action for e in trajectory.gripper_events] == ["close", "open"]

    def frame(t: float) -> np.ndarray:
        return planner.robot.forward_kinematics(trajectory.sample(t).positions)[:3, 3]

    assert frame(close) == pytest.approx(pick, abs=2e-3)
    assert frame(opened) == pytest.approx([*release, heights.release_z], abs=2e-3)
    held = np.array([frame(t) for t in np.linspace(close, opened, 200)])
    # straight up to the carry height before it leaves the pick, no higher than asked
    assert held[:, 2].max() == pytest.approx(heights.carry_z, abs=0.02)
    rising = held[np.linalg.norm(held[:, :2] - pick[:2], axis=1) < 2e-3]
    assert rising[:, 2].max() == pytest.approx(heights.carry_z, abs=2e-3)
    # over the basket's pile-side wall (y -0.42 m) the grasp frame is at the carry height
    crossing = held[np.abs(held[:, 1] + 0.42) < 0.05]
    assert len(crossing) and crossing[:, 2].min() > heights.carry_z - 0.05
    # a carry under the pick, or a release over the carry, is refused before any planning
    for low, release_z in ((pick[2] - 0.01, pick[2] - 0.05), (top + 0.4, top + 0.45)):
        with pytest.raises(ArgumentValueError, match="carry heights"):
            store_pick_place(
                planner, pick, release, CarryHeights(0.1, low, release_z),
                start=start, carry=Carry("transit"),
            )  # fmt: skip


def test_a_held_carry_stops_over_the_release_and_its_release_lowers_then_opens():
    from graphcloth.pipeline.store_carry import release_motion, store_pick_place

    planner, top, release, start, carry = _right_arm_in_the_storage_workcell()
    pick, heights = _a_pick_and_its_carry(top)
    motion = store_pick_place(
        planner, pick, release, heights, start=start, carry=carry, rng=3, hold=True
    )
    trajectory = motion.trajectory
    assert [e.action for e in trajectory.gripper_events] == ["close"]
    end = planner.robot.forward_kinematics(trajectory.positions[-1])[:3, 3]
    assert end == pytest.approx([*release, heights.carry_z], abs=2e-3)
    assert motion.place_q == pytest.approx(trajectory.positions[-1])
    # the same motion as the whole carry's up to there
    whole = store_pick_place(planner, pick, release, heights, start=start, carry=carry, rng=3)
    assert trajectory.duration < whole.trajectory.gripper_events[1].time
    down = release_motion(planner, trajectory.positions[-1], 0.2, carry)
    (opened,) = down.gripper_events
    assert opened.action == "open"

    def frame(t: float) -> np.ndarray:
        return planner.robot.forward_kinematics(down.sample(t).positions)[:3, 3]

    assert frame(opened.time) == pytest.approx(end - [0.0, 0.0, 0.2], abs=2e-3)
    assert frame(down.duration) == pytest.approx(end - [0.0, 0.0, 0.1], abs=2e-3)
    # no lowering: it opens where it is
    assert release_motion(planner, trajectory.positions[-1], 0.0, carry).gripper_events[0].time == 0
    with pytest.raises(ArgumentValueError, match="sweep"):
        store_pick_place(
            planner, pick, release, replace(heights, touch_z=heights.release_z + 0.05),
            start=start, carry=carry, sweep=np.array([0.05, 0.0]), hold=True,
        )  # fmt: skip
    with pytest.raises(ArgumentValueError, match="drop"):
        release_motion(planner, trajectory.positions[-1], -0.1, carry)


def test_a_carry_tries_its_straight_lift_then_a_lower_one():
    heights = CarryHeights(0.33, carry_z=0.51, release_z=0.35)
    tall, low = carry_lifts(heights, pick_z=0.06, lift_height=0.25)
    assert tall is heights
    assert low.lift_z == pytest.approx(0.31)
    assert (low.carry_z, low.release_z) == (heights.carry_z, heights.release_z)
    assert low.to_json()["lift_z"] == pytest.approx(0.31)
    # a carry no taller than the lower lift has nothing to fall back on; the fixed carry none
    assert carry_lifts(heights, pick_z=0.3, lift_height=0.25) == [heights]
    assert carry_lifts(None, pick_z=0.06, lift_height=0.25) == [None]
    with pytest.raises(ArgumentValueError, match="lift_height"):
        carry_lifts(heights, pick_z=0.06, lift_height=0.0)


def test_where_the_straight_lift_finds_no_motion_the_lower_one_rises_over_the_pick():
    from graphcloth.pipeline.store_carry import store_pick_place, top_down
    from planners.motion import MotionPlanningError

    planner, top, release, start, carry = _right_arm_in_the_storage_workcell()
    # a pile 6 cm high, an item reaching 33 cm: a 45 cm straight lift with the gripper at
    # yaw 0 leaves IK 44 cm up (free yaw, the elbow meets the head 20 cm up)
    pick = np.array([0.6, -0.05, top + 0.06])
    heights = carry_heights(
        0.33, pick_z=pick[2], rim_z=top + 0.12, contents_z=top + 0.01, lift_height=0.25,
        clearance=0.06, lowest_release=0.04, highest_z=top + 0.58,
    )  # fmt: skip
    tall, low = carry_lifts(heights, pick_z=pick[2], lift_height=0.25)
    with pytest.raises(MotionPlanningError):
        store_pick_place(planner, top_down(pick, 0.0), release, tall, start=start, carry=carry)
    motion = store_pick_place(
        planner, top_down(pick, 0.0), release, low, start=start, carry=carry, rng=1
    )
    trajectory = motion.trajectory

    def frame(q: np.ndarray) -> np.ndarray:
        return planner.robot.forward_kinematics(q)[:3, 3]

    # straight up to the lower lift's end, then the rest of the rise over the pick
    to_pick, rise, transit = motion.transits
    assert frame(rise.path[0]) == pytest.approx([*pick[:2], low.lift_z], abs=2e-3)
    assert frame(rise.path[-1]) == pytest.approx([*pick[:2], heights.carry_z], abs=2e-3)
    close, opened = (event.time for event in trajectory.gripper_events)
    assert frame(trajectory.sample(opened).positions) == pytest.approx(
        [*release, heights.release_z], abs=2e-3
    )
    # so the held cloth crosses the basket's pile-side wall (y -0.42 m) at the carry height
    held = np.array(
        [frame(trajectory.sample(t).positions) for t in np.linspace(close, opened, 200)]
    )
    crossing = held[np.abs(held[:, 1] + 0.42) < 0.05]
    assert len(crossing) and crossing[:, 2].min() > heights.carry_z - 0.05


def test_a_sweeping_release_touches_down_then_lays_the_cloth_along_the_sweep():
    from graphcloth.pipeline.store_carry import store_pick_place

    common = dict(
        pick_z=0.05, rim_z=0.12, lift_height=0.25, clearance=0.06, lowest_release=0.04,
        highest_z=0.58,
    )  # fmt: skip
    straight = carry_heights(0.2, contents_z=0.03, **common)
    swept = carry_heights(0.2, contents_z=0.03, sweep=True, **common)
    # straight down to where the hanging length meets the contents, then down to the
    # clearance over them along the sweep
    assert swept.touch_z == pytest.approx(straight.release_z)
    assert swept.release_z == pytest.approx(0.07) and swept.carry_z == straight.carry_z
    assert swept.to_json()["touch_z"] == pytest.approx(0.23)
    assert "touch_z" not in straight.to_json()

    planner, top, release, start, carry = _right_arm_in_the_storage_workcell()
    pick = np.array([0.75, -0.15, top + 0.04])
    heights = carry_heights(
        0.22, pick_z=pick[2], rim_z=top + 0.12, contents_z=top + 0.01, lift_height=0.25,
        clearance=0.06, lowest_release=0.04, highest_z=top + 0.58, sweep=True,
    )  # fmt: skip
    sweep = np.array([0.1, -0.06])
    motion = store_pick_place(
        planner, pick, release, heights, start=start, carry=carry, rng=3, sweep=sweep
    )
    trajectory = motion.trajectory
    close, opened = (event.time for event in trajectory.gripper_events)

    def frame(t: float) -> np.ndarray:
        return planner.robot.forward_kinematics(trajectory.sample(t).positions)[:3, 3]

    assert frame(opened) == pytest.approx([*release, heights.release_z], abs=2e-3)
    held = np.array([frame(t) for t in np.linspace(close, opened, 400)])
    # over the sweep's start the frame goes down to the touch height, no lower
    over_start = np.linalg.norm(held[:, :2] - (release - sweep), axis=1) < 2e-3
    assert held[over_start, 2].min() == pytest.approx(heights.touch_z, abs=3e-3)
    # then down and sideways together: under the touch height the frame is on the line
    after = held[np.flatnonzero(over_start)[-1] :]
    laying = after[after[:, 2] < heights.touch_z - 5e-3]
    along = (laying[:, 2] - heights.touch_z) / (heights.release_z - heights.touch_z)
    expected = release - sweep + along[:, None] * sweep
    assert np.abs(laying[:, :2] - expected).max() < 3e-3
    assert np.ptp(along) > 0.8
    with pytest.raises(ArgumentValueError, match="touch_z"):
        store_pick_place(
            planner, pick, release, replace(heights, touch_z=None), start=start,
            carry=carry, sweep=sweep,
        )  # fmt: skip
