"""A garment laid within Baxter's top-down reach: ``SceneConfig.far_edge_x`` and
``table_x_range``, :func:`laid_position`, and the fold and flatten trials that carry them."""

import json

import numpy as np
import pytest

from graphcloth.cli import main
from graphcloth.garments import sample_shape
from graphcloth.pipeline.config import ConfigError
from graphcloth.pipeline.experiments import SimulationTrials, flatten_trials, fold_trials
from graphcloth.pipeline.scene import SceneConfig, fold_scene_fields, laid_position, make_scene
from graphcloth.pipeline.workcell import pipeline_workcell
from planners.motion import GoalUnreachable, MotionPlanner
from robots.baxter import load_baxter
from robots.checks import ArgumentValueError
from robots.scene import workcell_obstacles

NEAR = {"far_edge_x": 0.82, "table_x_range": (0.30, 1.45)}


def _extent(config: SceneConfig, outline: np.ndarray, scale: float) -> tuple[float, float]:
    x, _ = laid_position(config, outline, scale)
    along = -scale * outline[:, 1]
    return x + along.min(), x + along.max()


def test_far_edge_moves_the_garment_towards_baxter_only_as_far_as_needed():
    outline = sample_shape("trousers", rng=3).outline
    scale = 0.2 / np.abs(outline[:, 1]).max()
    near, far = _extent(SceneConfig("trousers"), outline, scale)
    assert far == pytest.approx(0.88) and near == pytest.approx(0.48)
    near, far = _extent(SceneConfig("trousers", **NEAR), outline, scale)
    assert far == pytest.approx(0.82) and near == pytest.approx(0.42)
    # a garment already within the far edge stays where it was put, never moved away
    inside = SceneConfig("trousers", far_edge_x=0.95)
    assert laid_position(inside, outline, scale) == (0.68, 0.0)


def test_a_garment_moved_off_the_tables_near_edge_is_an_error():
    outline = sample_shape("trousers", rng=3).outline
    scale = 0.2 / np.abs(outline[:, 1]).max()
    with pytest.raises(ArgumentValueError, match="off the table"):
        laid_position(SceneConfig("trousers", far_edge_x=0.82), outline, scale)
    with pytest.raises(ArgumentValueError, match="increasing"):
        SceneConfig("trousers", table_x_range=(0.9, 0.3))


def test_the_waist_edge_is_reachable_top_down_only_once_laid_nearer():
    """The far edge's point over the garment's middle, at the grasp's lowest height: out of
    Baxter's top-down reach where the trousers lie by default, within it once moved."""
    reached = {}
    for name, options in (("default", {}), ("near", NEAR)):
        config = SceneConfig("trousers", **options)
        outline = sample_shape("trousers", rng=3).outline
        scale = min(config.scale, config.max_half_length / np.abs(outline[:, 1]).max())
        x, _ = laid_position(config, outline, scale)
        far = x + float((-scale * outline[:, 1]).max())
        workcell = pipeline_workcell((x, 0.0), table_x_range=config.table_x_range)
        planner = MotionPlanner(load_baxter("right").add_obstacles(workcell_obstacles(workcell)))
        try:
            planner.solve_ik(np.array([far - 0.01, -0.05, workcell.table.top_z + 0.025]), rng=0)
            reached[name] = True
        except GoalUnreachable:
            reached[name] = False
    assert reached == {"default": False, "near": True}


def test_a_scene_laid_nearer_has_its_cloth_and_table_where_asked(cache):
    with make_scene("trousers", seed=3, cache=cache, settle_s=0.1, **NEAR) as scene:
        x = scene.cloth.vertices()[:, 0]
        assert x.max() <= 0.825 and x.min() >= 0.41
        assert scene.position[0] == pytest.approx(0.62)
        assert scene.workcell.table.x_range == (0.30, 1.45)
        assert scene.workcell.camera.center_xy[0] == pytest.approx(0.67)


def test_fold_trials_carry_the_scene_fields_and_reject_unknown_ones():
    size = SimulationTrials(trials=2, flatten_steps=1)
    plain = fold_trials(["short-sleeve-top"], size)
    assert all("scene" not in trial.config for trial in plain)
    moved = fold_trials(
        ["trousers"], size, scene={"far_edge_x": 0.82, "table_x_range": [0.3, 1.45]}
    )
    assert [t.config["scene"]["far_edge_x"] for t in moved] == [0.82, 0.82]
    with pytest.raises(ArgumentValueError, match="far_edge"):
        fold_trials(["trousers"], size, scene={"far_edge": 0.82})


