"""The slow opening of a fold's release
(:func:`graphcloth.pipeline.step_execution.ease_release`)."""

import numpy as np

from graphcloth.pipeline.scene import FOLD_CLOTH_DAMPING, make_scene
from graphcloth.pipeline.step_execution import EASE_TIMECONST_S, ease_release


def test_a_slow_opening_softens_the_hold_step_by_step_and_restores_it(cache):
    # a cloth damping other than the workcell's (the easing does not depend on it)
    damping = 5 * FOLD_CLOTH_DAMPING
    with make_scene("short-sleeve-top", seed=0, cache=cache, cloth_damping=damping) as scene:
        cloth, simulation = scene.cloth, scene.simulation
        # hold the vertices around the hem's first keypoint, where they lie (the anchor
        # keeps their offset from the parked gripper)
        site = scene.grasp_site("left")
        site[:3, 3] = cloth.vertices()[next(iter(cloth.garment.keypoint_vertices.values()))]
        held = cloth.grasp("left", site, radius=0.05)
        assert len(held) >= 2
        model = simulation.model
        # SceneConfig.cloth_damping reaches the flex
        np.testing.assert_allclose(model.flex_damping, damping)
        equalities = [
            e for e in range(model.neq) if simulation.data.eq_active[e] and model.eq_obj2id[e]
            in {int(cloth.body_ids[v]) for v in held}
        ]  # fmt: skip
        stiff = model.eq_solref[equalities].copy()
        seen, step = [], simulation.step

        def spying_step(n=1):
            seen.append((n, model.eq_solref[equalities, 0].copy()))
            step(n)

        simulation.step = spying_step
        began = simulation.time
        ease_release(scene, "left", 0.3)
        # six stages of about 0.05 s, each softer than the last, up to the loose time constant
        assert len(seen) == 6
        steps = np.array([n for n, _ in seen])
        assert np.all(np.abs(steps * model.opt.timestep - 0.05) <= model.opt.timestep)
        constants = np.array([c for _, c in seen])
        assert np.all(np.diff(constants, axis=0) > 0.0)
        assert np.all(constants[0] > stiff[:, 0])
        np.testing.assert_allclose(constants[-1], EASE_TIMECONST_S)
        np.testing.assert_allclose(simulation.time - began, 0.3, atol=1e-6)
        # the hold is still on (the step lets go) and as stiff as before for the next grasp
        assert cloth.grasped("left") == held
        np.testing.assert_array_equal(model.eq_solref[equalities], stiff)
        cloth.release("left")
