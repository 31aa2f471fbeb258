"""The closed loop's look at a settled fold: the far end of the layer it laid down."""

import numpy as np
import pytest

from graphcloth.pipeline.config import ConfigError, FoldConfig
from graphcloth.pipeline.fold_check import CORRIDOR_M, LAYER_RISE_M, NOT_THE_NODE_M, flap_end
from graphcloth.pipeline.folding import _FoldTask
from graphcloth.pipeline.perception import Observation
from graphcloth.pipeline.results import EpisodeResult
from graphcloth.pipeline.scene import make_scene
from robots.camera import overhead_camera
from robots.checks import ArgumentValueError

TABLE_Z = 0.75
CAMERA = overhead_camera((0.65, 0.0, TABLE_Z), 1.0, width=160, height=120)


def _view(heights: np.ndarray) -> Observation:
    """An overhead view of a surface of ``heights`` (H, W) above the table, the garment
    wherever it is above the table."""
    depth = 1.0 - heights  # the camera looks straight down from 1 m above the table
    rgb = np.zeros((*heights.shape, 3), np.uint8)
    return Observation(rgb, depth.astype(np.float32), heights > 0.0, CAMERA)


def _world(col: int, row: int, height: float = 0.0) -> np.ndarray:
    return CAMERA.pixel_to_world(col, row, 1.0 - height)


def _garment() -> np.ndarray:
    heights = np.zeros((CAMERA.height, CAMERA.width))
    heights[20:100, 30:130] = 0.003
    return heights


def test_the_far_end_of_the_new_layer_along_the_fold_is_found():
    before = _garment()
    after = before.copy()
    after[40:80, 60:95] += 2 * LAYER_RISE_M  # the flap, laid from the right towards the left
    pick, place = _world(125, 60), _world(55, 60)
    end = flap_end(_view(before), _view(after), pick, place)
    assert end is not None
    assert end.pixel[0] == 60.0 and 40 <= end.pixel[1] < 80
    assert end.point[2] == pytest.approx(TABLE_Z + 0.003 + 2 * LAYER_RISE_M, abs=1e-6)
    # the flap that grows beyond the place ends farther on
    after[40:80, 45:60] += 2 * LAYER_RISE_M
    assert flap_end(_view(before), _view(after), pick, place).pixel[0] == 45.0


def test_a_layer_off_the_fold_line_or_behind_the_pick_wrinkles_and_specks_do_not_count():
    before = _garment()
    after = before.copy()
    after[40:80, 60:95] += 0.5 * LAYER_RISE_M  # a wrinkle, lower than a layer
    far = int(np.ceil(CORRIDOR_M / np.linalg.norm(_world(0, 1) - _world(0, 0)))) + 2
    after[60 - far - 5 : 60 - far, 40:50] += 2 * LAYER_RISE_M  # beside the fold's line
    after[40:80, 126:130] += 2 * LAYER_RISE_M  # behind its pick
    after[60, 40] += 2 * LAYER_RISE_M  # one pixel: an edge seen as garment over table depth
    pick, place = _world(125, 60), _world(55, 60)
    assert flap_end(_view(before), _view(after), pick, place) is None
    after[58:62, 100:110] += 2 * LAYER_RISE_M
    assert flap_end(_view(before), _view(after), pick, place).pixel[0] == 100.0


def test_views_of_other_sizes_and_a_fold_without_direction_are_refused():
    view = _view(_garment())
    small = _view(_garment()[:60])
    with pytest.raises(ArgumentValueError, match="differ in size"):
        flap_end(view, small, _world(125, 60), _world(55, 60))
    with pytest.raises(ArgumentValueError, match="coincide"):
        flap_end(view, view, _world(60, 60), _world(60, 60))
    with pytest.raises(ConfigError, match="correct_radius"):
        FoldConfig(correct_radius=0.0)


@pytest.mark.slow
def test_the_closed_loop_drags_a_fold_seen_off_target_once_more(cache):
    # the reference episode's first sleeve fold ends with its flap's far end 2.7 cm from the
    # target (the node 1.3 cm): a correct radius of 1 cm sends it back, and the drag moves
    # the node (here off its target: the far end is not the node, README)
    with make_scene("short-sleeve-top", seed=0, cache=cache) as scene:
        task = _FoldTask(scene, FoldConfig(correct_radius=0.01), "short-sleeve-top", 1, None, None)
        result = EpisodeResult("fold", "short-sleeve-top")
        assert task.begin(result)
        record = task.run_step(0, result)
    assert record.correction is None  # the drag ran
    assert 0.01 < record.seen_error_m < NOT_THE_NODE_M
    assert record.corrected_from_m is not None
    assert abs(record.error_m - record.corrected_from_m) > 0.002
    assert record.to_json()["corrected_from_m"] == record.corrected_from_m
