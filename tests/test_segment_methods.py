"""A quick train-and-segment run on a few stand-in piles; encoders save, load and take DINO keys.

The piles are the 2-D stand-in (:mod:`graphcloth.segment.synthetic`): the rendered piles of
``graphcloth dataset piles`` are on another branch.
"""

import numpy as np
import pytest
import torch

from graphcloth.segment.encoder import PatchEncoder, VitConfig, load_dino_checkpoint
from graphcloth.segment.methods import (
    NetworkSegmenter,
    SegmenterConfig,
    train_pseudo_label_segmenter,
)
from graphcloth.segment.pretrain import PretrainConfig, load_encoder, pretrain_encoder, save_encoder
from graphcloth.segment.synthetic import synthetic_split

TINY = VitConfig(embed_dim=32, depth=1, num_heads=2, grid=4)
SIZE = (160, 128)


@pytest.fixture(scope="module")
def piles():
    return synthetic_split(16, 3, rng=0, image_size=SIZE, items=("shorts", "vest", "skirt"))


@pytest.fixture(scope="module")
def trained(piles, tmp_path_factory):
    torch.set_num_threads(1)
    train, _ = piles
    images = [scene.rgb for scene in train]
    encoder, losses = pretrain_encoder(
        images, encoder_config=TINY, config=PretrainConfig(epochs=3, batch_size=8, crop=64), rng=0
    )
    assert np.all(np.isfinite(losses))
    config = SegmenterConfig(clusters=8, epochs=25, batch_size=4, working_size=SIZE, threshold=0.6)
    segmenter, losses = train_pseudo_label_segmenter(
        images, [scene.depth for scene in train], encoder=encoder, config=config, rng=0
    )
    assert losses[-1] < losses[0]
    path = tmp_path_factory.mktemp("segmenter") / "ours.safetensors"
    segmenter.save(path)
    return segmenter, path


def test_areas_each_lie_mostly_on_one_item(piles, trained):
    _, val = piles
    segmenter, _ = trained
    areas = 0
    for scene in val:
        found = segmenter.segment(scene.rgb)
        assert found.labels.shape == scene.instances.shape
        assert found.confidence.shape == (found.n_areas,)
        assert np.all((found.confidence >= 0.6) & (found.confidence <= 1.0))
        for area in range(1, found.n_areas + 1):
            on = scene.instances[found.labels == area]
            share = np.bincount(on, minlength=4)[1:].max() / on.size
            assert share >= 0.7, f"{scene.name} area {area}: only {share:.0%} on one item"
            areas += 1
    assert areas >= 1


def test_saved_segmenter_gives_the_same_areas(piles, trained):
    _, val = piles
    segmenter, path = trained
    loaded = NetworkSegmenter.load(path)
    assert np.array_equal(loaded.segment(val[0].rgb).labels, segmenter.segment(val[0].rgb).labels)


def test_the_network_outputs_given_to_segment_give_its_own_areas(piles, trained):
    from dataclasses import replace

    from graphcloth.segment.calibrate import segmentation_counts
    from graphcloth.segment.metrics import joint_counts

    _, val = piles
    segmenter, _ = trained
    scene = val[1]
    outputs = segmenter.network_outputs(scene.rgb)
    assert outputs[0].ndim == 3 and outputs[1].shape[1:] == (SIZE[1], SIZE[0])
    given = segmenter.segment(scene.rgb, scene.depth, outputs=outputs)
    own = segmenter.segment(scene.rgb, scene.depth)
    assert np.array_equal(given.labels, own.labels)
    assert np.allclose(given.confidence, own.confidence)
    # the counts of two settings come from one network pass, each equal to its own segment
    config = segmenter.config
    settings = [{"threshold": 0.3}, {"threshold": 0.9}]
    counts = segmentation_counts(segmenter, [scene], settings=settings)
    assert segmenter.config == config  # left as it was
    for setting, ((joint, confidence),) in zip(settings, counts, strict=True):
        segmenter.config = replace(config, **setting)
        found = segmenter.segment(scene.rgb, scene.depth)
        segmenter.config = config
        assert np.array_equal(joint, joint_counts(found.labels, scene.instances))
        assert np.allclose(confidence, found.confidence)
    assert counts[0][0][0][:, 1:].sum() >= counts[1][0][0][:, 1:].sum()  # 0.3 claims more


def test_encoder_round_trips_and_loads_dino_style_checkpoints(tmp_path):
    encoder = PatchEncoder(TINY)
    save_encoder(tmp_path / "encoder.safetensors", encoder, losses=[1.0])
    images = torch.randn(1, 3, 64, 96)
    assert torch.equal(load_encoder(tmp_path / "encoder.safetensors")(images), encoder(images))
    # A DINO training checkpoint: {"teacher": {"backbone.<timm name>": ..., "head.<...>": ...}}.
    dino = PatchEncoder(VitConfig(embed_dim=64, depth=2, num_heads=1, grid=4))
    state = {f"backbone.{k}": v for k, v in dino.state_dict().items()}
    state["head.mlp.0.weight"] = torch.zeros(8, 64)
    torch.save({"teacher": state, "epoch": 3}, tmp_path / "checkpoint.pth")
    loaded = load_dino_checkpoint(tmp_path / "checkpoint.pth")
    assert loaded.config.embed_dim == 64 and loaded.config.depth == 2
    assert torch.equal(loaded(images), dino(images))
    torch.save({"model": {"fc.weight": torch.zeros(2, 2)}}, tmp_path / "other.pth")
    with pytest.raises(ValueError, match="no ViT weights"):
        load_dino_checkpoint(tmp_path / "other.pth")
    with pytest.raises(ValueError, match="multiples of 16"):
        encoder(torch.randn(1, 3, 40, 64))


