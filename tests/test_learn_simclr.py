"""SimCLR baselines: augmentations, inputs, training with resume, embeddings."""

from dataclasses import replace

import pytest
import torch

from graphcloth.learn.image_augment import (
    SimCLRAugment,
    random_grayscale,
    random_horizontal_flip,
    random_resized_crop,
)
from graphcloth.learn.simclr_training import (
    SimCLRConfig,
    embed_images,
    image_inputs,
    train_simclr,
)

pytestmark = pytest.mark.usefixtures("one_thread")


def test_full_crop_is_the_identity_and_crops_are_seeded():
    images = torch.rand(2, 3, 16, 16, generator=torch.Generator().manual_seed(0))
    full = random_resized_crop(
        images, 16, scale=(1.0, 1.0), ratio=(1.0, 1.0), rng=torch.Generator()
    )
    assert torch.allclose(full, images, atol=1e-5)
    crop = SimCLRAugment(output_size=8)
    a = crop(images, rng=torch.Generator().manual_seed(1))
    b = crop(images, rng=torch.Generator().manual_seed(1))
    c = crop(images, rng=torch.Generator().manual_seed(2))
    assert a.shape == (2, 3, 8, 8) and torch.equal(a, b) and not torch.equal(a, c)
    assert a.min() >= 0 and a.max() <= 1


def test_flip_and_grayscale():
    images = torch.rand(4, 3, 5, 6, generator=torch.Generator().manual_seed(0))
    flipped = random_horizontal_flip(images, p=1.0, rng=torch.Generator())
    assert torch.equal(flipped, images.flip(-1))
    gray = random_grayscale(images, p=1.0, rng=torch.Generator())
    expected = 0.299 * images[:, 0] + 0.587 * images[:, 1] + 0.114 * images[:, 2]
    assert torch.allclose(gray[:, 1], expected, atol=1e-6)
    assert torch.equal(gray[:, 0], gray[:, 2])


def test_binary_inputs_are_neither_flipped_nor_gray():
    masks = torch.zeros(3, 1, 12, 12)
    masks[:, :, :, :4] = 1.0  # left third set: a flip would move it right
    augment = SimCLRAugment(
        output_size=12, scale=(1.0, 1.0), ratio=(1.0, 1.0), jitter_p=0.0, flip_p=1.0
    )
    out = augment(masks, rng=torch.Generator().manual_seed(0))
    assert out.shape == (3, 1, 12, 12)
    assert torch.allclose(out, masks, atol=1e-5)


def test_image_inputs():
    images = torch.full((2, 20, 20, 3), 255, dtype=torch.uint8)
    masks = torch.zeros(2, 20, 20, dtype=torch.bool)
    masks[:, 5:15, 5:15] = True
    assert image_inputs(images, masks, "rgb", size=10).shape == (2, 3, 10, 10)
    masked = image_inputs(images, masks, "masked", size=20)
    assert masked[0, :, 0, 0].sum() == 0 and masked[0, :, 10, 10].min() == 1
    assert image_inputs(images, masks, "binary", size=20).shape == (2, 1, 20, 20)
    with pytest.raises(ValueError, match="unknown image input"):
        image_inputs(images, masks, "depth", size=20)


def test_training_resumes_exactly(tmp_path):
    generator = torch.Generator().manual_seed(0)
    inputs = torch.rand(12, 3, 16, 16, generator=generator)
    config = SimCLRConfig(image_size=16, widths=(8, 16), projection=8, epochs=2, batch_size=6)
    straight = train_simclr(inputs, config, rng=0, progress=False)
    checkpoint = tmp_path / "simclr.pt"
    train_simclr(inputs, replace(config, epochs=1), rng=0, checkpoint=checkpoint, progress=False)
    resumed = train_simclr(
        inputs, config, rng=0, checkpoint=checkpoint, resume=True, progress=False
    )
    assert resumed.losses == straight.losses
    for a, b in zip(
        straight.model.state_dict().values(), resumed.model.state_dict().values(), strict=True
    ):
        assert torch.equal(a, b)
    features = embed_images(resumed.model, inputs)
    assert features.shape == (12, 16)
