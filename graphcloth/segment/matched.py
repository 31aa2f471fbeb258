"""Every method's mFDR at a matched coverage: the comparison a calibrated row cannot give.

Each calibrated row of the table stands at the setting its own tuning figures chose; a model
whose tuning scenes chose to keep almost nothing (the supervised row at 3.7 % coverage) then
has a low mFDR that says nothing of how it errs where it claims as much as ours. So beside the
rows, each method's mFDR-coverage points are measured on the same validation scenes: a network
method's over every setting its calibration chooses among (joining, fold joining, area
confidence threshold), and Felzenszwalb's, which has no confidence, over its scale ``k``. A
method's mFDR at a coverage is the least mFDR of its points that claim at least that coverage
(None when none reaches it): the best the method can do there, whichever setting gives it.
The points are a comparison on the validation scenes, not a choice: no setting of the table
is taken from them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .calibrate import calibration_settings, segmentation_counts, threshold_curve
from .data import PileScene
from .experiment import Row
from .felzenszwalb import FelzenszwalbSegmenter
from .metrics import joint_counts, score_counts, summarise

#: Felzenszwalb scales tried for its curve (the table's row is the study's k = 500)
FELZENSZWALB_SCALES = (125.0, 250.0, 500.0, 1000.0, 2000.0)


def network_curve(segmenter, scenes: list[PileScene]) -> list[list]:
    """[threshold, mFDR, coverage, mFDR s.e., joining, fold joining] at every setting.

    The settings are those :func:`~graphcloth.segment.calibrate.calibrate` chooses among
    (:func:`~graphcloth.segment.calibrate.calibration_settings`): no joining and each joining
    of :data:`~graphcloth.segment.calibrate.JOIN_GRID` with each fold joining of
    :data:`~graphcloth.segment.calibrate.FOLD_GRID` (only the segmenter's own setting when it
    does not join fragments), each at every area-confidence threshold.

    Parameters
    ----------
    segmenter : a :class:`~graphcloth.segment.methods.NetworkSegmenter`
    scenes : the scenes scored (validation scenes)
    """
    settings, fields = calibration_settings(segmenter)
    counts = segmentation_counts(segmenter, scenes, settings=fields)
    curve = []
    for setting, found in zip(settings, counts, strict=True):
        curve += [[*point, *setting] for point in threshold_curve(found)]
    return curve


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


def method_curves(names: list[str], out: Path, scenes: list[PileScene]) -> dict[str, list]:
    """Each method's mFDR-coverage points on ``scenes`` (:mod:`graphcloth.segment.matched`)."""
    from .methods import NetworkSegmenter

    return {
        name: felzenszwalb_curve(scenes)
        if name == "felzenszwalb"
        else network_curve(NetworkSegmenter.load(out / f"{name}.safetensors"), scenes)
        for name in names
    }


def matched_coverage(rows: list[Row], curves: dict[str, list]) -> dict[str, Any]:
    """Every method's mFDR at ours' validation coverage (and at 60 %), from its curve."""
    ours = next((row for row in rows if row.method == "ours"), None)
    if ours is None or not curves:
        return {}
    at = {"ours_coverage": ours.coverage, "goal_coverage": 0.6}
    return {
        **at,
        "mfdr": {
            name: {key: mfdr_at_coverage(curve, value) for key, value in at.items()}
            for name, curve in curves.items()
        },
    }


def matched_table(matched: dict[str, Any]) -> str:
    """The matched-coverage comparison as markdown (None: the curve never claims that much)."""

    def cell(value):
        return "-" if value is None else f"{100 * value:.2f}%"

    lines = [
        f"mFDR at matched coverage (validation curves): at ours' coverage "
        f"({100 * matched['ours_coverage']:.1f}%) and at 60%",
        "",
        "| method | mFDR at ours' coverage | mFDR at 60% coverage |",
        "|---|---|---|",
    ]
    for name, values in matched["mfdr"].items():
        lines.append(
            f"| {name} | {cell(values['ours_coverage'])} | {cell(values['goal_coverage'])} |"
        )
    return "\n".join(lines)
