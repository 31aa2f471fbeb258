"""The cloth's bending yield (a crease, :attr:`robots.cloth.Fabric.bend_yield`) and friction,
and the scene options that set them (``SceneConfig.cloth_bend_yield``, ``cloth_friction``)."""

import mujoco
import numpy as np
import pytest

from graphcloth.pipeline.scene import FOLD_SOLVER, SceneConfig, make_scene
from robots.cloth import Cloth, Fabric, add_garment
from robots.scene import workcell_spec

STRIP = np.array([[-0.1, -0.06], [0.1, -0.06], [0.1, 0.06], [-0.1, 0.06]])


def _folded_strip(cache, fabric: Fabric) -> tuple[mujoco.MjModel, mujoco.MjData, Cloth]:
    """A 20 x 12 cm strip whose far-edge middle vertex is carried over a half circle onto its
    near edge and let go; the strip then settles 0.5 s."""
    spec = workcell_spec(cache=cache)
    garment = add_garment(
        spec, STRIP, position=(0.7, 0.0), fabric=fabric, robot_contact=False, solver=FOLD_SOLVER
    )
    model = spec.compile()
    data = mujoco.MjData(model)
    cloth = Cloth(model, data, garment)
    dt = model.opt.timestep
    mujoco.mj_step(model, data, int(0.3 / dt))
    rest = cloth.vertices()
    far = np.flatnonzero(rest[:, 0] > 0.7 + 0.1 - 1e-6)
    vertex = int(far[np.argmin(np.abs(rest[far, 1]))])
    start = rest[vertex].copy()
    cloth.pin_vertex(vertex, start)
    steps = int(np.pi * 0.1 / 0.2 / dt)
    for k in range(1, steps + 1):
        angle = np.pi * k / steps
        cloth.move_pin(start + [0.1 * np.cos(angle) - 0.1, 0.0, 0.012 + 0.09 * np.sin(angle)])
        mujoco.mj_step(model, data)
    cloth.unpin()
    mujoco.mj_step(model, data, int(0.5 / dt))
    return model, data, cloth


def test_a_bending_yield_keeps_a_crease_and_none_keeps_the_cloth_elastic(cache):
    model, data, cloth = _folded_strip(cache, Fabric(edge_length=0.04, bend_yield=0.001))
    np.testing.assert_array_equal(model.flex_yield[0], [0.0, 0.001])
    assert model.flex_plasticmode[0] == 1  # bending plastic, stretching elastic
    # the folded hinges keep part of their angle: rest angles of a tenth of a radian or more
    assert np.abs(data.plastic).max() > 0.1
    assert np.all(np.isfinite(cloth.vertices()))
    spec = workcell_spec(cache=cache)
    add_garment(spec, STRIP, position=(0.7, 0.0), fabric=Fabric(edge_length=0.04))
    elastic = spec.compile()
    assert elastic.flex_plasticmode[0] == 0 and elastic.nplastic == 0
    np.testing.assert_allclose(elastic.flex_friction[0, 0], Fabric().friction)


def test_bad_yields_and_frictions_are_rejected():
    with pytest.raises(ValueError, match="bend_yield"):
        Fabric(bend_yield=-0.001)
    with pytest.raises(ValueError, match="cloth_bend_yield"):
        SceneConfig("trousers", cloth_bend_yield=-0.001)
    with pytest.raises(ValueError, match="cloth_friction"):
        SceneConfig("trousers", cloth_friction=-0.1)


def test_scene_options_reach_the_garments_flex(cache):
    with make_scene(
        "short-sleeve-top", seed=0, cache=cache, cloth_friction=1.6, cloth_bend_yield=0.002
    ) as scene:
        model = scene.simulation.model
        np.testing.assert_allclose(model.flex_friction[0, 0], 1.6)
        np.testing.assert_allclose(model.flex_yield[0], [0.0, 0.002])
