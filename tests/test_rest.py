"""The one rest wait (robots.rest.come_to_rest): window test, instant test, cap, any source."""

import mujoco
import numpy as np
import pytest

from robots.checks import ArgumentValueError
from robots.cloth import Cloth, Fabric, add_garment
from robots.rest import Rest, come_to_rest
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
    rest = come_to_rest((model, data), cloth.vertices, 0.1, window_s=0.05, rest_speed=0.004)
    assert rest.test == "cap" and not rest.at_rest
    assert rest.seconds == pytest.approx(0.1)
    assert rest.speed > 0.2  # it falls at about g t: ~0.5-1 m/s by then
    assert "still moving at the cap" in rest.note()


def test_the_window_test_ends_the_wait_once_the_cloth_stopped(dropped):
    model, data, cloth = _fresh(dropped)
    rest = come_to_rest((model, data), cloth.vertices, 5.0, window_s=0.25, rest_speed=0.004)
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
    rest = come_to_rest(
        (model, data), cloth.vertices, 2.0, window_s=0.5, instant_speed=100.0,
        velocities=cloth.velocities,
    )  # fmt: skip
    assert rest.test == "speed" and rest.at_rest
    assert rest.seconds == pytest.approx(0.05, abs=model.opt.timestep)
    assert np.isnan(rest.speed)  # no whole window ran


@pytest.mark.parametrize(
    "bad",
    [
        {"cap_s": -1.0},
        {"window_s": 0.0},
        {"rest_speed": 0.0},
        {"instant_speed": -0.1},
        {"instant_speed": 0.1, "velocities": None},  # an instant test needs velocities
    ],
)
def test_bad_rest_settings_are_refused(dropped, bad):
    model, data, cloth = _fresh(dropped)
    settings = {"cap_s": 1.0, **bad}
    cap = settings.pop("cap_s")
    with pytest.raises(ArgumentValueError):
        come_to_rest((model, data), cloth.vertices, cap, **settings)


def test_any_source_of_vertices_serves_and_only_it_is_watched(dropped):
    model, data, cloth = _fresh(dropped)
    # a source that does not move (one corner of the table) rests after one window, while
    # the garment in the same scene still falls: the wait watches what it is given
    still = np.array([[1.0, 0.2, TABLE_Z]])
    rest = come_to_rest((model, data), lambda: still, 2.0, window_s=0.1, rest_speed=0.004)
    assert rest.test == "window" and rest.speed == 0.0
    assert rest.seconds == pytest.approx(0.1)
    assert np.linalg.norm(cloth.velocities(), axis=1).max() > 0.5  # still falling
    # two sources in one (a pile's items): the fastest vertex of either decides
    both = come_to_rest(
        (model, data), lambda: np.concatenate([still, cloth.vertices()]), 0.1, window_s=0.05
    )
    assert both.test == "cap" and both.speed > 0.01  # landing, far above the rest speed


def test_a_non_finite_vertex_is_a_simulation_error(dropped):
    from robots.simulation import SimulationError

    model, data, _ = _fresh(dropped)
    with pytest.raises(SimulationError, match="1 cloth vertices"):
        come_to_rest((model, data), lambda: np.array([[0.0, 0.0, np.nan]]), 1.0)


def test_the_record_in_words_and_json():
    rest = Rest(1.25, 0.0031, "window")
    assert rest.at_rest
    assert rest.note() == "at rest (window test) after 1.25 s, fastest vertex 3.1 mm/s"
    assert rest.to_json() == {"seconds": 1.25, "speed": 0.0031, "test": "window", "at_rest": True}
    capped = Rest(8.0, float("nan"), "cap")
    assert not capped.at_rest and capped.note().startswith("still moving at the cap after 8.00 s")
    assert capped.to_json()["at_rest"] is False
