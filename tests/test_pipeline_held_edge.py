"""The held edge of a fold's grasp (``FoldConfig.held_edge_reach``,
:class:`robots.cloth_runtime.HeldEdge`) reaching the fold steps."""

import numpy as np
import pytest

from graphcloth.pipeline.config import ConfigError, FoldConfig
from graphcloth.pipeline.folding import _FoldTask
from graphcloth.pipeline.scene import make_scene
from graphcloth.pipeline.step_targets import horizontal_direction
from robots.cloth_runtime import HeldEdge


def test_the_held_edge_reaches_the_steps_of_its_roles_only():
    assert FoldConfig().step_options().held_edge is None
    every = FoldConfig(held_edge_reach=0.08)
    assert every.step_options().held_edge == (0.01, 0.08)
    config = FoldConfig.from_mapping(
        {"held_edge_reach": 0.08, "held_edge_width": 0.015, "held_edge_roles": ["sleeve_left"]}
    )
    task = _FoldTask(None, config, "short-sleeve-top", 0, None, None)
    # short sleeve top: both sleeves, then both hem corners
    assert [task._options(k).held_edge for k in range(4)] == [(0.015, 0.08), None, None, None]
    assert _FoldTask(None, every, "trousers", 0, None, None)._options(1).held_edge == (0.01, 0.08)
    for bad, field in (
        ({"held_edge_reach": 0.0}, "held_edge_reach"),
        ({"held_edge_reach": 0.08, "held_edge_width": -0.01}, "held_edge_width"),
        ({"held_edge_roles": ["sleeve"]}, "held_edge_roles"),
    ):
        with pytest.raises(ConfigError, match=rf"FoldConfig\.{field}"):
            FoldConfig.from_mapping(bad)


def test_a_held_edge_on_a_garment_lies_along_the_fold_line(cache):
    with make_scene("short-sleeve-top", seed=0, cache=cache) as scene:
        cloth = scene.cloth
        vertices = cloth.vertices()
        # the vertex nearest the garment's middle, carried along -x: the fold line along y
        grasped = int(np.argmin(np.linalg.norm(vertices - vertices.mean(axis=0), axis=1)))
        pick = vertices[grasped]
        carried = horizontal_direction(pick, pick - [0.1, 0.0, 0.0])
        edge = HeldEdge(np.array([-carried[1], carried[0]]), half_width=0.01, reach=0.08)
        site = scene.grasp_site("left")
        site[:3, 3] = pick + [0.0, 0.0, 0.02]
        held = cloth.grasp("left", site, 0.06, edge=edge)
        assert held[0] == grasped and len(held) >= 2
        assert np.all(np.abs(vertices[held, 0] - pick[0]) <= 0.01)
        cloth.release("left")
        # the patch within the same radius holds vertices nearer the fold line (smaller x)
        patch = cloth.grasp("left", site, 0.06)
        assert patch[0] == grasped
        assert np.min(vertices[patch, 0] - pick[0]) < -0.01
        cloth.release("left")
