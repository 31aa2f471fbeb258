"""Episode configs: defaults, validation naming the field, files (TOML / JSON) and the CLI."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from graphcloth.cli import main
from graphcloth.pipeline.config import (
    ConfigError,
    FoldConfig,
    load_config,
)
from graphcloth.pipeline.flatten_config import FlattenConfig
from planners.motion import Carry

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "configs"


def test_the_example_config_files_hold_the_defaults():
    assert load_config(EXAMPLES / "fold.toml", FoldConfig) == FoldConfig()
    assert load_config(EXAMPLES / "flatten.toml", FlattenConfig) == FlattenConfig()


def test_a_config_file_changes_only_its_fields(tmp_path):
    path = tmp_path / "fold.json"
    path.write_text(json.dumps({"carry": "line", "overfold": 0.0}))
    config = load_config(path, FoldConfig)
    assert config.carry == "line" and config.overfold == 0.0
    assert config.lift_height == FoldConfig().lift_height
    defaults = FoldConfig()
    assert config.step_options().carry == Carry(
        "line",
        lift_height=0.1,
        speed=defaults.carry_speed,
        acceleration=defaults.carry_acceleration,
    )
    # what result.json records loads back equal
    assert FoldConfig.from_mapping(config.to_json()) == config
    toml = tmp_path / "flatten.toml"
    toml.write_text("max_steps = 2\ntop_layer = 0.005\n")
    assert load_config(toml, FlattenConfig) == FlattenConfig(max_steps=2, top_layer=0.005)


@pytest.mark.parametrize(
    ("text", "suffix", "message"),
    [
        ("overfold = -0.01\n", ".toml", "overfold"),
        ("carry = 'fling'\n", ".toml", "carry"),
        ("lift_heigth = 0.1\n", ".toml", "unknown FoldConfig field"),
        ("reperceive = 'yes'\n", ".toml", "reperceive"),
        ("up = [1.0]\n", ".toml", "up"),
        ("{", ".json", "cannot be parsed"),
        ("carry: arc", ".yaml", "must end in .toml or .json"),
    ],
)
def test_a_bad_config_file_names_what_is_wrong(tmp_path, text, suffix, message):
    path = tmp_path / f"fold{suffix}"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        load_config(path, FoldConfig)


def test_flatten_config_checks_counts_and_choices():
    for field, value in (("max_steps", 0), ("n_nodes", 2.5), ("neighbour_steps", -1)):
        with pytest.raises(ConfigError, match=field):
            FlattenConfig(**{field: value})
    with pytest.raises(ConfigError, match="on_failure"):
        FlattenConfig(on_failure="retry")
    with pytest.raises(ConfigError, match="top_layer"):
        FlattenConfig(top_layer=0.0)
    assert FlattenConfig(top_layer=None, max_carry=None).step_options().top_layer is None


def test_the_cli_reports_a_bad_config_file_in_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("max_steps = 0\n")
    for command in (["sim", "flatten"], ["experiment", "flatten", "--quick"]):
        args = [*command, "--config", str(bad), "--out", str(tmp_path / "out")]
        result = subprocess.run(
            [sys.executable, "-m", "graphcloth", *args], capture_output=True, text=True
        )
        assert result.returncode == 1, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "max_steps" in lines[0], result.stderr
    assert main(["sim", "fold", "--config", str(tmp_path / "none.toml"), "--out", "o"]) == 1


def test_provenance_records_config_seeds_command_and_versions():
    from graphcloth.pipeline.provenance import provenance

    record = provenance(
        config=FlattenConfig(max_steps=2),
        seeds={"scene": 3, "episode": 4},
        argv=["/venv/lib/graphcloth/__main__.py", "sim", "flatten", "--out", "my runs"],
    )
    assert FlattenConfig.from_mapping(record["config"]) == FlattenConfig(max_steps=2)
    assert record["seeds"] == {"scene": 3, "episode": 4}
    assert record["command"] == "graphcloth sim flatten --out 'my runs'"
    assert record["versions"]["graphcloth"] is not None  # installed (editable) in the venv
    assert record["versions"]["pin"] is not None  # Pinocchio's distribution
    json.dumps(record)  # JSON-ready


def test_config_or_default_gives_the_default_and_refuses_another_config_type():
    from graphcloth.pipeline.config import config_or_default
    from robots.checks import ArgumentTypeError

    assert config_or_default(None, FoldConfig) == FoldConfig()
    given = FlattenConfig(max_steps=3)
    assert config_or_default(given, FlattenConfig) is given
    with pytest.raises(ArgumentTypeError, match="config must be a FoldConfig, got FlattenConfig"):
        config_or_default(given, FoldConfig)


@pytest.mark.parametrize("field", ["place_radius", "snap_radius_px", "lift_height", "overfold"])
def test_an_infinite_distance_is_refused_by_name(field):
    with pytest.raises(ConfigError, match=rf"FoldConfig\.{field} must be in \[?\(?0, inf\)"):
        FoldConfig(**{field: float("inf")})


def test_an_infinite_planning_time_means_until_solved():
    assert FoldConfig(timeout_s=float("inf")).timeout_s == float("inf")
    with pytest.raises(ConfigError, match=r"timeout_s must be in \(0, inf\]"):
        FoldConfig(timeout_s=float("nan"))


def test_a_release_pause_is_a_non_negative_time_passed_to_the_step():
    assert FoldConfig(release_pause_s=0.25).step_options().release_pause_s == 0.25
    with pytest.raises(ConfigError, match=r"FoldConfig\.release_pause_s"):
        FoldConfig(release_pause_s=-0.1)


def test_a_slow_opening_and_a_slower_carry_end_are_passed_to_the_step():
    options = FoldConfig(release_open_s=0.4, carry_end_speed=0.05).step_options()
    assert options.release_open_s == 0.4
    assert (options.carry.end_speed, options.carry.end_length) == (0.05, 0.05)
    assert FlattenConfig().step_options().release_open_s == 0.0
    with pytest.raises(ConfigError, match=r"FoldConfig\.release_open_s"):
        FoldConfig(release_open_s=-0.1)
    with pytest.raises(ConfigError, match=r"FoldConfig\.carry_end_speed"):
        FoldConfig(carry_end_speed=0.0)
    with pytest.raises(ConfigError, match=r"carry_end_speed needs timing 'through'"):
        FoldConfig(carry_end_speed=0.05, timing="stop")
    with pytest.raises(ValueError, match="end_length"):
        Carry("arc", end_length=0.0)


def test_which_vertices_a_fold_holds_reaches_the_step_and_bad_values_are_rejected():
    assert FoldConfig(grasp_vertices=2).step_options().grasp_vertices == 2
    assert FlattenConfig().step_options().grasp_vertices is None
    for bad in (0, -1, 1.5, True, "1"):
        with pytest.raises(ConfigError, match=r"FoldConfig\.grasp_vertices"):
            FoldConfig(grasp_vertices=bad)


def test_a_saved_fold_config_with_a_removed_field_loads_only_where_it_was_off(tmp_path):
    # a trial record of the fifteenth pass: every field, the soft patch left off
    saved = {**FoldConfig().to_json(), "patch_timeconst": None}
    loaded = FoldConfig.from_mapping(saved)
    assert loaded == FoldConfig()
    assert "patch_timeconst" not in loaded.to_json()
    with pytest.raises(ConfigError, match=r"FoldConfig\.patch_timeconst was removed"):
        FoldConfig.from_mapping({**saved, "patch_timeconst": 0.05})
    path = tmp_path / "soft05.json"
    path.write_text(json.dumps({"patch_timeconst": 0.05}))
    with pytest.raises(ConfigError, match=r"soft05\.json: FoldConfig\.patch_timeconst was"):
        load_config(path, FoldConfig)
    with pytest.raises(ConfigError, match="unknown FoldConfig field"):
        FoldConfig.from_mapping({"patch_time": 0.05})


def test_a_saved_fold_config_with_the_removed_held_edge_or_press_loads_only_where_it_was_off():
    # a trial record of the eighteenth pass's defaults: the held edge and the press off
    off = {
        "held_edge_reach": None,
        "held_edge_width": 0.01,
        "held_edge_roles": [],
        "press_crease": False,
        "press_target": "crease",
        "press_hold_s": 0.3,
    }
    saved = {**FoldConfig().to_json(), **off}
    assert FoldConfig.from_mapping(saved) == FoldConfig()
    for name, value in (
        ("held_edge_reach", 0.08),
        ("held_edge_width", 0.015),
        ("held_edge_roles", ["sleeve_left", "sleeve_right"]),
        ("press_crease", True),
        ("press_target", "node"),
        ("press_hold_s", 1.0),
    ):
        with pytest.raises(ConfigError, match=rf"FoldConfig\.{name} was removed"):
            FoldConfig.from_mapping({**saved, name: value})


def test_the_folds_of_the_pinch_roles_hold_one_vertex():
    from graphcloth.pipeline.folding import _FoldTask

    config = FoldConfig.from_mapping({"pinch_roles": ["sleeve_left", "sleeve_right"]})
    assert config.pinch_roles == ("sleeve_left", "sleeve_right")
    task = _FoldTask(None, config, "short-sleeve-top", 0, None, None)
    # short sleeve top: both sleeves, then both hem corners
    assert [task._options(k).grasp_vertices for k in range(4)] == [1, 1, None, None]
    assert _FoldTask(None, config, "trousers", 0, None, None)._options(0).grasp_vertices is None
    assert _FoldTask(None, config, None, 0, None, None)._options(0).grasp_vertices is None
    for bad in ("sleeve_left", ("sleeve",), (1,)):
        with pytest.raises(ConfigError, match=r"FoldConfig\.pinch_roles"):
            FoldConfig(pinch_roles=bad)
