"""The pile dataset: files, ground truth, seeding per scene, resuming, the CLI."""

import json
import shutil
from dataclasses import replace

import numpy as np
import pytest

from graphcloth.cli import main
from graphcloth.datasets.piles import (
    REFERENCE_ITEMS,
    TOWEL,
    PileConfig,
    generate_pile_scene,
    pile_split,
    read_pile_manifest,
    read_pile_scene,
    sample_pile_items,
    towel_outline,
    write_pile_dataset,
)

#: Two items on a coarse mesh at a small image size: a scene in a few seconds.
SMALL = PileConfig(items=(TOWEL, "shorts"), image_size=(96, 72), edge_length=0.07, settle_s=1.5)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("piles")
    manifest = write_pile_dataset(root, scenes=3, seed=4, config=SMALL, progress=False)
    return root, manifest


def test_dataset_files_and_manifest(dataset):
    root, manifest = dataset
    assert manifest == read_pile_manifest(root)
    assert manifest["complete"] and manifest["split"] == {"train": 2, "val": 1}
    assert [e["split"] for e in manifest["entries"]] == ["train", "train", "val"]
    assert "version: 1-" in (root / "FORMAT.md").read_text()
    scene = read_pile_scene(root / manifest["entries"][0]["path"])
    assert scene.rgb.shape == (72, 96, 3) and scene.rgb.dtype == np.uint8
    assert scene.depth.shape == (72, 96) and scene.depth.dtype == np.float32
    assert scene.labels.dtype == np.uint8 and set(np.unique(scene.labels)) <= {0, 1, 2}
    items = scene.description["items"]
    assert [i["category"] for i in items] == [TOWEL, "shorts"]
    settled = scene.description
    assert settled["final_speed"] < 0.05 or settled["simulated_s"] == pytest.approx(1.5)
    masks = scene.masks
    assert masks.shape == (2, 72, 96)
    assert np.all(masks.sum(axis=0) == (scene.labels > 0))  # disjoint, union = cloth
    assert [int(m.sum()) for m in masks] == [i["visible_pixels"] for i in items]
    # cloth lies on the table: its depth is nearer than the table top's
    camera = scene.description["camera"]
    table_depth = np.asarray(camera["camera_to_world"])[2, 3] - scene.description["table_z"]
    assert np.all(scene.depth[scene.labels > 0] < table_depth)
    # the stored vertices project into the image where the item's pixels are
    vertices = np.load(root / manifest["entries"][0]["path"] / "vertices.npz")
    world = vertices["item_0"].astype(float)
    to_camera = np.asarray(camera["world_to_camera"])
    points = world @ to_camera[:3, :3].T + to_camera[:3, 3]
    k = np.asarray(camera["intrinsics"])
    u = k[0, 2] + k[0, 0] * points[:, 0] / -points[:, 2]
    v = k[1, 2] - k[1, 1] * points[:, 1] / -points[:, 2]
    seen = masks[0]
    ys, xs = np.nonzero(seen)
    assert abs(np.mean(u) - xs.mean()) < 8 and abs(np.mean(v) - ys.mean()) < 8


def test_scene_is_the_same_alone_or_in_a_batch(dataset):
    root, manifest = dataset
    alone = generate_pile_scene(SMALL, 4, 2)
    stored = read_pile_scene(root / manifest["entries"][2]["path"])
    np.testing.assert_array_equal(alone.labels, stored.labels)
    np.testing.assert_array_equal(alone.rgb, stored.rgb)
    other = read_pile_scene(root / manifest["entries"][1]["path"])
    assert not np.array_equal(other.labels, stored.labels)


