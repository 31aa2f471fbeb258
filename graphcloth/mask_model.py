"""A small learned garment mask: a fully convolutional network (a U-Net of four levels) that
gives each pixel of a photograph its probability of being garment, trained on the project's
own rendered garments under the photographic corruptions of :mod:`graphcloth.garments.photo`
drawn at random per sample.

Shipped as ``graphcloth/data/mask_unet.safetensors``; ``graphcloth train mask-model --seed 0``
retrains it (one thread, garment seeds from :data:`TRAIN_SEED_START`, disjoint from every
tuning and held-out set of the masks).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

import numpy as np

from graphcloth.masks import MaskError, validate_image
from robots.checks import ArgumentValueError, as_generator, as_seed, check_integer

__all__ = [
    "DEFAULT_MASK_WEIGHTS",
    "IN_CHANNELS",
    "TRAIN_SEED_START",
    "WIDTHS",
    "garment_probability",
    "input_features",
    "learned_region",
    "load_mask_network",
    "save_mask_network",
    "train_mask_network",
]

#: The shipped network.
DEFAULT_MASK_WEIGHTS = Path(__file__).parent / "data" / "mask_unet.safetensors"
#: The first garment seed of the training images (seed ``TRAIN_SEED_START + i``, category
#: ``i % 11``): far from the photograph mask's tuning (0-39, 200-299, 5200-5299) and held-out
#: (5000-5799) seeds and the plain mask's (8000000-9400039).
TRAIN_SEED_START = 7_000_000
#: Channels of the network's four levels (full, 1/2, 1/4 and 1/8 resolution).
WIDTHS: tuple[int, ...] = (8, 16, 24, 32)
#: Input channels: RGB, and RGB less the image frame's median colour (the table's).
IN_CHANNELS = 6
_FRAME = 4  # pixels of the image frame whose median colour is the table's


def input_features(image: np.ndarray) -> np.ndarray:
    """The network's input for an RGB image: ``float32 (6, H, W)``, the RGB values scaled to
    [-0.5, 0.5] and the RGB values less the median colour of the image's 4-pixel frame (the
    table's), over 128 (so that exposure and white balance move the garment and the table
    alike)."""
    rgb = image.astype(np.float32)
    frame = np.concatenate(
        [
            rgb[:_FRAME].reshape(-1, 3),
            rgb[-_FRAME:].reshape(-1, 3),
            rgb[:, :_FRAME].reshape(-1, 3),
            rgb[:, -_FRAME:].reshape(-1, 3),
        ]
    )
    table = np.median(frame, axis=0)
    features = np.concatenate([rgb / 255.0 - 0.5, (rgb - table) / 128.0], axis=2)
    return np.ascontiguousarray(features.transpose(2, 0, 1))


def _network(widths: tuple[int, ...] = WIDTHS):
    """The U-Net (torch ``nn.Module``): two 3x3 convolutions (batch norm, ReLU) a level,
    max pooling down, bilinear upsampling and the skip connection up, one 1x1 output of
    garment log-odds; any input size whose sides are multiples of 8."""
    import torch
    from torch import nn

    def block(n_in: int, n_out: int) -> nn.Sequential:
        return nn.Sequential(
            nn.Conv2d(n_in, n_out, 3, padding=1, bias=False),
            nn.BatchNorm2d(n_out),
            nn.ReLU(inplace=True),
            nn.Conv2d(n_out, n_out, 3, padding=1, bias=False),
            nn.BatchNorm2d(n_out),
            nn.ReLU(inplace=True),
        )

    class UNet(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.down = nn.ModuleList(
                [block(IN_CHANNELS, widths[0])]
                + [block(a, b) for a, b in zip(widths[:-1], widths[1:], strict=True)]
            )
            self.up = nn.ModuleList(
                [block(a + b, b) for a, b in zip(widths[1:], widths[:-1], strict=True)]
            )
            self.out = nn.Conv2d(widths[0], 1, 1)

        def forward(self, x: torch.Tensor) -> torch.Tensor:
            skips = []
            for i, level in enumerate(self.down):
                if i:
                    x = nn.functional.max_pool2d(x, 2)
                x = level(x)
                skips.append(x)
            for level, skip in zip(reversed(self.up), reversed(skips[:-1]), strict=True):
                x = nn.functional.interpolate(
                    x, size=skip.shape[-2:], mode="bilinear", align_corners=False
                )
                x = level(torch.cat([x, skip], 1))
            return self.out(x)[:, 0]

    return UNet()


def load_mask_network(path: str | Path | None = None):
    """The network written by :func:`train_mask_network` (``None``: the shipped one), in
    evaluation mode, read once per modification time.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    robots.checks.ArgumentValueError
        If it is not a mask network file.
    """
    path = Path(path) if path is not None else DEFAULT_MASK_WEIGHTS
    if not path.is_file():
        raise FileNotFoundError(f"no mask network weights at {path}")
    return _read(str(path.resolve()), path.stat().st_mtime_ns)


@lru_cache(maxsize=4)
def _read(path: str, mtime_ns: int):
    """The network in ``path`` as it was at ``mtime_ns`` (the cache key)."""
    from safetensors import safe_open

    with safe_open(path, framework="pt") as handle:
        metadata = handle.metadata() or {}
        if "widths" not in metadata:
            raise ArgumentValueError(f"{path} is not a mask network file (no widths)")
        widths = tuple(int(w) for w in metadata["widths"].split(","))
        state = {key: handle.get_tensor(key) for key in handle.keys()}
    network = _network(widths)
    try:
        network.load_state_dict({k: v.float() for k, v in state.items()})
    except RuntimeError as error:
        raise ArgumentValueError(f"{path}: weights do not fit the network: {error}") from error
    network.eval()
    for parameter in network.parameters():
        parameter.requires_grad_(False)
    return network


def garment_probability(image: np.ndarray, *, network=None) -> np.ndarray:
    """Each pixel's probability of being garment, by the learned mask network.

    Parameters
    ----------
    image : (H, W, 3) uint8
        RGB photograph of one garment on a table; any size of at least 8 pixels a side (it is
        padded by reflection to multiples of 8).
    network
        A network of :func:`load_mask_network` (default: the shipped one).

    Returns
    -------
    (H, W) float32 in [0, 1]

    Raises
    ------
    graphcloth.masks.MaskError
        Not a uint8 RGB image, smaller than 8 pixels a side, or constant.
    """
    import torch

    image = validate_image(image)
    network = load_mask_network() if network is None else network
    h, w = image.shape[:2]
    features = input_features(image)
    pad_h, pad_w = -h % 8, -w % 8
    if pad_h or pad_w:
        features = np.pad(features, ((0, 0), (0, pad_h), (0, pad_w)), mode="reflect")
    with torch.inference_mode():
        logits = network(torch.from_numpy(features)[None])[0, :h, :w]
    return torch.sigmoid(logits).numpy()


def _training_image(seed: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One training image of garment ``seed`` (category ``seed % 11``, 160 x 160) under
    corruptions drawn by ``rng``: all of them (a quarter of the images), else each with
    probability 0.4; with its true mask."""
    from graphcloth.garments import CATEGORIES, sample_garment
    from graphcloth.garments.photo import CORRUPTIONS, corrupt_photo

    garment = sample_garment(CATEGORIES[seed % len(CATEGORIES)], rng=seed)
    if rng.random() < 0.25:
        kinds = CORRUPTIONS
    else:
        kinds = tuple(kind for kind in CORRUPTIONS if rng.random() < 0.4)
    image = corrupt_photo(garment.image, garment.mask, rng=rng, kinds=kinds)
    return image, garment.mask


