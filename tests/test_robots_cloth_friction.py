"""The cloth's friction (:attr:`robots.cloth.Fabric.friction`) and the scene option that sets
it (``SceneConfig.cloth_friction``)."""

import numpy as np
import pytest

from graphcloth.pipeline.scene import SceneConfig, make_scene
from robots.cloth import Fabric, add_garment
from robots.scene import workcell_spec

STRIP = np.array([[-0.1, -0.06], [0.1, -0.06], [0.1, 0.06], [-0.1, 0.06]])


def test_the_fabrics_friction_reaches_its_flex(cache):
    for friction in (Fabric().friction, 1.3):
        spec = workcell_spec(cache=cache)
        add_garment(
            spec, STRIP, position=(0.7, 0.0), fabric=Fabric(edge_length=0.04, friction=friction)
        )
        model = spec.compile()
        np.testing.assert_allclose(model.flex_friction[0, 0], friction)
        # the cloth stays elastic: no plastic state
        assert model.nplastic == 0


def test_bad_frictions_are_rejected():
    with pytest.raises(ValueError, match="friction"):
        Fabric(friction=-0.1)
    with pytest.raises(ValueError, match="cloth_friction"):
        SceneConfig("trousers", cloth_friction=-0.1)


def test_the_scene_option_reaches_the_garments_flex(cache):
    with make_scene("short-sleeve-top", seed=0, cache=cache, cloth_friction=1.6) as scene:
        np.testing.assert_allclose(scene.simulation.model.flex_friction[0, 0], 1.6)