def test_fold_trials_refuse_the_removed_crease_strips_once_set():
    """A saved scene with the removed crease fields at their off values still builds its
    trials; one that sets the strips is refused by name (SCENE_REMOVED_FIELDS)."""
    size = SimulationTrials(trials=1, flatten_steps=1)
    off = {"crease_edge_length": None, "crease_half_width": 0.03, "far_edge_x": 0.82}
    saved = fold_trials(["trousers"], size, scene=off)[0].config["scene"]
    assert {name: saved[name] for name in off} == off
    with pytest.raises(ConfigError, match=r"SceneConfig\.crease_edge_length was removed"):
        fold_trials(["trousers"], size, scene={"crease_edge_length": 0.02})
    with pytest.raises(ConfigError, match=r"SceneConfig\.crease_half_width was removed"):
        flatten_trials(["trousers"], size, scene={"crease_half_width": 0.05})


def test_experiment_fold_reads_its_scene_file(tmp_path, capsys):
    """The file's fields reach the trials: an unknown one stops the command before any
    episode runs (without ``--scene`` the same command would fold)."""
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"far_edge": 0.82}))
    argv = ["experiment", "fold", "--garments", "trousers", "--trials", "1", "--scene", str(scene)]
    assert main([*argv, "--out", str(tmp_path / "out")]) == 1
    assert "far_edge" in capsys.readouterr().err


def test_flatten_trials_carry_the_scene_fields_and_reject_unknown_ones():
    size = SimulationTrials(trials=2, flatten_steps=1)
    assert all("scene" not in trial.config for trial in flatten_trials(["trousers"], size))
    moved = flatten_trials(["trousers"], size, scene={"far_edge_x": 0.82})
    assert [t.config["scene"] for t in moved] == [{"far_edge_x": 0.82}] * 2
    with pytest.raises(ArgumentValueError, match="far_edge"):
        flatten_trials(["trousers"], size, scene={"far_edge": 0.82})


def test_experiment_flatten_builds_its_scenes_from_the_scene_file(tmp_path):
    """The file's fields reach the scene each trial builds: a far edge so near that the
    trousers' near edge would leave the table fails the trial where the scene is laid
    (the defaults lay the same trousers on the table)."""
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"far_edge_x": 0.5}))
    out = tmp_path / "out"
    argv = ["experiment", "flatten", "--garments", "trousers", "--trials", "1", "--steps", "1"]
    assert main([*argv, "--seed", "3", "--scene", str(scene), "--out", str(out)]) == 0
    record = json.loads((out / "trials" / "trousers-s3.json").read_text())
    assert record["config"]["scene"] == {"far_edge_x": 0.5}
    assert "far_edge_x 0.5" in record["failure"] and "off the table" in record["failure"]
    provenance = json.loads((out / "flatten.json").read_text())["provenance"]
    assert provenance["scene"]["far_edge_x"] == 0.5


def test_fold_trials_lay_the_trousers_by_the_fold_layout_and_scene_fields_override_it():
    """The trousers' fold trials build their scenes laid within reach (the flatten trials
    and the tops' fold trials at SceneConfig's defaults); ``scene`` fields go over the
    layout, field by field."""
    size = SimulationTrials(trials=1, flatten_steps=1)
    trials = fold_trials(["trousers", "short-sleeve-top"], size)
    scenes = {t.config["category"]: t.config.get("scene") for t in trials}
    assert scenes["short-sleeve-top"] is None
    laid = SceneConfig("trousers", **scenes["trousers"])
    outline = sample_shape("trousers", rng=0).outline
    scale = min(laid.scale, laid.max_half_length / np.abs(outline[:, 1]).max())
    near, far = _extent(laid, outline, scale)
    assert far <= 0.82 + 1e-9 and near >= laid.table_x_range[0]
    assert _extent(SceneConfig("trousers"), outline, 0.2 / np.abs(outline[:, 1]).max())[1] > 0.85
    assert all("scene" not in t.config for t in flatten_trials(["trousers"], size))
    over = fold_trials(["trousers"], size, scene={"far_edge_x": None})
    assert over[0].config["scene"] == {**scenes["trousers"], "far_edge_x": None}
    assert fold_scene_fields("trousers", {"max_half_length": 0.2})["max_half_length"] == 0.2
