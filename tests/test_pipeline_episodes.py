"""End-to-end episodes on simulated cloth: folding a flat short sleeve top, flattening a
displaced one (small meshes; they still take a minute or two each on 2 cores)."""

import json

import pytest

from graphcloth.cli import main
from graphcloth.pipeline.config import ConfigError
from graphcloth.pipeline.flatten_config import FlattenConfig
from graphcloth.pipeline.flattening import run_flatten_episode
from graphcloth.pipeline.folding import run_fold_episode
from graphcloth.pipeline.scene import make_scene
from graphcloth.pipeline.scoring import DEFAULT_PLACE_RADIUS
from robots.cloth import ClothSolver

pytestmark = pytest.mark.slow
#: The scene options before the 4 cm mesh and 4 ms Newton steps became the defaults.
THREE_CM_CG = {"edge_length": 0.03, "solver": ClothSolver()}


def test_fold_of_a_flat_short_sleeve_top_places_most_nodes(cache):
    # on the 3 cm mesh with 2 ms CG steps, the scene this was written for: there this seed
    # places 4/4; the faster default (4 cm, 4 ms Newton) places 2/4 here, and 11/20 over the
    # held-out seeds 100-104 where this scene placed 9/20 (README, "Speed, fourth pass")
    with make_scene("short-sleeve-top", seed=0, cache=cache, **THREE_CM_CG) as scene:
        result = run_fold_episode(scene, category="short-sleeve-top")
    assert result.unstable is None
    assert len(result.plan) == 4
    assert len(result.steps) == 4
    # "Most": at least 3 of 4, i.e. the study's real-robot rate (93.3 %) less one step,
    # since the grasped vertex is the mesh vertex nearest the grasp point (3 cm mesh)
    assert result.correct_fraction >= 0.75
    for step in result.steps:
        if step.reason is None:
            assert step.grasped_vertex is not None
            assert (step.error_m <= DEFAULT_PLACE_RADIUS) == step.placed_correctly
        if step.grasped_vertex is not None:
            # how the settling after the release ended: one of the rest tests, or the cap
            assert step.rest.startswith(("at rest (", "still moving at the cap"))
    # folding the sleeves and hem over the body makes the garment smaller seen from above
    assert result.final_coverage < result.initial_coverage
    document = result.to_json()
    assert document["wall_time_s"] > 0
    assert set(document["steps"][0]["timings"]) >= {"perception_s", "simulation_s"}
    assert document["steps"][0]["rest"] == result.steps[0].rest
    # what reproduces it: the settings, the seeds and the versions
    record = document["provenance"]
    assert record["config"]["overfold"] == 0.015 and record["config"]["carry"] == "arc"
    assert record["seeds"] == {"scene": 0, "episode": 1}
    assert record["scene"]["category"] == "short-sleeve-top"
    assert set(record["versions"]) == {"graphcloth", "mujoco", "ompl", "pin", "torch"}
    assert record["versions"]["mujoco"] is not None


def test_flattening_a_displaced_garment_raises_its_score(cache):
    with make_scene("short-sleeve-top", seed=1, state="displaced", cache=cache) as scene:
        with pytest.raises(ValueError, match="target"):
            run_flatten_episode(scene, target=scene.flat_mask[1:])
        result = run_flatten_episode(scene, FlattenConfig(max_steps=1))
    assert result.unstable is None
    assert result.errors[0] > 0
    assert len(result.errors) == len(result.steps) + 1 == 2
    # the step pulls the folded-up hem corner out: the study's real Baxter scored 0.52 on
    # short sleeve tops; above 0 means the pull spread the cloth rather than hauling it along
    assert result.score is not None and result.score > 0.0
    assert result.errors[-1] < result.errors[0]
    assert result.steps[0].reason is None


def test_cli_writes_plan_scores_overlays_and_video(tmp_path):
    out = tmp_path / "fold"
    assert main(["sim", "fold", "--garment", "vest", "--seed", "0", "--out", str(out)]) == 0
    document = json.loads((out / "result.json").read_text())
    assert {"steps", "correct_fraction", "wall_time_s"} <= set(document)
    for key in ("pick_node", "place_node", "placed_correctly", "error_m", "reason"):
        assert key in document["steps"][0]
    assert (out / "plan.json").exists()
    assert (out / "perception_0_plan.png").stat().st_size > 0
    assert (out / "episode.mp4").stat().st_size > 10_000


def test_cli_reports_an_unknown_garment(tmp_path, capsys):
    assert main(["sim", "fold", "--garment", "cape", "--out", str(tmp_path)]) == 1
    assert "cape" in capsys.readouterr().err


def test_configs_name_the_field_that_is_out_of_range():
    for field, value in (("candidates", 0), ("match", "nearest"), ("worse_tolerance", -0.1)):
        with pytest.raises(ConfigError, match=field):
            FlattenConfig(**{field: value})


def test_a_pick_blocked_from_its_ik_branch_runs_from_another_and_a_worse_step_ends(cache):
    # displaced trousers, seed 1: the first-ranked node, on the swung-out leg's hem, could not
    # be started from the arm's own IK branch (the straight way up after the release was
    # blocked; its ring neighbour 3 nodes on was pulled instead); from the ready pose's IK
    # branch it runs, and its pull lowers the error
    # (on the 3 cm mesh with 2 ms CG steps, the scene where that happens: the default's drag
    # leaves the trousers elsewhere)
    with make_scene("trousers", seed=1, state="displaced", cache=cache, **THREE_CM_CG) as scene:
        # the plan's picks before the trousers' flap peak (the nineteenth pass's default)
        before_peak = {"trousers": {"flat_error_px": 15.0, "stop_when_flat": True}}
        config = FlattenConfig(max_steps=3, by_category=before_peak)
        result = run_flatten_episode(scene, config, rng=2)
    assert result.steps[0].reason is None
    assert result.steps[0].pick_node == result.plan.steps[0].pick.node
    assert result.errors[1] < result.errors[0]
    # its second pull slides the trousers (error up by more than the tolerated 10 %): the
    # third step is not attempted
    assert len(result.steps) == 2 and len(result.errors) == 3
    assert result.errors[2] > (1 + FlattenConfig().worse_tolerance) * result.errors[1]
    assert "raised the error" in result.stopped


def test_a_garment_already_flat_is_left_alone(cache):
    with make_scene("trousers", seed=3, cache=cache) as scene:
        before = scene.cloth.vertices().copy()
        result = run_flatten_episode(scene)
        assert result.errors[0] <= FlattenConfig().flat_error_px
        assert "already flat" in result.stopped and not result.steps
        assert (scene.cloth.vertices() == before).all()  # the arm never moved it
    # a displaced garment, far from flat, is pulled (test_flattening_a_displaced_garment_...)
    with pytest.raises(ConfigError, match="flat_error_px"):
        FlattenConfig(flat_error_px=-1.0)
