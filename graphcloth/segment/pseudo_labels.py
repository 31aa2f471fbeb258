"""Pseudo-labels from patch features: k-means on cosine distance, ``M_D`` and ``M_W``.

Patch features are L2-normalised and clustered with k-means (on the unit sphere, squared
Euclidean distance is ``2 - 2 cos``, so k-means there minimises cosine distance); centres are
renormalised. ``M_D`` is each patch's cosine distance to its centre, ``1 - cos`` in [0, 2], and

    M_W = (e^-M_D - min e^-M_D) / max e^-M_D

over all patches clustered together, so that the patches nearest their centre weigh most and
the farthest weigh 0.

Which clusters are background: a cluster is background when most of its patches are not
where cloth on the table can be — at the table or beyond it (the floor past its edge), or
higher above the table than a pile reaches (a basket's rim, the robot). The table is the
image's most common depth (the camera looks straight down at it: one flat surface); a patch
is at the table when its mean depth is within ``table_tolerance`` of it. Depth is a sensor
reading, not an annotation. Without depth, the clusters that dominate the image border are
background. With either, a cluster is also background when it is *static*: where its patches
lie, the same cluster lies in at least ``static_share`` of the training images (a fixed camera
sees the workcell — basket, robot, floor — at the same pixels in every image, while each
pile's fabrics differ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from robots.checks import ArgumentValueError, as_generator


@dataclass(frozen=True, eq=False)
class PseudoLabels:
    """Cluster of every patch, its distance to the centre and its weight.

    Attributes
    ----------
    labels : (N, h, w) int64, cluster of each patch
    distance : (N, h, w) float32, ``M_D`` (cosine distance to the cluster centre)
    weight : (N, h, w) float32 in [0, 1], ``M_W``
    centres : (K, D) float32, unit cluster centres
    """

    labels: np.ndarray
    distance: np.ndarray
    weight: np.ndarray
    centres: np.ndarray


def patch_weights(distance: np.ndarray) -> np.ndarray:
    """``M_W = (e^-M_D - min e^-M_D) / max e^-M_D`` of an array of cosine distances ``M_D``."""
    distance = np.asarray(distance, dtype=np.float64)
    if distance.size == 0 or not np.all(np.isfinite(distance)):
        raise ArgumentValueError("distance must be a non-empty array of finite values")
    e = np.exp(-distance)
    return ((e - e.min()) / e.max()).astype(np.float32)


def cluster_patches(
    features: torch.Tensor, *, clusters: int, rng: int | np.random.Generator = 0
) -> PseudoLabels:
    """k-means on cosine distance over all patches of ``features``.

    Parameters
    ----------
    features : (N, D, h, w) tensor of patch features
    clusters : int >= 2, K
    rng : seed or numpy Generator (k-means initialisation)
    """
    from sklearn.cluster import KMeans

    if features.ndim != 4:
        raise ArgumentValueError(f"features must be (N, D, h, w), got {tuple(features.shape)}")
    if clusters < 2:
        raise ArgumentValueError(f"clusters must be >= 2, got {clusters}")
    n, d, h, w = features.shape
    flat = torch.nn.functional.normalize(features.permute(0, 2, 3, 1).reshape(-1, d), dim=1)
    flat = flat.detach().cpu().numpy().astype(np.float32)
    if len(flat) < clusters:
        raise ArgumentValueError(f"{len(flat)} patches cannot make {clusters} clusters")
    seed = int(as_generator(rng, name="cluster_patches").integers(2**31))
    kmeans = KMeans(n_clusters=clusters, n_init=3, random_state=seed).fit(flat)
    centres = kmeans.cluster_centers_.astype(np.float32)
    centres /= np.maximum(np.linalg.norm(centres, axis=1, keepdims=True), 1e-12)
    labels = kmeans.labels_.astype(np.int64)
    distance = 1.0 - np.sum(flat * centres[labels], axis=1)
    return PseudoLabels(
        labels=labels.reshape(n, h, w),
        distance=distance.reshape(n, h, w).astype(np.float32),
        weight=patch_weights(distance).reshape(n, h, w),
        centres=centres,
    )


def background_clusters(
    labels: np.ndarray,
    depths: list[np.ndarray] | None,
    *,
    clusters: int,
    table_tolerance: float = 0.004,
    max_pile_height: float = 0.15,
    static_share: float = 0.5,
) -> np.ndarray:
    """Bool (K,): which clusters are the table.

    Parameters
    ----------
    labels : (N, h, w) int, patch clusters
    depths : N depth images (H, W) float metres, or None (then the border rule)
    clusters : K
    table_tolerance : float, metres
        A patch is at the table when its mean depth is within this of the image's most
        common depth (1 mm bins), or beyond it.
    max_pile_height : float, metres
        Patches more than this above the table are background too.
    static_share : float in (0, 1]
        A cluster whose patches find the same cluster at their position in at least this
        share of the images, on average, is background (checked with 4 images or more).
    """
    n, h, w = labels.shape
    table = np.zeros((n, h, w), dtype=bool)
    if depths is not None:
        if len(depths) != n:
            raise ArgumentValueError(f"{len(depths)} depth images for {n} label images")
        for i, depth in enumerate(depths):
            depth = np.asarray(depth, dtype=np.float64)
            cells = _patch_means(depth, h, w)
            finite = depth[np.isfinite(depth)]
            if finite.size == 0:
                raise ArgumentValueError(f"depth image {i} has no finite value")
            bins = np.round(finite * 1000.0).astype(np.int64)
            values, counts = np.unique(bins, return_counts=True)
            surface = values[np.argmax(counts)] / 1000.0
            table[i] = (cells >= surface - table_tolerance) | (cells < surface - max_pile_height)
    else:
        table[:, 0, :] = table[:, -1, :] = table[:, :, 0] = table[:, :, -1] = True
    on_table = np.bincount(labels[table].ravel(), minlength=clusters)
    total = np.bincount(labels.ravel(), minlength=clusters)
    share = on_table / np.maximum(total, 1)
    threshold = 0.5 if depths is not None else (table.sum() / table.size) * 2
    background = share >= threshold
    if n >= 4:
        # frequency[c, y, x]: share of the images with cluster c at patch (y, x).
        frequency = np.stack([(labels == c).mean(axis=0) for c in range(clusters)])
        at_own = frequency[labels, np.arange(h)[None, :, None], np.arange(w)[None, None, :]]
        static = np.bincount(labels.ravel(), weights=at_own.ravel(), minlength=clusters)
        background |= static / np.maximum(total, 1) >= static_share
    return background


def _patch_means(image: np.ndarray, rows: int, cols: int) -> np.ndarray:
    """Mean of ``image`` over a rows x cols grid of equal cells (the image is cropped to fit)."""
    h, w = image.shape
    ch, cw = h // rows, w // cols
    if ch == 0 or cw == 0:
        raise ArgumentValueError(
            f"image {image.shape} is smaller than the patch grid {(rows, cols)}"
        )
    return image[: ch * rows, : cw * cols].reshape(rows, ch, cols, cw).mean(axis=(1, 3))