def test_step_fill_claims_the_nearer_side_of_the_steps_and_keeps_the_rest(piles, trained):
    from dataclasses import replace

    from graphcloth.segment.refine import depth_steps

    _, val = piles
    segmenter, _ = trained
    config = segmenter.config
    areas = replace(
        config, fragment_delta_e=6.0, fragment_areas=True, cloth_from_depth=True, margin_px=0
    )
    scene = val[0]
    steps = depth_steps(scene.depth, step_m=areas.depth_step_m)
    # the farther side of a step: a 4-neighbour nearer the camera by more than the step
    padded = np.pad(scene.depth, 1, mode="edge")
    h, w = scene.depth.shape
    farther = np.zeros(steps.shape, dtype=bool)
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        farther |= scene.depth - padded[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w] > 0.004
    try:
        segmenter.config = areas
        cut = segmenter.segment(scene.rgb, scene.depth).labels > 0
        segmenter.config = replace(areas, fragment_step_fill=True)
        filled = segmenter.segment(scene.rgb, scene.depth).labels > 0
    finally:
        segmenter.config = config
    assert not (cut & steps).any()
    assert (filled & steps & ~farther).any() and not (filled & farther).any()
    assert (filled[cut]).all()


def test_supervised_area_confidence_counts_its_boundary_class_as_cloth(piles, tmp_path):
    import cv2

    from graphcloth.segment.supervised import train_supervised_segmenter

    torch.set_num_threads(1)
    train, val = piles
    config = SegmenterConfig(
        epochs=2, batch_size=4, working_size=SIZE, fragment_delta_e=6.0, fragment_areas=True,
        cloth_from_depth=True, margin_px=0,
    )  # fmt: skip
    model, _ = train_supervised_segmenter(
        [s.rgb for s in train[:4]], [s.instances for s in train[:4]],
        encoder=PatchEncoder(TINY), config=config, rng=0,
    )  # fmt: skip
    assert model.area_classes.tolist() == [False, True, False]  # areas never from boundaries
    model.save(tmp_path / "supervised.safetensors")
    loaded = NetworkSegmenter.load(tmp_path / "supervised.safetensors")
    assert loaded.cloth_classes.tolist() == [False, True, True]
    scene = val[0]
    found = loaded.segment(scene.rgb, scene.depth)
    _, softmax = loaded.network_outputs(scene.rgb)
    size = scene.rgb.shape[1::-1]
    cloth = cv2.resize((1.0 - softmax[0]).numpy(), size, interpolation=cv2.INTER_LINEAR)
    interior = cv2.resize(softmax[1].numpy(), size, interpolation=cv2.INTER_LINEAR)
    assert found.n_areas >= 1
    for area in range(1, found.n_areas + 1):
        on = found.labels == area
        assert found.confidence[area - 1] == pytest.approx(cloth[on].mean(), abs=1e-4)
        assert cloth[on].mean() > interior[on].mean()  # the boundary class counts
    # a file written before cloth_classes existed: its area classes are its cloth classes
    from safetensors import safe_open
    from safetensors.torch import load_file, save_file

    with safe_open(str(tmp_path / "supervised.safetensors"), framework="pt") as handle:
        metadata = {k: v for k, v in handle.metadata().items() if k != "cloth_classes"}
    tensors = load_file(str(tmp_path / "supervised.safetensors"))
    save_file(tensors, str(tmp_path / "old.safetensors"), metadata=metadata)
    assert NetworkSegmenter.load(tmp_path / "old.safetensors").cloth_classes.tolist() == [
        False, True, False,
    ]  # fmt: skip
    with pytest.raises(ValueError, match="cloth flags"):
        NetworkSegmenter("x", loaded.encoder, loaded.decoder, [False, True, False], config, [True])


def test_files_with_removed_settings_load_where_they_were_off(trained, tmp_path):
    import json

    from safetensors import safe_open
    from safetensors.torch import load_file, save_file

    from robots.checks import ArgumentValueError

    segmenter, path = trained
    with safe_open(str(path), framework="pt") as handle:
        metadata = handle.metadata()
    settings = json.loads(metadata["segmenter_config"])
    off = {
        # the twelfth pass's colour pairs
        "fragment_texture_pairs": False,
        "fragment_texture_step_mixture": "window",
        "fragment_texture_pairs_density": 0.3,
        # the thirteenth pass's decoder trim and periodicity gate
        "decoder_trim": None,
        "fragment_texture_periodic": False,
        # the nineteenth pass's period joins across depth steps
        "fragment_period_gap_m": None,
        # the twentieth pass's neck cut
        "fragment_neck_px": 0,
    }
    files = {"off": off, "pairs": {**off, "fragment_texture_pairs": True}}
    files["trim"] = {**off, "decoder_trim": 0.3}
    files["periodic"] = {**off, "fragment_texture_periodic": True}
    files["gap"] = {**off, "fragment_period_gap_m": 0.003}
    files["neck"] = {**off, "fragment_neck_px": 1}
    for name, removed in files.items():
        save_file(
            load_file(str(path)),
            str(tmp_path / f"{name}.safetensors"),
            metadata={**metadata, "segmenter_config": json.dumps({**settings, **removed})},
        )
    assert NetworkSegmenter.load(tmp_path / "off.safetensors").config == segmenter.config
    for name, key in (
        ("pairs", "fragment_texture_pairs"),
        ("trim", "decoder_trim"),
        ("periodic", "fragment_texture_periodic"),
        ("gap", "fragment_period_gap_m"),
        ("neck", "fragment_neck_px"),
    ):
        with pytest.raises(ArgumentValueError, match=f"uses {key}, which was removed"):
            NetworkSegmenter.load(tmp_path / f"{name}.safetensors")
