"""Storage grasps with bin picking's pinch model, on hand-made overhead views: fingertips half a
layer spacing into a flat item, the filter chain's ``pinch`` dropping the points where another
item lies higher under the pads, the other strategies' points kept with the flat-item pinch,
and the item's own pixels left out of its area (a failed grasp's disc) not taken for another
item."""

from types import SimpleNamespace

import numpy as np
import pytest

from graphcloth.grasp import plan_picks
from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.pipeline.store_pinch import StorePinch
from planners.task.pick import Place
from robots.camera import overhead_camera
from robots.checks import ArgumentValueError

HEIGHT = 1.0  # camera above the table, m
SPACING = 0.006


def _view(z: np.ndarray):
    """An overhead view of the world heights ``z`` (H, W) m above a table at z = 0: the depth
    of a camera straight above the image centre (an item drawn flat at one height)."""
    h, w = z.shape
    camera = overhead_camera((0.0, 0.0, 0.0), HEIGHT, width=w, height=h, fovy_deg=8.0)
    return SimpleNamespace(depth=(HEIGHT - z).astype(np.float32), camera=camera)


def _pile(other_height: float):
    """Item 1, flat at 10 mm, over the left of a 121 x 121 view (about 1.2 mm a pixel); item 2
    at ``other_height`` in a 10-px strip at columns 80-89; the table elsewhere."""
    z = np.zeros((121, 121))
    labels = np.zeros((121, 121), dtype=np.int32)
    labels[10:110, 5:80] = 1
    z[labels == 1] = 0.010
    labels[10:110, 80:90] = 2
    z[labels == 2] = other_height
    return z, labels


def _pinch(z, labels, *, lowest=-1.0):
    return StorePinch.of_view(_view(z), labels, layer_spacing=SPACING, lowest_grasp_z=lowest)


def test_fingertips_go_half_a_spacing_into_a_flat_item_with_nothing_near():
    z, labels = _pile(0.010)
    pinch = _pinch(z, labels)
    tip, alone = pinch.fingertips((30.0, 60.0), labels == 1)  # 50 px (6 cm) from item 2
    assert alone
    seen = pinch.descent.world[60, 30, 2]
    assert tip == pytest.approx(seen - SPACING / 2.0, abs=2e-4)
    assert not pinch.takes_more(np.array([[30.0, 60.0]]), labels == 1)[0]


def test_a_higher_item_under_the_pads_leaves_no_pinch_and_the_chain_grasps_away_from_it():
    z, labels = _pile(0.020)  # item 2 lies 10 mm above item 1, beside it
    pinch = _pinch(z, labels)
    near = np.array([[75.0, 60.0]])  # 5 px (6 mm) from item 2: the pads sweep it
    assert pinch.takes_more(near, labels == 1)[0]
    tip, alone = pinch.fingertips((75.0, 60.0), labels == 1)
    # the other strategies keep the point: the flat-item pinch, half a spacing into it
    assert not alone
    assert tip == pytest.approx(pinch.descent.world[60, 75, 2] - SPACING / 2.0)
    camera = _view(z).camera
    chosen = plan_picks(
        np.where(labels == 1, 1, 0), _view(z).depth, camera=camera, place=Place(world=(0, 0, 0)),
        strategy="filter_chain", graph="none", min_pixels=1, pinch=pinch.takes_more,
        edge_margin=0.0, height_percentiles=(0.0, 100.0), other_margin=0.0,
    ).plan.steps[0]  # fmt: skip
    xy = chosen.pick.xy
    assert not pinch.takes_more(np.array([xy]), labels == 1)[0]
    # every point the pads' footprint (4.1 cm) reaches item 2 from was dropped
    distance_m = (80 - xy[0]) * 2 * HEIGHT * np.tan(np.radians(4.0)) / 121
    assert distance_m > pinch.descent.footprint - 0.003


def test_a_failed_grasps_disc_is_still_the_items_own_cloth():
    z, labels = _pile(0.010)
    pinch = _pinch(z, labels)
    trimmed = labels == 1
    rows, cols = np.indices(labels.shape)
    trimmed &= (cols - 40) ** 2 + (rows - 60) ** 2 > 15**2  # left out near a failed grasp
    whole = pinch.fingertips((30.0, 80.0), labels == 1)
    assert pinch.fingertips((30.0, 80.0), trimmed) == whole
    assert whole[1]
    with pytest.raises(ArgumentValueError, match="one segmented area"):
        pinch.item(labels > 0)


def test_the_arms_lowest_reach_stops_the_fingertips_above_a_thin_item():
    z, labels = _pile(0.010)
    # the grasp frame may not go below 2.7 cm: the fingertips stop at 8.5 mm, not 7 mm
    pinch = _pinch(z, labels, lowest=0.0270)
    tip, alone = pinch.fingertips((30.0, 60.0), labels == 1)
    assert tip == pytest.approx(0.027 - 0.0185)
    assert alone  # still below the item's top: it is pinched
    high = _pinch(z, labels, lowest=0.0300)  # fingertips would stop above the item
    assert high.takes_more(np.array([[30.0, 60.0]]), labels == 1)[0]
    assert high.fingertips((30.0, 60.0), labels == 1) == (pytest.approx(0.0300 - 0.0185), False)


def test_store_config_states_the_layer_spacing():
    assert StoreConfig().layer_spacing == SPACING
    with pytest.raises(ValueError, match="layer_spacing"):
        StoreConfig(layer_spacing=0.0)


def test_a_storage_grasp_closes_with_the_fingertips_the_pinch_chose():
    # one 1-item episode of one grasp (about 20 s of CPU), the filter chain keeping only the
    # points where a descent pinches the item alone
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.pipeline.storing import LOWEST_GRASP_HEIGHT, run_store_episode
    from robots.pile_grasp import BAXTER_GRIPPER

    config = StoreConfig(
        items=1, edge_length=0.08, image_size=(160, 120), video_size=(32, 32),
        segmentation="oracle", strategy="filter_chain", fallback_strategy=None,
        max_attempts=1, seed=3,
    )  # fmt: skip
    with StoreScene(config) as scene:
        (grasp,) = run_store_episode(scene, rng=4).to_json()["grasps"]
    half = BAXTER_GRIPPER.pad_length / 2.0
    assert grasp["strategy"] == "filter_chain" and grasp["pinched"]
    assert grasp["fingertips_m"] >= LOWEST_GRASP_HEIGHT - half - 1e-9
    # the arm took the fingertips where the descent put them (its tracking within 5 mm)
    assert grasp["grasp_height_m"] - half == pytest.approx(grasp["fingertips_m"], abs=0.005)
    # the gripper holds what reaches above its fingertips (the cloth's 3 mm radius)
    assert (grasp["cloth_top_m"] is None) == grasp["empty"]
    if not grasp["empty"]:
        assert grasp["cloth_top_m"] >= grasp["grasp_height_m"] - half - 0.003 - 1e-6
        assert grasp["held_items"] == [0]