def train_mask_network(
    *,
    seed: int = 0,
    n_garments: int = 3000,
    steps: int = 3000,
    batch: int = 8,
    crop: int = 96,
    learning_rate: float = 3e-3,
    out: str | Path | None = None,
    evaluate: Callable[[object, int], str] | None = None,
    evaluate_every: int = 1000,
) -> object:
    """Train the mask network (Adam, one-cycle learning rate, binary cross-entropy) on random
    ``crop``-pixel squares of corrupted renderings of garments ``TRAIN_SEED_START`` to
    ``TRAIN_SEED_START + n_garments - 1``, each drawn again with fresh corruptions every time
    it is used. The input features are computed on the whole image (the table's colour from
    its frame) and cropped after.

    Parameters
    ----------
    seed : int
        Seeds the initialisation, the corruptions, the crops and the batches.
    n_garments, steps, batch, crop : int
        Garments, optimiser steps, images a step, crop side (pixels, a multiple of 8, at
        most 160).
    learning_rate : float
        The one-cycle schedule's peak.
    out : path, optional
        Where to write the weights (safetensors) after training, and after each evaluation.
    evaluate : callable, optional
        ``evaluate(network, step)`` every ``evaluate_every`` steps and at the end, in
        evaluation mode; its returned line is printed.

    Returns
    -------
    The trained network (torch ``nn.Module``, evaluation mode).

    Raises
    ------
    robots.checks.ArgumentValueError
        An option out of range.
    """
    import torch

    for name, value, low in (
        ("n_garments", n_garments, 1),
        ("steps", steps, 1),
        ("batch", batch, 1),
        ("evaluate_every", evaluate_every, 1),
    ):
        check_integer(value, name, minimum=low)
    check_integer(crop, "crop", minimum=16, maximum=160)
    if crop % 8:
        raise ArgumentValueError(f"crop must be a multiple of 8, got {crop}")
    seed = as_seed(seed, name="train_mask_network")
    torch.manual_seed(seed)
    rng = as_generator(seed, name="train_mask_network")
    network = _network()
    optimiser = torch.optim.Adam(network.parameters(), lr=learning_rate)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, learning_rate, total_steps=steps)
    loss_function = torch.nn.BCEWithLogitsLoss()
    start = time.time()
    for step in range(1, steps + 1):
        network.train()
        inputs, targets = [], []
        for _ in range(batch):
            image, mask = _training_image(TRAIN_SEED_START + int(rng.integers(n_garments)), rng)
            features = input_features(image)
            if rng.random() < 0.5:  # mirrored
                features, mask = features[:, :, ::-1], mask[:, ::-1]
            y, x = rng.integers(0, 160 - crop + 1, 2)
            inputs.append(features[:, y : y + crop, x : x + crop])
            targets.append(mask[y : y + crop, x : x + crop])
        logits = network(torch.from_numpy(np.ascontiguousarray(np.stack(inputs))))
        loss = loss_function(logits, torch.from_numpy(np.stack(targets).astype(np.float32)))
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        schedule.step()
        if step % evaluate_every == 0 or step == steps:
            network.eval()
            line = "" if evaluate is None else evaluate(network, step)
            print(
                f"step {step} loss {loss.item():.4f} {time.time() - start:.0f} s {line}", flush=True
            )
            if out is not None:
                save_mask_network(network, out)
    network.eval()
    return network


def save_mask_network(network, path: str | Path) -> None:
    """Write the network's weights (float32) and its level widths as a safetensors file."""
    from safetensors.torch import save_file

    state = {k: v.detach().contiguous() for k, v in network.state_dict().items()}
    # Batch norm's batch counters are not needed to run the network.
    state = {k: v for k, v in state.items() if not k.endswith("num_batches_tracked")}
    widths = ",".join(str(level[0].out_channels) for level in network.down)
    save_file(state, str(path), metadata={"widths": widths})


def learned_region(probability: np.ndarray) -> np.ndarray:
    """The garment of a probability map: pixels above 0.5, the largest 8-connected region,
    its holes filled; ``bool (H, W)``.

    Raises
    ------
    graphcloth.masks.MaskError
        No pixel above 0.5.
    """
    from graphcloth.masks import component_areas, fill_holes

    found = (probability > 0.5).astype(np.uint8)
    count, labels, areas = component_areas(found, 8)
    if count < 2:
        raise MaskError("no garment found: the mask network sees no garment pixel")
    return fill_holes(labels == 1 + int(np.argmax(areas[1:])))
