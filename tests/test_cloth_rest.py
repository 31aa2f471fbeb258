"""The cloth's rest wait (robots.cloth.come_to_rest): window test, instant test, cap."""

import mujoco
import numpy as np
import pytest

from robots.checks import ArgumentValueError
from robots.cloth import Cloth, Fabric, add_garment, come_to_rest
from robots.scene import Workcell, workcell_spec
from robots.simulation import step_checked

TABLE_Z = Workcell().table.top_z
SQUARE = np.array([[-0.12, -0.12], [0.12, -0.12], [0.12, 0.12], [-0.12, 0.12]])


@pytest.fixture(scope="module")
def dropped(cache):
    """A coarse square garment 10 cm above the table, no robot attached."""
    spec = workcell_spec(cache=cache)
    garment = add_garment(
        spec, SQUARE, position=(1.0, 0.2), height=TABLE_Z + 0.1, fabric=Fabric(edge_length=0.06),
        grasp_bodies={},
    )  # fmt: skip
    return spec.compile(), garment


def _fresh(dropped):
    """A new state of the dropped garment's model: (model, data, cloth)."""
    model, garment = dropped
    data = mujoco.MjData(model)
    return model, data, Cloth(model, data, garment)


def test_a_falling_cloth_waits_its_cap(dropped):
    model, data, cloth = _fresh(dropped)
    rest = come_to_rest((model, data), cloth, 0.1, window_s=0.05, rest_speed=0.004)
    assert rest.test == "cap" and not rest.at_rest
    assert rest.seconds == pytest.approx(0.1)
    assert rest.speed > 0.2  # it falls at about g t: ~0.5-1 m/s by then
    assert "still moving at the cap" in rest.note()


def test_the_window_test_ends_the_wait_once_the_cloth_stopped(dropped):
    model, data, cloth = _fresh(dropped)
    rest = come_to_rest((model, data), cloth, 5.0, window_s=0.25, rest_speed=0.004)
    assert rest.test == "window" and rest.at_rest
    assert 0.25 < rest.seconds < 5.0  # it had to fall 10 cm first
    assert rest.speed < 0.004
    # really at rest: another window moves no vertex by more than ~a millimetre
    before = cloth.vertices()
    step_checked(model, data, int(round(0.25 / model.opt.timestep)))
    assert np.linalg.norm(cloth.vertices() - before, axis=1).max() < 2e-3
    assert np.all(np.abs(cloth.vertices()[:, 2] - TABLE_Z) < 0.02)  # on the table


def test_an_instant_speed_ends_the_wait_before_a_window(dropped):
    model, data, cloth = _fresh(dropped)
    # every vertex is slower than 100 m/s at once: the first check (0.05 s) ends it
    rest = come_to_rest((model, data), cloth, 2.0, window_s=0.5, instant_speed=100.0)
    assert rest.test == "speed" and rest.at_rest
    assert rest.seconds == pytest.approx(0.05, abs=model.opt.timestep)
    assert np.isnan(rest.speed)  # no whole window ran


@pytest.mark.parametrize(
    "bad", [{"cap_s": -1.0}, {"window_s": 0.0}, {"rest_speed": 0.0}, {"instant_speed": -0.1}]
)
def test_bad_rest_settings_are_refused(dropped, bad):
    model, data, cloth = _fresh(dropped)
    settings = {"cap_s": 1.0, **bad}
    cap = settings.pop("cap_s")
    with pytest.raises(ArgumentValueError):
        come_to_rest((model, data), cloth, cap, **settings)
