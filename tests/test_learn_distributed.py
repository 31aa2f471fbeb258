"""Data-parallel training: 2 CPU processes (gloo) train as 1 at the same global batch and seed.

The two processes each encode half of every global batch; their loss curves must match the
single process's within 1e-4 (relative): float sums in another order, nothing else. This holds
for MVGRL, SimCLR and the segmentation encoder's masked-image pretraining.
"""

import json
from dataclasses import replace

import numpy as np
import pytest
import torch

from graphcloth.datasets import rep_fashion
from graphcloth.learn.distributed import check_batches, launch, shard
from graphcloth.learn.mvgrl_training import MVGRLConfig, graph_views, train_mvgrl
from graphcloth.learn.simclr_training import SimCLRConfig, image_inputs, train_simclr
from graphcloth.learn.views import ViewSpec
from graphcloth.segment.encoder import VitConfig
from graphcloth.segment.pretrain import PretrainConfig, load_encoder, pretrain_encoder, save_encoder

pytestmark = pytest.mark.usefixtures("one_thread")

#: Relative tolerance of a loss of 2 processes against 1 (float summation order only).
TOLERANCE = 1e-4

MVGRL = MVGRLConfig(
    epochs=3, batch_size=10, hidden=16, num_layers=2, views=ViewSpec("ppr", ("perturb", "hflip"))
)
SIMCLR = SimCLRConfig(image_size=16, widths=(8, 16), projection=8, epochs=2, batch_size=10)


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    """32 skeleton graphs and 32 masked images (16 px) of the synthetic dataset."""
    root = tmp_path_factory.mktemp("distributed")
    collection = rep_fashion(
        root, per_category=4, rng=0, image_size=32, contour_nodes=16, progress=False
    )
    inputs = image_inputs(collection.images, collection.masks, "masked", size=16)
    return collection.skeletons[:32], inputs[:32]


#: A tiny ViT (one block, 32 wide) on 64-pixel crops: 4 x 4 patches, its position grid.
TINY_VIT = VitConfig(embed_dim=32, depth=1, num_heads=2, grid=4)
PRETRAIN = PretrainConfig(epochs=3, batch_size=8, crop=64)


@pytest.fixture(scope="module")
def pile_images():
    """16 stand-in pile images (96 x 80 px): garments composited in 2-D."""
    from graphcloth.segment.synthetic import synthetic_split

    train, _ = synthetic_split(16, 1, rng=0, image_size=(96, 80), items=("shorts", "vest"))
    return [scene.rgb for scene in train]


def _train_all(graphs, inputs, pile_images, out: str) -> None:
    """Run on every process; rank 0 writes the loss curves, the checkpoints and the encoder."""
    torch.set_num_threads(1)
    views = graph_views(graphs, MVGRL, progress=False)
    mvgrl = train_mvgrl(views, MVGRL, rng=3, checkpoint=f"{out}/mvgrl.pt", progress=False)
    simclr = train_simclr(inputs, SIMCLR, rng=3, progress=False)
    encoder, losses = pretrain_encoder(
        pile_images,
        encoder_config=TINY_VIT,
        config=PRETRAIN,
        rng=4,
        checkpoint=f"{out}/encoder.pt",
    )
    if torch.distributed.get_rank() == 0:
        save_encoder(f"{out}/encoder.safetensors", encoder, losses=losses)
        with open(f"{out}/losses.json", "w") as file:
            json.dump({"mvgrl": mvgrl.losses, "simclr": simclr.losses, "encoder": losses}, file)


@pytest.fixture(scope="module")
def two_processes(samples, pile_images, tmp_path_factory):
    """The output folder of one run of all three trainings on 2 processes (one start-up)."""
    out = tmp_path_factory.mktemp("two")
    launch(_train_all, *samples, pile_images, str(out), nproc=2)
    return out


def test_two_processes_match_one(samples, two_processes):
    graphs, inputs = samples
    assert len(graphs) == 32 and len(inputs) == 32
    two = json.loads((two_processes / "losses.json").read_text())
    one_mvgrl = train_mvgrl(
        graph_views(graphs, MVGRL, progress=False), MVGRL, rng=3, progress=False
    )
    one_simclr = train_simclr(inputs, SIMCLR, rng=3, progress=False)
    assert len(two["mvgrl"]) == MVGRL.epochs and len(two["simclr"]) == SIMCLR.epochs
    np.testing.assert_allclose(two["mvgrl"], one_mvgrl.losses, rtol=TOLERANCE)
    np.testing.assert_allclose(two["simclr"], one_simclr.losses, rtol=TOLERANCE)
    # Training moved the losses (the comparison is not between two untrained curves).
    assert one_mvgrl.losses[-1] < one_mvgrl.losses[0]
    # Rank 0's checkpoint is the single-process format: its model resumes in one process.
    resumed = train_mvgrl(
        graph_views(graphs, MVGRL, progress=False),
        replace(MVGRL, epochs=4),
        rng=3,
        checkpoint=two_processes / "mvgrl.pt",
        resume=True,
        progress=False,
    )
    np.testing.assert_allclose(resumed.losses[:3], one_mvgrl.losses, rtol=TOLERANCE)
    assert len(resumed.losses) == 4


