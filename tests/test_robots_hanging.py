"""A garment hung by one vertex in MuJoCo, seen from front and side; the bobbing policy."""

import mujoco
import numpy as np
import pytest

from robots.cloth_model import Fabric
from robots.cloth_runtime import Cloth
from robots.hanging import (
    BobbingPolicy,
    CaptureTiming,
    HangingRig,
    add_hanging_garment,
    bobbing_heights,
    capture_hanging_views,
    hanging_spec,
)
from robots.rendering import CameraRenderer

# a 0.3 m x 0.2 m rectangle, coarse
CLOTH = np.array([[-0.15, -0.1], [0.15, -0.1], [0.15, 0.1], [-0.15, 0.1]])


def test_hanging_cloth_hangs_below_the_pin_and_is_seen_from_two_sides():
    rig = HangingRig(image_size=64)
    spec = hanging_spec(rig)
    garment = add_hanging_garment(
        spec, CLOTH, fabric=Fabric(edge_length=0.08, self_collision=False)
    )
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cloth = Cloth(model, data, garment)
    with CameraRenderer(model, rig.image_size, rig.image_size) as renderer:
        views = capture_hanging_views(
            model,
            data,
            cloth,
            renderer,
            rig,
            grasps=2,
            timing=CaptureTiming(lift=0.4, hang=0.6, drop=0.3),
            rng=0,
        )
    assert len(views) == 2 and views[0].vertex != views[1].vertex
    for view in views:
        # the silhouette's top is near the image row of the hanging point, above the centre
        rows = np.flatnonzero(view.front_mask.any(axis=1))
        assert rows.min() < rig.image_size / 2 - 4
        assert view.front_mask.sum() > 20 and view.side_mask.sum() > 20
        assert view.front_grey[~view.front_mask].max() == 0
    # after the last drop the cloth lies on the table again
    assert cloth.vertices()[:, 2].max() < 0.1


def test_capture_rejects_bad_grasp_counts():
    rig = HangingRig(image_size=32)
    spec = hanging_spec(rig)
    garment = add_hanging_garment(spec, CLOTH, fabric=Fabric(edge_length=0.1))
    model = spec.compile()
    data = mujoco.MjData(model)
    with CameraRenderer(model, 32, 32) as renderer, pytest.raises(ValueError, match="grasps"):
        capture_hanging_views(
            model, data, Cloth(model, data, garment), renderer, rig, grasps=0, rng=0
        )


def test_bobbing_descends_further_on_each_retry_and_stops_at_the_floor():
    heights = bobbing_heights(0.30, BobbingPolicy(clearance=0.02, step=0.01, retries=4))
    np.testing.assert_allclose(heights, [0.32, 0.31, 0.30, 0.29])
    assert np.all(np.diff(heights) < 0)
    low = bobbing_heights(0.015, BobbingPolicy(clearance=0.02, step=0.01, retries=5, floor=0.01))
    np.testing.assert_allclose(low, [0.035, 0.025, 0.015])
    with pytest.raises(ValueError, match="below the floor"):
        bobbing_heights(-0.1, BobbingPolicy(floor=0.0))
    with pytest.raises(ValueError, match="step > 0"):
        BobbingPolicy(step=0.0)
