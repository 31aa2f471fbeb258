"""The bin-picking drag check on hand-made height maps: a box whose cloth is seen lower after
the lift is dragged, one covered by the arm or left in place is not, the grasped box is not
judged."""

import numpy as np
import pytest

from graphcloth.pipeline.bin_drag import drag_check
from robots.checks import ArgumentValueError

SHAPE = (40, 60)


def _boxes():
    """Three boxes side by side, their cloth 5 cm above a floor at 0."""
    parts = [np.zeros(SHAPE, dtype=bool) for _ in range(3)]
    for k, part in enumerate(parts):
        part[5:35, 20 * k + 2 : 20 * k + 18] = True
    before = np.zeros(SHAPE)
    for part in parts:
        before[part] = 0.05
    return before, parts


def test_a_box_whose_cloth_went_away_is_dragged_and_the_grasped_one_is_not_judged():
    before, parts = _boxes()
    after = before.copy()
    after[parts[0]] = 0.0  # the grasped item came up
    after[parts[2]] = 0.0  # so did the item of box 2
    check = drag_check(before, after, parts, 0)
    assert check.dragged == [2] and check.seen
    assert np.isnan(check.vacated[0])
    assert check.vacated[1] == 0.0 and check.vacated[2] == 1.0


def test_cloth_covered_by_the_arm_says_nothing_and_a_small_drop_is_no_drag():
    before, parts = _boxes()
    after = before.copy()
    after[parts[0]] = 0.0
    after[:, 40:50] = 0.3  # the arm over most of box 2
    after[:, 50:58] = 0.045  # its other pixels sank 5 mm (the cloth under the held one moved)
    check = drag_check(before, after, parts, 0)
    assert check.dragged == [] and not check.seen
    assert check.vacated[2] == 0.0
    # half of box 2's uncovered pixels gone is a drag at share 0.5, not at 0.9
    after[:, 50:54] = 0.0
    assert drag_check(before, after, parts, 0, share=0.5).dragged == [2]
    assert drag_check(before, after, parts, 0, share=0.9).dragged == []


def test_a_box_mostly_covered_is_not_judged():
    before, parts = _boxes()
    after = before.copy()
    after[:, 40:56] = 0.3  # only 2 columns of box 2 stay in sight
    after[:, 56:58] = 0.0
    check = drag_check(before, after, parts, 0, min_seen=100)
    assert np.isnan(check.vacated[2]) and check.dragged == []


@pytest.mark.parametrize(
    "kwargs",
    [{"grasped": 3}, {"drop": 0.0}, {"share": 1.5}, {"min_seen": 0}],
)
def test_the_check_refuses_odd_arguments(kwargs):
    before, parts = _boxes()
    arguments = {"grasped": 0, **kwargs}
    with pytest.raises(ArgumentValueError):
        drag_check(before, before, parts, **arguments)
    with pytest.raises(ArgumentValueError, match="one shape"):
        drag_check(before, before[:, :10], parts, 0)


def test_the_wrist_reads_the_weight_hanging_from_its_equalities():
    import mujoco

    from graphcloth.pipeline.bin_drag import gripper_load

    # two 10 g and 5 g balls, each hanging from the world by a connect equality; only the
    # first one's equality is the gripper's
    model = mujoco.MjModel.from_xml_string(
        """<mujoco><worldbody>
        <body name="a" pos="0 0 1"><freejoint/><geom size="0.01" mass="0.01"/></body>
        <body name="b" pos="1 0 1"><freejoint/><geom size="0.01" mass="0.005"/></body>
        </worldbody><equality>
        <connect body1="world" body2="a" anchor="0 0 1"/>
        <connect body1="world" body2="b" anchor="1 0 1"/>
        </equality></mujoco>"""
    )
    data = mujoco.MjData(model)
    for _ in range(500):
        mujoco.mj_step(model, data)
    g = -model.opt.gravity[2]
    assert gripper_load(model, data, [0]) == pytest.approx(0.01 * g, rel=0.02)
    assert gripper_load(model, data, [0, 1]) == pytest.approx(0.015 * g, rel=0.02)
    data.eq_active[1] = 0
    mujoco.mj_step(model, data)
    assert gripper_load(model, data, [0, 1]) == pytest.approx(0.01 * g, rel=0.02)
