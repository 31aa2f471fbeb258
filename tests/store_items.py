"""Test helper for the storage scene's tests: move the pile's only item rigidly."""

import mujoco
import numpy as np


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
