"""Training the pseudo-label segmenters: the reference method and its unweighted baseline.

k-means pseudo-labels of the encoder's patch features (:mod:`graphcloth.segment.pseudo_labels`),
then the decoder (and, unless frozen, the encoder) fitted with the ``M_W``-weighted
cross-entropy (``weighted=True``) or the plain one (:func:`train_pseudo_label_segmenter`);
:func:`_fit` and :func:`_resize_all` serve the supervised model too
(:mod:`graphcloth.segment.supervised`).
"""

from __future__ import annotations

import cv2
import numpy as np
import torch

from robots.checks import ArgumentValueError, as_generator

from .decoder import Decoder
from .encoder import PatchEncoder, normalise_images
from .interface import check_rgb
from .losses import weighted_cross_entropy
from .methods import NetworkSegmenter, crop_roi
from .pseudo_labels import background_clusters, cluster_patches
from .settings import DEFAULT_CONFIG, SegmenterConfig


def _resize_all(
    images: list[np.ndarray], size: tuple[int, int], roi: tuple[int, int, int, int] | None = None
) -> np.ndarray:
    return np.stack(
        [
            cv2.resize(crop_roi(check_rgb(im), roi), size, interpolation=cv2.INTER_AREA)
            for im in images
        ]
    )


@torch.no_grad()
def _features(encoder: PatchEncoder, images: np.ndarray, batch: int = 16) -> torch.Tensor:
    encoder.eval()
    parts = [
        encoder(normalise_images(torch.from_numpy(images[i : i + batch])))
        for i in range(0, len(images), batch)
    ]
    return torch.cat(parts)


def _fit(
    segmenter: NetworkSegmenter,
    images: np.ndarray,
    targets: np.ndarray,
    weights: np.ndarray,
    *,
    rng: np.random.Generator,
    progress: bool,
) -> list[float]:
    """Adam on encoder (``encoder_lr``; 0 = frozen) and decoder (``decoder_lr``).

    Returns the loss per epoch.
    """
    from tqdm import tqdm

    config = segmenter.config
    frozen = config.encoder_lr == 0.0
    groups = [{"params": segmenter.decoder.parameters(), "lr": config.decoder_lr}]
    if not frozen:
        groups.append({"params": segmenter.encoder.parameters(), "lr": config.encoder_lr})
    optimiser = torch.optim.Adam(groups)
    inputs = normalise_images(torch.from_numpy(images))
    # A frozen encoder's features are computed once, not at every step.
    features = _features(segmenter.encoder, images) if frozen else None
    losses = []
    segmenter.train()
    segmenter.encoder.train(not frozen)
    for _ in tqdm(range(config.epochs), desc=segmenter.name, disable=not progress):
        order = rng.permutation(len(images))
        total = 0.0
        for start in range(0, len(order), config.batch_size):
            # numpy indices for the numpy arrays: a one-element torch index would drop the
            # batch axis of a one-image last batch
            chosen = order[start : start + config.batch_size]
            index = torch.from_numpy(chosen)
            if frozen:
                logits = segmenter.decoder(features[index], inputs[index])
            else:
                logits = segmenter(inputs[index])
            loss = weighted_cross_entropy(
                logits, torch.from_numpy(targets[chosen]), torch.from_numpy(weights[chosen])
            )
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * len(index)
        losses.append(total / len(order))
    segmenter.eval()
    return losses


def _upsample(patches: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """(N, h, w) patch values -> (N, H, W) by repetition (nearest neighbour)."""
    width, height = size
    n, h, w = patches.shape
    return np.repeat(np.repeat(patches, height // h, axis=1), width // w, axis=2)


def train_pseudo_label_segmenter(
    images: list[np.ndarray],
    depths: list[np.ndarray] | None,
    *,
    encoder: PatchEncoder,
    weighted: bool = True,
    config: SegmenterConfig = DEFAULT_CONFIG,
    rng: int | np.random.Generator = 0,
    progress: bool = False,
) -> tuple[NetworkSegmenter, list[float]]:
    """Train the reference method (``weighted=True``) or its unweighted baseline.

    Parameters
    ----------
    images : training RGB images (H, W, 3) uint8; no annotation is used
    depths : their depth images, metres (they decide which clusters are the table), or None
    encoder : a pretrained :class:`PatchEncoder` (copied, then fine-tuned)
    weighted : train with ``M_W`` (True) or with all weights 1 (False)
    config : SegmenterConfig
    rng : seed or numpy Generator

    Returns
    -------
    (the segmenter, the loss per epoch)
    """
    import copy

    if not images:
        raise ArgumentValueError("train_pseudo_label_segmenter needs at least one image")
    rng = as_generator(rng, name="train_pseudo_label_segmenter")
    torch.manual_seed(int(rng.integers(2**31)))
    encoder = copy.deepcopy(encoder)
    small = _resize_all(images, config.working_size, config.roi)
    if depths is not None:
        depths = [crop_roi(np.asarray(d), config.roi) for d in depths]
    pseudo = cluster_patches(_features(encoder, small), clusters=config.clusters, rng=rng)
    background = background_clusters(
        pseudo.labels, depths, clusters=config.clusters, table_tolerance=config.table_tolerance
    )
    weight = pseudo.weight if weighted else np.ones_like(pseudo.weight)
    segmenter = NetworkSegmenter(
        "ours" if weighted else "unweighted",
        encoder,
        Decoder(encoder.config.embed_dim, config.clusters),
        ~background,
        config,
    )
    losses = _fit(
        segmenter,
        small,
        _upsample(pseudo.labels, config.working_size),
        _upsample(weight, config.working_size),
        rng=rng,
        progress=progress,
    )
    return segmenter, losses