def test_shard_and_batch_checks_outside_a_group():
    assert shard([5, 3, 8]) == [5, 3, 8]
    check_batches(33, 16)  # one process: any batch size


def _refuse_small_batches() -> None:
    check_batches(num_samples=10, batch_size=1)


def test_an_error_in_the_processes_is_raised_by_the_launcher():
    with pytest.raises(ValueError, match="with 2 processes every batch needs at least 2"):
        launch(_refuse_small_batches, nproc=2)


def test_nproc_must_be_positive():
    with pytest.raises(ValueError, match=r"nproc must be an integer in \[1, 1024\]"):
        launch(print, nproc=0)


def test_an_images_augmentation_does_not_depend_on_its_batch():
    from graphcloth.learn.image_augment import SimCLRAugment
    from graphcloth.learn.simclr_training import image_generator

    images = torch.rand(4, 3, 20, 20, generator=torch.Generator().manual_seed(0))
    augment = SimCLRAugment(output_size=12)
    together = augment(images, rng=[image_generator(5, 1, i) for i in range(4)])
    for i in range(4):
        alone = augment(images[i : i + 1], rng=[image_generator(5, 1, i)])
        torch.testing.assert_close(together[i : i + 1], alone)
    other_epoch = augment(images, rng=[image_generator(5, 2, i) for i in range(4)])
    assert not torch.allclose(together, other_epoch)
    with pytest.raises(ValueError, match="3 generators for a batch of 4"):
        augment(images, rng=[image_generator(5, 1, i) for i in range(3)])


def test_shared_batch_norm_outside_a_group_is_plain_batch_norm():
    from graphcloth.learn.distributed import SharedBatchNorm, share_batch_norm
    from graphcloth.learn.resnet import SmallResNet

    plain = SmallResNet(3, (4, 8))
    shared = share_batch_norm(SmallResNet(3, (4, 8)))
    shared.load_state_dict(plain.state_dict())
    assert any(isinstance(m, SharedBatchNorm) for m in shared.modules())
    assert not any(type(m) is torch.nn.BatchNorm2d for m in shared.modules())
    images = torch.rand(6, 3, 16, 16, generator=torch.Generator().manual_seed(1))
    torch.testing.assert_close(shared(images), plain(images))
    assert plain.state_dict().keys() == shared.state_dict().keys()


def test_encoder_pretraining_on_two_processes_matches_one(pile_images, two_processes):
    two = json.loads((two_processes / "losses.json").read_text())["encoder"]
    encoder, one = pretrain_encoder(pile_images, encoder_config=TINY_VIT, config=PRETRAIN, rng=4)
    assert len(two) == PRETRAIN.epochs
    np.testing.assert_allclose(two, one, rtol=TOLERANCE)
    # The weights trained on 2 processes are those trained on 1 (the same update each step),
    # and differ from the initial ones.
    shared = load_encoder(two_processes / "encoder.safetensors").state_dict()
    for name, weights in encoder.state_dict().items():
        torch.testing.assert_close(shared[name], weights, rtol=TOLERANCE, atol=1e-5)
    with torch.random.fork_rng():
        torch.manual_seed(4)
        initial = type(encoder)(TINY_VIT).state_dict()
    assert not torch.allclose(
        initial["blocks.0.attn.qkv.weight"], encoder.blocks[0].attn.qkv.weight
    )
    # Rank 0's checkpoint is the single-process format: it resumes in one process, and a
    # resumed run repeats the uninterrupted one's epochs.
    _, resumed = pretrain_encoder(
        pile_images,
        encoder_config=TINY_VIT,
        config=replace(PRETRAIN, epochs=4),
        rng=4,
        checkpoint=two_processes / "encoder.pt",
        resume=True,
    )
    np.testing.assert_allclose(resumed[:3], one, rtol=TOLERANCE)
    assert len(resumed) == 4


def test_mean_over_processes_outside_a_group_is_the_plain_mean():
    from graphcloth.learn.distributed import mean_over_processes

    total = torch.tensor(6.0, requires_grad=True)
    mean = mean_over_processes(total, torch.tensor(4.0))
    mean.backward()
    assert float(mean.detach()) == 1.5 and float(total.grad) == 0.25
