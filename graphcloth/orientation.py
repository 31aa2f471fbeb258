"""A garment's frame from its mask: which way is up, at any rotation, back side up or not.

Garments lie about left-right symmetric, so the up direction lies along one of the mask's
reflection-symmetry axes (or its principal axis, for socks). Each candidate axis, both ways
along it and turned by 90 degrees, gives an upright *canonical view* of the mask; the category
classifier (:mod:`graphcloth.category`), trained on views at the four quarter turns, says how
likely each view is upright and of which category. The most likely upright view gives up and
the category together.

Left and right are the garment's own as worn, for a garment lying **front side up**: a
silhouette cannot tell front from back for a left-right symmetric garment, so ``mirrored`` is
reported as unknown (``None``) with confidence 0.5, and a plan's "left sleeve" is the one on
the image's left when the garment is turned upright.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from graphcloth.category import CategoryEstimate, MaskClassifier, load_classifier
from graphcloth.masks import validate_mask

__all__ = [
    "GarmentFrame",
    "Orientation",
    "canonical_view",
    "estimate_frame",
    "symmetry_axes",
    "up_vector",
]

#: Side of the canonical views, pixels.
VIEW_SIZE = 32
# The square root of the garment's area spans this share of the view's side.
_VIEW_SCALE = 0.45


@dataclass(frozen=True)
class Orientation:
    """Which way a garment lies in its image.

    Attributes
    ----------
    up : (float, float)
        Unit vector in image coordinates (x right, y down) from the garment's bottom to its
        top (neck or waist).
    angle_deg : float
        The angle of ``up`` from the image's up (0, -1), degrees in [0, 360), clockwise on
        screen.
    confidence : float in [0, 1]
        The classifier's probability that the view turned by ``up`` is upright.
    mirrored : bool or None
        Back side up; ``None``: not decidable from a silhouette (see the module docstring).
    mirror_confidence : float in [0, 1]
    """

    up: tuple[float, float]
    angle_deg: float
    confidence: float
    mirrored: bool | None
    mirror_confidence: float


@dataclass(frozen=True)
class GarmentFrame:
    """A garment's orientation and category, found together (see :func:`estimate_frame`)."""

    orientation: Orientation
    category: CategoryEstimate


def up_vector(angle_deg: float) -> np.ndarray:
    """The image-coordinate unit vector at ``angle_deg`` clockwise (on screen) from (0, -1)."""
    theta = np.deg2rad(angle_deg)
    return np.array([np.sin(theta), -np.cos(theta)])


def canonical_view(mask: np.ndarray, up: np.ndarray | tuple[float, float]) -> np.ndarray:
    """The mask turned upright (``up`` to the view's top), centred on its centroid and scaled
    by the square root of its area: float32 ``(VIEW_SIZE, VIEW_SIZE)`` in [0, 1]."""
    ux, uy = np.asarray(up, np.float64) / np.hypot(*up)
    ys, xs = np.nonzero(mask)
    centre = np.array([xs.mean(), ys.mean()])
    scale = _VIEW_SCALE * VIEW_SIZE / np.sqrt(len(xs))
    # Rotation taking (ux, uy) to (0, -1), as in the fold planner's garment frame.
    rotation = scale * np.array([[-uy, ux], [-ux, -uy]])
    offset = 0.5 * (VIEW_SIZE - 1) - rotation @ centre
    # Anti-aliasing: blur the mask to about the view's pixel before sampling it.
    sigma = 0.5 / scale
    source = mask.astype(np.float32)
    if sigma > 0.7:
        source = cv2.GaussianBlur(source, (0, 0), sigma)
    matrix = np.hstack([rotation, offset[:, None]]).astype(np.float32)
    view = cv2.warpAffine(source, matrix, (VIEW_SIZE, VIEW_SIZE), flags=cv2.INTER_LINEAR)
    return np.clip(view, 0.0, 1.0, out=view)


def symmetry_axes(mask: np.ndarray, *, n_axes: int = 2, step_deg: float = 3.0) -> np.ndarray:
    """Angles (degrees in [0, 180)) of the mask's best reflection-symmetry axes, best first,
    then its principal axis: a candidate list for the up direction (each both ways).

    Symmetry of an axis is the overlap (sum of minima over sum of maxima) of the canonical
    view with its mirror image; the best ``n_axes`` local maxima, at least 20 degrees apart,
    are refined to a degree.
    """
    mask = validate_mask(mask)

    def score(angle: float) -> float:
        view = canonical_view(mask, up_vector(angle))
        mirror = view[:, ::-1]
        return float(np.minimum(view, mirror).sum() / max(np.maximum(view, mirror).sum(), 1e-9))

    angles = np.arange(0.0, 180.0, step_deg)
    scores = np.array([score(a) for a in angles])
    peaks = [
        i
        for i in range(len(angles))
        if scores[i] >= scores[i - 1] and scores[i] >= scores[(i + 1) % len(angles)]
    ]
    peaks.sort(key=lambda i: -scores[i])
    chosen: list[float] = []
    for i in peaks:
        fine = angles[i] + np.arange(-step_deg, step_deg + 0.5, 1.0)
        best = float(fine[int(np.argmax([score(a) for a in fine]))]) % 180.0
        if all(min(abs(best - c), 180.0 - abs(best - c)) >= 20.0 for c in chosen):
            chosen.append(best)
        if len(chosen) == n_axes:
            break
    ys, xs = np.nonzero(mask)
    cov = np.cov(np.vstack([xs, ys]))
    major = np.linalg.eigh(cov)[1][:, -1]
    principal = float(np.rad2deg(np.arctan2(major[0], -major[1]))) % 180.0
    return np.array([*chosen, principal])


def estimate_frame(
    mask: np.ndarray,
    *,
    classifier: MaskClassifier | None = None,
    min_confidence: float = 0.6,
) -> GarmentFrame:
    """Estimate a garment's up direction and category from its mask.

    Parameters
    ----------
    mask : (H, W) bool
    classifier : MaskClassifier, optional
        ``None`` loads the one shipped with the package.
    min_confidence : float in [0, 1]
        Category probability below which the estimate is marked doubtful.

    Returns
    -------
    GarmentFrame

    Raises
    ------
    MaskError
        If ``mask`` is not a usable garment mask.
    """
    mask = validate_mask(mask)
    classifier = classifier if classifier is not None else load_classifier()
    candidates = [
        (axis + turn) % 360.0 for axis in symmetry_axes(mask) for turn in (0, 90, 180, 270)
    ]
    views = np.stack([canonical_view(mask, up_vector(a)) for a in candidates])
    # probabilities: (n_views, n_categories, 4 quarter turns); turn 0 is upright.
    probabilities = classifier.probabilities(views)
    upright = probabilities[:, :, 0]
    best = int(np.argmax(upright.sum(axis=1)))
    angle = float(candidates[best])
    per_category = upright[best] / max(float(upright[best].sum()), 1e-12)
    category = classifier.categories[int(np.argmax(per_category))]
    confidence = float(per_category.max())
    orientation = Orientation(
        up=tuple(float(v) for v in up_vector(angle)),
        angle_deg=angle,
        confidence=float(upright[best].sum()),
        mirrored=None,
        mirror_confidence=0.5,
    )
    estimate = CategoryEstimate(
        category=category,
        confidence=confidence,
        probabilities={
            c: float(p) for c, p in zip(classifier.categories, per_category, strict=True)
        },
        doubtful=confidence < min_confidence,
    )
    return GarmentFrame(orientation, estimate)
