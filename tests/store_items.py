"""Test helpers for the storage scene's tests: the quick one-item scene's config, and a rigid
move of its item."""

import mujoco
import numpy as np

from graphcloth.pipeline.store_config import StoreConfig

#: A 1-item quick scene (about 10 s of CPU to build); no reach band, so every cloth pixel is
#: table to pick from.
ONE_ITEM = StoreConfig(
    items=1, edge_length=0.08, image_size=(160, 120), video_size=(32, 32), reach_x=None
)


def move_item(scene, shift) -> np.ndarray:
    """Move the scene's only item by ``shift`` (x, y, z) m along its slide joints and return
    the qpos from before, for the test to restore."""
    model, data = scene.simulation.model, scene.simulation.data
    saved = data.qpos.copy()
    for body in scene.pile.clothes[0].body_ids:
        first = model.body_jntadr[body]
        for joint in range(first, first + model.body_jntnum[body]):
            axis = np.flatnonzero(np.isclose(model.jnt_axis[joint], 1.0))
            data.qpos[model.jnt_qposadr[joint]] += shift[int(axis[0])]
    mujoco.mj_forward(model, data)
    return saved
