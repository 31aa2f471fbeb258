"""Every method's mFDR at a matched coverage: the comparison a calibrated row cannot give.

Each calibrated row of the table stands at the setting its own tuning figures chose; a model
whose tuning scenes chose to keep almost nothing (the supervised row at 3.7 % coverage) then
has a low mFDR that says nothing of how it errs where it claims as much as ours. So beside the
rows, each method's mFDR-coverage curve is measured on the same validation scenes: a network
method's over its area-confidence threshold (at the joining its calibration chose), and
Felzenszwalb's, which has no confidence, over its scale ``k``. A method's mFDR at a coverage
is the least mFDR of its curve's points that claim at least that coverage (None when no point
reaches it): the best the method can do there, whichever setting gives it. The curves are a
comparison on the validation scenes, not a choice: no setting of the table is taken from them.
"""

from __future__ import annotations

from .calibrate import segmentation_counts, threshold_curve
from .data import PileScene
from .felzenszwalb import FelzenszwalbSegmenter
from .metrics import joint_counts, score_counts, summarise

#: Felzenszwalb scales tried for its curve (the table's row is the study's k = 500)
FELZENSZWALB_SCALES = (125.0, 250.0, 500.0, 1000.0, 2000.0)


def network_curve(segmenter, scenes: list[PileScene]) -> list[list[float]]:
    """[threshold, mFDR, coverage, mFDR standard error] at every area-confidence threshold.

    Parameters
    ----------
    segmenter : a calibrated :class:`~graphcloth.segment.methods.NetworkSegmenter` (its
        joining is kept; its own ``min_confidence`` is replaced by each threshold)
    scenes : the scenes scored (validation scenes)
    """
    (counts,) = segmentation_counts(segmenter, scenes, settings=[{}])
    return [list(point) for point in threshold_curve(counts)]


def felzenszwalb_curve(
    scenes: list[PileScene], scales: tuple[float, ...] = FELZENSZWALB_SCALES
) -> list[list[float]]:
    """[k, mFDR, coverage, 0.0] for each Felzenszwalb scale ``k`` (no confidence to vary)."""
    curve = []
    for k in scales:
        segmenter = FelzenszwalbSegmenter(k=k)
        scores = [
            score_counts(
                joint_counts(segmenter.segment(scene.rgb, scene.depth).labels, scene.instances)
            )
            for scene in scenes
        ]
        summary = summarise(scores)
        curve.append([float(k), summary.mfdr, summary.coverage, 0.0])
    return curve


def mfdr_at_coverage(curve: list[list[float]], coverage: float) -> float | None:
    """The least mFDR of the ``curve`` points that claim at least ``coverage`` (None: none).

    Parameters
    ----------
    curve : [setting, mFDR, coverage, ...] points
    coverage : float in [0, 1], mean coverage per item
    """
    reached = [point[1] for point in curve if point[2] >= coverage]
    return min(reached) if reached else None
