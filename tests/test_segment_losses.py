"""The M_W-weighted cross-entropy, the weights M_W and the k-means pseudo-labels."""

import numpy as np
import pytest
import torch

from graphcloth.segment.losses import weighted_cross_entropy
from graphcloth.segment.pseudo_labels import background_clusters, cluster_patches, patch_weights


def _batch(seed: int = 0):
    generator = torch.Generator().manual_seed(seed)
    logits = torch.randn(2, 4, 6, 5, generator=generator)
    target = torch.randint(0, 4, (2, 6, 5), generator=generator)
    return logits, target


def test_weighted_loss_equals_plain_cross_entropy_with_unit_weights():
    logits, target = _batch()
    plain = torch.nn.functional.cross_entropy(logits, target)
    weighted = weighted_cross_entropy(logits, target, torch.ones(target.shape))
    assert torch.allclose(weighted, plain)


def test_zero_weight_pixels_do_not_count_and_far_patches_are_down_weighted():
    logits, target = _batch(1)
    weight = torch.ones(target.shape)
    weight[:, :3] = 0.0
    loss = weighted_cross_entropy(logits, target, weight)
    # Changing a zero-weight pixel's logits changes nothing; a full-weight pixel's does.
    changed = logits.clone()
    changed[:, :, :3] += 5.0 * torch.randn(changed[:, :, :3].shape)
    assert torch.allclose(weighted_cross_entropy(changed, target, weight), loss)
    changed = logits.clone()
    changed[:, :, 3:] += 5.0
    changed[0, target[0, 4, 0], 4, 0] -= 20.0
    assert not torch.allclose(weighted_cross_entropy(changed, target, weight), loss)
    # Gradient on a half-weight pixel is half that on a full-weight pixel with the same error.
    logits = torch.zeros(1, 2, 1, 2, requires_grad=True)
    target = torch.zeros(1, 1, 2, dtype=torch.long)
    weighted_cross_entropy(logits, target, torch.tensor([[[1.0, 0.5]]])).backward()
    assert logits.grad[0, 0, 0, 1] == pytest.approx(0.5 * logits.grad[0, 0, 0, 0].item())


def test_bad_weights_are_refused():
    logits, target = _batch()
    with pytest.raises(ValueError, match="non-negative"):
        weighted_cross_entropy(logits, target, -torch.ones(target.shape))
    with pytest.raises(ValueError, match="must match"):
        weighted_cross_entropy(logits, target, torch.ones(3))


def test_patch_weights_formula():
    distance = np.array([0.0, 0.5, 1.0, 2.0])
    e = np.exp(-distance)
    assert np.allclose(patch_weights(distance), (e - e.min()) / e.max())
    assert patch_weights(distance)[0] == pytest.approx(1.0 - np.exp(-2.0))
    assert patch_weights(distance)[-1] == 0.0


def test_cluster_patches_finds_two_directions_and_weights_far_patches_less():
    rng = np.random.default_rng(0)
    # 2 images of 4 x 4 patches, features along two directions, one noisy patch.
    features = np.zeros((2, 3, 4, 4), dtype=np.float32)
    features[:, 0, :, :2] = 1.0
    features[:, 1, :, 2:] = 1.0
    features += 0.05 * rng.standard_normal(features.shape).astype(np.float32)
    features[0, :, 0, 0] = [1.0, 0.8, 0.0]  # between the two directions, nearer the first
    pseudo = cluster_patches(torch.from_numpy(features), clusters=2, rng=0)
    left, right = pseudo.labels[:, :, :2], pseudo.labels[:, :, 2:]
    assert (
        len(np.unique(left)) == 1 and len(np.unique(right)) == 1 and left[0, 0, 0] != right[0, 0, 0]
    )
    assert pseudo.weight[0, 0, 0] < 0.9 * np.median(pseudo.weight)
    assert pseudo.distance[0, 0, 0] == pseudo.distance.max()


def test_background_clusters_are_those_at_the_table_beyond_it_or_far_above_it():
    labels = np.zeros((1, 2, 8), dtype=np.int64)
    labels[0, :, 2:6] = 1  # the table
    labels[0, :, 6] = 2  # the floor beyond the table's edge
    labels[0, :, 7] = 3  # a basket rim 30 cm above the table
    depth = np.full((32, 128), 1.0, dtype=np.float32)
    depth[:, :32] = 0.98  # cluster 0 lies 2 cm above the table
    depth[:, 96:112] = 1.7
    depth[:, 112:] = 0.7
    found = background_clusters(labels, [depth], clusters=4)
    assert found.tolist() == [False, True, True, True]


def test_a_cluster_at_the_same_place_in_every_image_is_background():
    rng = np.random.default_rng(0)
    labels = rng.integers(1, 4, size=(6, 4, 4))  # clusters 1-3 move from image to image
    labels[:, 0, :] = 0  # cluster 0 (a basket's floor) holds row 0 in every image
    # Every 16 x 16 patch at its own height above the table (0.90-0.975 m), but for two
    # patches of table (1 m, then the most common depth).
    cells = 0.90 + 0.005 * np.arange(16, dtype=np.float32).reshape(4, 4)
    cells[3, 2:] = 1.0
    depth = np.kron(cells, np.ones((16, 16), dtype=np.float32))
    found = background_clusters(labels, [depth] * 6, clusters=4)
    assert found.tolist() == [True, False, False, False]
    assert not background_clusters(labels[:3], [depth] * 3, clusters=4)[0]  # too few images
