"""Data-parallel training: 2 CPU processes (gloo) train as 1 at the same global batch and seed.

The two processes each encode half of every global batch; their loss curves must match the
single process's within 1e-4 (relative): float sums in another order, nothing else.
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


def _train_both(graphs, inputs, out: str) -> None:
    """Run on every process; rank 0 writes the loss curves and the checkpoint."""
    torch.set_num_threads(1)
    views = graph_views(graphs, MVGRL, progress=False)
    mvgrl = train_mvgrl(views, MVGRL, rng=3, checkpoint=f"{out}/mvgrl.pt", progress=False)
    simclr = train_simclr(inputs, SIMCLR, rng=3, progress=False)
    if torch.distributed.get_rank() == 0:
        with open(f"{out}/losses.json", "w") as file:
            json.dump({"mvgrl": mvgrl.losses, "simclr": simclr.losses}, file)


def test_two_processes_match_one(samples, tmp_path):
    graphs, inputs = samples
    assert len(graphs) == 32 and len(inputs) == 32
    launch(_train_both, graphs, inputs, str(tmp_path), nproc=2)
    two = json.loads((tmp_path / "losses.json").read_text())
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
        checkpoint=tmp_path / "mvgrl.pt",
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
