"""Segmentation metrics: areas matched to items, FDR, coverage, IoU, pixel accuracy.

Predicted areas are matched one-to-one to ground-truth items by the Hungarian method on IoU
(:func:`scipy.optimize.linear_sum_assignment`, maximising the summed IoU; pairs with IoU 0 are
not matches). Per item with matched area ``A`` and visible mask ``G``:

- ``TP = |A ∩ G|``, ``FP = |A \\ G|``, ``FDR = FP / (FP + TP)``; an item with no matched area
  has FDR 0 (nothing claimed, nothing false) — so FDR is always reported with coverage;
- ``coverage = TP / |G|``: the share of the item's visible area its matched area claims;
- ``IoU = TP / |A ∪ G|``.

Pixel accuracy counts a pixel right when the prediction and the ground truth agree after the
matching: background for background, the matched area for its item (unmatched areas are
wrong wherever they lie).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.checks import ArgumentValueError


@dataclass(frozen=True)
class ItemScore:
    """One item's scores against its matched predicted area.

    Attributes
    ----------
    item : int, the item's label (1..N)
    area : int, the matched area's label (1..K), 0 when unmatched
    fdr, coverage, iou : float in [0, 1]
    visible_px : int, the item's visible pixels
    """

    item: int
    area: int
    fdr: float
    coverage: float
    iou: float
    visible_px: int


@dataclass(frozen=True)
class ImageScores:
    """Scores of one predicted label image against one ground-truth instance image.

    Attributes
    ----------
    items : tuple of ItemScore, one per visible item
    pixel_accuracy : float in [0, 1]
    unmatched_area_px : int
        Pixels of predicted areas matched to no item (false discoveries the per-item FDR does
        not see).
    predicted_px : int, pixels of all predicted areas
    """

    items: tuple[ItemScore, ...]
    pixel_accuracy: float
    unmatched_area_px: int
    predicted_px: int


def score_image(labels: np.ndarray, instances: np.ndarray) -> ImageScores:
    """Match the areas of ``labels`` to the items of ``instances`` and score them.

    Parameters
    ----------
    labels : (H, W) int, 0 = not cloth / not sure, 1..K = predicted areas
    instances : (H, W) int, 0 = no item, 1..N = visible items

    Returns
    -------
    ImageScores
    """
    return score_counts(joint_counts(labels, instances))


def joint_counts(labels: np.ndarray, instances: np.ndarray) -> np.ndarray:
    """(N + 1, K + 1) int: pixels of item i (row 0: no item) in area k (column 0: none).

    Parameters
    ----------
    labels : (H, W) int, 0 = not cloth / not sure, 1..K = predicted areas
    instances : (H, W) int, 0 = no item, 1..N = visible items
    """
    labels = np.asarray(labels)
    instances = np.asarray(instances)
    if labels.shape != instances.shape or labels.ndim != 2:
        raise ArgumentValueError(
            f"labels {labels.shape} and instances {instances.shape} must be equal 2-D shapes"
        )
    for name, image in (("labels", labels), ("instances", instances)):
        if not np.issubdtype(image.dtype, np.integer) or image.min(initial=0) < 0:
            raise ArgumentValueError(
                f"{name} must be a non-negative integer image, got {image.dtype}"
            )
    n_areas = int(labels.max(initial=0))
    n_items = int(instances.max(initial=0))
    joint = np.bincount(
        instances.ravel().astype(np.int64) * (n_areas + 1) + labels.ravel(),
        minlength=(n_items + 1) * (n_areas + 1),
    ).reshape(n_items + 1, n_areas + 1)
    return joint


def keep_areas(joint: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """The counts of :func:`score_counts` once the areas not in ``keep`` are dropped.

    A dropped area's pixels become background (column 0), as
    :func:`~graphcloth.segment.refine.drop_unsure_areas` sets them; the kept areas keep their
    order. Scoring these counts equals scoring the label image with the areas dropped.

    Parameters
    ----------
    joint : (N + 1, K + 1) int, pixels of item i (0 = none) in area k (0 = none)
    keep : (K,) bool, areas 1..K kept

    Returns
    -------
    (N + 1, K' + 1) int, K' = ``keep.sum()``
    """
    joint = np.asarray(joint)
    keep = np.asarray(keep, dtype=bool)
    if joint.ndim != 2 or keep.shape != (joint.shape[1] - 1,):
        raise ArgumentValueError(
            f"keep {keep.shape} must flag the {joint.shape[1] - 1} areas of joint {joint.shape}"
        )
    background = joint[:, :1] + joint[:, 1:][:, ~keep].sum(axis=1, keepdims=True)
    return np.concatenate([background, joint[:, 1:][:, keep]], axis=1)


def score_counts(joint: np.ndarray) -> ImageScores:
    """:func:`score_image` from the joint pixel counts of items (rows) and areas (columns).

    Parameters
    ----------
    joint : (N + 1, K + 1) int, pixels of item i (row 0: no item) in area k (column 0: none)

    Returns
    -------
    ImageScores
    """
    from scipy.optimize import linear_sum_assignment

    joint = np.asarray(joint)
    if joint.ndim != 2 or joint.shape[0] < 1 or joint.shape[1] < 1 or joint.min(initial=0) < 0:
        raise ArgumentValueError(f"joint must be a 2-D table of counts, got {joint.shape}")
    n_items, n_areas = joint.shape[0] - 1, joint.shape[1] - 1
    item_px = joint.sum(axis=1)
    area_px = joint.sum(axis=0)
    overlap = joint[1:, 1:].astype(np.float64)
    union = item_px[1:, None] + area_px[None, 1:] - overlap
    iou = np.divide(overlap, union, out=np.zeros_like(overlap), where=union > 0)
    match = np.zeros(n_items + 1, dtype=np.int64)
    if n_items and n_areas:
        rows, cols = linear_sum_assignment(iou, maximize=True)
        good = iou[rows, cols] > 0
        match[rows[good] + 1] = cols[good] + 1
    items = []
    for item in range(1, n_items + 1):
        if item_px[item] == 0:
            continue
        area = int(match[item])
        tp = int(joint[item, area]) if area else 0
        claimed = int(area_px[area]) if area else 0
        items.append(
            ItemScore(
                item=item,
                area=area,
                fdr=(claimed - tp) / claimed if claimed else 0.0,
                coverage=tp / int(item_px[item]),
                iou=float(iou[item - 1, area - 1]) if area else 0.0,
                visible_px=int(item_px[item]),
            )
        )
    matched = set(int(a) for a in match[1:] if a)
    right = int(joint[0, 0]) + sum(int(joint[s.item, s.area]) for s in items if s.area)
    unmatched = sum(int(area_px[a]) for a in range(1, n_areas + 1) if a not in matched)
    return ImageScores(
        items=tuple(items),
        pixel_accuracy=right / max(int(joint.sum()), 1),
        unmatched_area_px=unmatched,
        predicted_px=int(area_px[1:].sum()),
    )


@dataclass(frozen=True)
class Summary:
    """Scores over a set of images (means over all items of all images).

    Attributes
    ----------
    mfdr : float, mean FDR over items
    miou : float, mean IoU over items
    pixel_accuracy : float, mean over images
    coverage : float, mean coverage over items
    covered_share : float, share of items with coverage >= ``coverage_goal``
    mfdr_covered : float
        Mean FDR over the items with coverage >= ``coverage_goal`` (0 when none).
    unmatched_share : float
        Pixels of unmatched predicted areas over all predicted pixels.
    n_items, n_images : int
    coverage_goal : float
    """

    mfdr: float
    miou: float
    pixel_accuracy: float
    coverage: float
    covered_share: float
    mfdr_covered: float
    unmatched_share: float
    n_items: int
    n_images: int
    coverage_goal: float


def summarise(scores: list[ImageScores], *, coverage_goal: float = 0.6) -> Summary:
    """Pool per-image scores into a :class:`Summary`."""
    if not scores:
        raise ArgumentValueError("summarise needs at least one image's scores")
    items = [s for image in scores for s in image.items]
    if not items:
        raise ArgumentValueError("no visible item in any image")
    fdr = np.array([s.fdr for s in items])
    coverage = np.array([s.coverage for s in items])
    covered = coverage >= coverage_goal
    predicted = sum(image.predicted_px for image in scores)
    return Summary(
        mfdr=float(fdr.mean()),
        miou=float(np.mean([s.iou for s in items])),
        pixel_accuracy=float(np.mean([image.pixel_accuracy for image in scores])),
        coverage=float(coverage.mean()),
        covered_share=float(covered.mean()),
        mfdr_covered=float(fdr[covered].mean()) if covered.any() else 0.0,
        unmatched_share=sum(image.unmatched_area_px for image in scores) / max(predicted, 1),
        n_items=len(items),
        n_images=len(scores),
        coverage_goal=coverage_goal,
    )