def test_resume_writes_only_missing_scenes(dataset):
    root, manifest = dataset
    kept = root / manifest["entries"][0]["path"] / "rgb.png"
    kept_time = kept.stat().st_mtime_ns
    missing = [root / entry["path"] for entry in manifest["entries"][1:]]
    before = [read_pile_scene(folder).labels for folder in missing]
    for folder in missing:
        shutil.rmtree(folder)
    # two worker processes: the scenes come out the same as from one
    again = write_pile_dataset(root, scenes=3, seed=4, config=SMALL, workers=2, progress=False)
    assert again == manifest
    assert kept.stat().st_mtime_ns == kept_time
    for folder, labels in zip(missing, before, strict=True):
        np.testing.assert_array_equal(read_pile_scene(folder).labels, labels)
    with pytest.raises(ValueError, match="seed"):
        write_pile_dataset(root, scenes=3, seed=5, config=SMALL, progress=False)


def test_items_are_seeded_with_a_towel_rectangle():
    a = sample_pile_items(REFERENCE_ITEMS, 1)
    b = sample_pile_items(REFERENCE_ITEMS, 1)
    assert [i.look for i in a] == [i.look for i in b]
    assert all(np.array_equal(x.outline_m, y.outline_m) for x, y in zip(a, b, strict=True))
    assert [i.category for i in a] == list(REFERENCE_ITEMS)
    towel = towel_outline(0)
    assert towel.shape == (4, 2)
    np.testing.assert_allclose(towel.mean(axis=0), 0.0, atol=1e-12)
    always_close = sample_pile_items(["shorts"] * 4, 2, close_colour_share=1.0)
    hues = [np.asarray(i.look.rgb) for i in always_close]
    assert max(np.abs(h - hues[0]).max() for h in hues) < 0.5


def test_split_and_bad_input():
    assert pile_split(1080) == (640, 440)
    assert pile_split(24) == (14, 10)
    with pytest.raises(ValueError, match="unknown garment category"):
        PileConfig(items=("towel", "scarf"))
    with pytest.raises(ValueError, match="at least one scene"):
        pile_split(0)
    with pytest.raises(ValueError, match="positive"):
        replace(SMALL, edge_length=0.0)


def test_cli_writes_a_dataset(tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["dataset", "piles", "--scenes", "1", "--out", str(out), "--seed", "3"]
    assert main([*args, "--items", "towel", "--size", "64", "48", "--no-progress"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scenes"] == 1
    manifest = read_pile_manifest(out)
    assert manifest["config"]["items"] == ["towel"] and manifest["config"]["image_size"] == [64, 48]
    assert main([*args, "--items", "scarf"]) == 1


def test_an_item_narrower_than_two_edges_is_meshed_at_half_its_width():
    from graphcloth.datasets.pile_world import build_pile_world
    from robots.cloth_mesh import OutlineError, triangulate_outline

    towel = sample_pile_items([TOWEL], 5, edge_length=0.2)[0]
    width = float(np.min(towel.outline_m.max(axis=0) - towel.outline_m.min(axis=0)))
    assert width < 0.4  # two 0.2 m edges do not fit across it
    with pytest.raises(OutlineError, match="too coarse"):
        triangulate_outline(towel.outline_m, 0.2)
    fitted = towel.meshable()
    assert fitted.fabric.edge_length == pytest.approx(width / 2)
    assert fitted.fabric.mass_per_area == towel.fabric.mass_per_area
    assert len(triangulate_outline(fitted.outline_m, fitted.fabric.edge_length)[0].vertices) > 3
    # an item wide enough keeps its edge
    assert replace(towel, fabric=replace(towel.fabric, edge_length=0.05)).meshable().fabric == (
        replace(towel.fabric, edge_length=0.05)
    )
    # a pile config that fits narrow items builds the scene the default one refuses
    coarse = PileConfig(items=(TOWEL,), image_size=(48, 32), edge_length=0.2)
    with pytest.raises(OutlineError, match="too coarse"):
        build_pile_world(coarse, 5, 0)
    built = build_pile_world(replace(coarse, fit_narrow_items=True), 5, 0).pile.spec.items[0]
    across = np.min(built.outline_m.max(axis=0) - built.outline_m.min(axis=0))
    assert built.fabric.edge_length == pytest.approx(across / 2)
    with pytest.raises(ValueError, match="fit_narrow_items"):
        PileConfig(fit_narrow_items=1)
