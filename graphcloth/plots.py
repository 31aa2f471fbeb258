"""Results as pictures (matplotlib, Agg back end, PNG): each experiment's table beside the
study's figures, learning curves, and the motion benchmark's per-planner distributions.

``graphcloth report DIR`` (:func:`render_report`) draws whatever of these a finished or
partial output folder holds. The study's figures are real-robot (folding, flattening) or
DeepFashion2 (representations) results; ours are simulated / synthetic: the charts mark them
apart and their titles say so.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from robots.checks import ArgumentValueError

__all__ = [
    "STUDY_FLATTEN_SCORE",
    "STUDY_FOLD_CORRECT_PCT",
    "STUDY_REPRESENTATION_TOP1",
    "draw_learning_curve",
    "draw_motion_distributions",
    "draw_table_against_study",
    "render_report",
    "Report",
]

#: The study's folding table on a real Baxter: correctly picked-and-placed nodes, percent.
STUDY_FOLD_CORRECT_PCT = {"short-sleeve-top": 93.3, "long-sleeve-top": 90.0, "trousers": 100.0}
#: The study's flattening table on a real Baxter: mean score (1 is perfect).
STUDY_FLATTEN_SCORE = {"long-sleeve-top": 0.20, "short-sleeve-top": 0.52, "trousers": 0.39}
#: The study's Rep-fashion (DeepFashion2) linear-evaluation top-1, percent.
STUDY_REPRESENTATION_TOP1 = {
    "Masked RGB": 71.6, "Binary": 65.0, "Raw RGB": 54.1, "Skeleton graph": 52.4,
    "Contour graph": 48.6,
}  # fmt: skip


@dataclass(frozen=True)
class Report:
    """What :func:`render_report` drew: the PNG files, and the inputs it found none for."""

    figures: list[Path]
    missing: list[str]


def _pyplot():
    # Agg chosen here, where drawing starts, never at import (importing changes nothing).
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _number(value: object) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan  # "n/a" and "failed" cells: no bar


def draw_table_against_study(
    rows: Sequence[dict],
    *,
    label: str,
    value: str,
    study: dict[str, float],
    path: str | Path,
    title: str,
    ylabel: str,
) -> Path:
    """A bar per row (``row[value]``, named ``row[label]``) with the study's figure for the
    same name marked beside it as a black tick; rows without a number get no bar."""
    if not rows:
        raise ArgumentValueError(f"no rows to draw for {title!r}")
    plt = _pyplot()
    names = [str(row[label]) for row in rows]
    ours = [_number(row[value]) for row in rows]
    figure, axes = plt.subplots(figsize=(max(4.0, 1.3 * len(rows)), 3.6))
    positions = range(len(rows))
    axes.bar([p - 0.2 for p in positions], ours, width=0.4, label="ours (simulated / synthetic)")
    theirs = [study.get(name, math.nan) for name in names]
    axes.bar([p + 0.2 for p in positions], theirs, width=0.4, color="0.75", label="study")
    axes.set_xticks(list(positions), names, rotation=20, ha="right")
    axes.set_ylabel(ylabel)
    axes.set_title(title, fontsize=10)
    axes.legend(fontsize=8)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def draw_learning_curve(losses: Sequence[float], path: str | Path, *, title: str) -> Path:
    """Training loss per epoch, from a ``metrics.json``'s ``losses``."""
    if len(losses) == 0:
        raise ArgumentValueError(f"no losses to draw for {title!r}")
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(5, 3.4))
    axes.plot(range(1, len(losses) + 1), losses, marker="o", markersize=3)
    axes.set_xlabel("epoch")
    axes.set_ylabel("loss")
    axes.set_title(title)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def draw_motion_distributions(rows: Sequence[dict], path: str | Path) -> Path:
    """Per planner, box plots of total planning time (ms) and path length (rad) over the
    solved runs of ``bench motion`` rows; the success rate in each planner's label."""
    planners = sorted({row["planner"] for row in rows})
    if not planners:
        raise ArgumentValueError("no benchmark rows to draw")
    plt = _pyplot()
    figure, (times, lengths) = plt.subplots(1, 2, figsize=(9, 3.6))
    solved = {p: [r for r in rows if r["planner"] == p and _truthy(r["success"])] for p in planners}
    labels = [
        f"{p}\n{len(solved[p])}/{sum(r['planner'] == p for r in rows)} solved" for p in planners
    ]
    times.boxplot([[1e3 * float(r["total_time_s"]) for r in solved[p]] for p in planners])
    times.set_xticks(range(1, len(planners) + 1), labels)
    times.set_ylabel("plan + shortcut + timing (ms)")
    times.set_yscale("log")
    lengths.boxplot([[float(r["path_length"]) for r in solved[p]] for p in planners])
    lengths.set_xticks(range(1, len(planners) + 1), labels)
    lengths.set_ylabel("path length (rad)")
    figure.suptitle("Motion benchmark, per planner (solved runs)")
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def _truthy(value: object) -> bool:
    return value is True or str(value) == "True"


def _rows_from_trials(folder: Path) -> list[dict]:
    """Benchmark rows of a ``bench motion --records`` folder's finished trials."""
    rows = []
    for path in sorted((folder / "trials").glob("*.json")):
        record = json.loads(path.read_text())
        outcome = record.get("outcome") or {}
        rows.extend(outcome.get("rows", []))
    return rows


def render_report(folder: str | Path, *, out: str | Path | None = None) -> Report:
    """Draw every picture the output folder ``folder`` has the inputs for.

    Looks for ``fold.json`` and ``flatten.json`` (``experiment fold|flatten``),
    ``augmentations_<graph>.csv`` (a structure x feature heatmap), ``segmentation.json``,
    ``storage.json``, ``bin_picking.json`` and the sorting table's
    ``result.json`` (``experiment segmentation|storage|bin-picking|sorting``),
    ``representations.csv``, ``metrics.json`` files anywhere below (``train``), and motion
    benchmark rows: CSV files with a ``planner`` column (``bench motion --out``) or trial
    records with benchmark rows (``bench motion --records``).

    Parameters
    ----------
    folder : path
    out : path, optional
        Where the PNGs go (default ``folder/report``).

    Returns
    -------
    Report
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder} is not a folder")
    try:
        return _render_report(folder, out)
    except (UnicodeDecodeError, json.JSONDecodeError, csv.Error, KeyError, TypeError) as error:
        # a results file that is not the JSON / CSV a command writes: name it, not the parser
        raise ArgumentValueError(
            f"{folder}: a results file cannot be read ({type(error).__name__}: {error})"
        ) from error


def _render_report(folder: Path, out: str | Path | None) -> Report:
    out = folder / "report" if out is None else Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figures, missing = [], []
    for stem, value, study, ylabel in (
        ("fold", "correct_pct", STUDY_FOLD_CORRECT_PCT, "correct placements (%)"),
        ("flatten", "score_mean", STUDY_FLATTEN_SCORE, "flattening score (mean)"),
    ):
        table = folder / f"{stem}.json"
        if not table.exists():
            missing.append(table.name)
            continue
        figures.append(
            draw_table_against_study(
                json.loads(table.read_text())["rows"],
                label="category",
                value=value,
                study=study,
                path=out / f"{stem}.png",
                ylabel=ylabel,
                title=f"{stem}: ours (simulated) vs study (real Baxter)",
            )  # fmt: skip
        )
    representations = folder / "representations.csv"
    if representations.exists():
        with representations.open() as handle:
            rows = list(csv.DictReader(handle))
        figures.append(
            draw_table_against_study(
                rows,
                label="representation",
                value="linear_top1",
                study=STUDY_REPRESENTATION_TOP1,
                path=out / "representations.png",
                ylabel="linear top-1 (%)",
                title="ours (synthetic) vs study (DeepFashion2)",
            )  # fmt: skip
        )
    else:
        missing.append(representations.name)
    from graphcloth.learn.reports import draw_heatmap

    for grid in sorted(folder.glob("augmentations_*.csv")):
        with grid.open() as handle:
            cells = [
                row for row in csv.DictReader(handle) if not math.isnan(_number(row["linear_top1"]))
            ]
        if cells:
            path = out / f"{grid.stem}.png"
            draw_heatmap(cells, "linear_top1", path, title=f"MVGRL linear top-1 (%), {grid.stem}")
            figures.append(path)
    curves = sorted(folder.rglob("metrics.json"))
    for index, metrics in enumerate(curves):
        losses = json.loads(metrics.read_text()).get("losses", [])
        name = metrics.parent.name if metrics.parent != folder else "training"
        if losses:
            figures.append(
                draw_learning_curve(losses, out / f"losses_{index}_{name}.png", title=name)
            )
    if not curves:
        missing.append("metrics.json")
    # Trial records first: a --records folder often holds the same rows as its --out CSV.
    motion = _rows_from_trials(folder)
    for table in sorted(folder.glob("*.csv")) if not motion else []:
        with table.open() as handle:
            rows = list(csv.DictReader(handle))
        if rows and "planner" in rows[0] and "total_time_s" in rows[0]:
            motion.extend(rows)
    if motion:
        figures.append(draw_motion_distributions(motion, out / "motion.png"))
    else:
        missing.append("motion benchmark rows")
    for name, charts in _PILE_TABLES.items():
        table = folder / name
        document = json.loads(table.read_text()) if table.exists() else {}
        rows = document.get("rows") or []
        if name == "result.json" and not (rows and "protocol" in rows[0]):
            rows = []  # an episode's result, not the sorting table
        if not rows:
            missing.append(name)
            continue
        for stem, chart in charts.items():
            figures.append(chart(rows, out / f"{stem}.png"))
    return Report(figures=figures, missing=missing)


def _named(rows: Sequence[dict], *keys: str) -> list[dict]:
    return [{**row, "name": " / ".join(str(row[key]) for key in keys)} for row in rows]


def _study_of(rows: Sequence[dict], key: str, scale: float = 1.0) -> dict[str, float]:
    return {row["name"]: scale * row[key] for row in rows if row.get(key) is not None}


def _segmentation_chart(rows: Sequence[dict], path: Path) -> Path:
    named = [{**row, "mfdr_pct": 100 * row["mfdr"]} for row in _named(rows, "method")]
    return draw_table_against_study(
        named, label="name", value="mfdr_pct", study=_study_of(named, "study_mfdr", 100.0),
        path=path, ylabel="mFDR (%, lower is better)",
        title="segmentation: ours (rendered piles) vs study (real piles)",
    )  # fmt: skip


def _coverage_chart(rows: Sequence[dict], path: Path) -> Path:
    named = [{**row, "coverage_pct": 100 * row["coverage"]} for row in _named(rows, "method")]
    return draw_table_against_study(
        named, label="name", value="coverage_pct", study={}, path=path,
        ylabel="coverage (%, FDR is read beside it)", title="segmentation: coverage per item",
    )  # fmt: skip


def _storage_chart(rows: Sequence[dict], path: Path) -> Path:
    named = _named(rows, "table", "segmentation", "strategy")
    return draw_table_against_study(
        named, label="name", value="success_pct", study=_study_of(named, "study_pct"),
        path=path, ylabel="storage success (%)",
        title="storage: ours (simulated) vs study (real Baxter)",
    )  # fmt: skip


def _bin_picking_chart(rows: Sequence[dict], path: Path) -> Path:
    named = [{**row, "study_pct": 99.0} for row in _named(rows, "detection", "motion")]
    return draw_table_against_study(
        named, label="name", value="success_pct", study=_study_of(named, "study_pct"),
        path=path, ylabel="picks with exactly one item (%)",
        title="bin picking: ours (simulated) vs study (real robot, 650 items)",
    )  # fmt: skip


def _sorting_chart(protocol: str, column: str, study: float, ylabel: str):
    def chart(rows: Sequence[dict], path: Path) -> Path:
        named = _named([r for r in rows if r["protocol"].startswith(protocol)], "combination")
        return draw_table_against_study(
            named, label="name", value=column,
            study={row["name"]: study for row in named}, path=path, ylabel=ylabel,
            title=f"sorting, {protocol}: ours (simulated) vs study's best (real items)",
        )  # fmt: skip

    return chart


#: The pile experiments' tables (file in the output folder -> PNG stem -> chart).
_PILE_TABLES = {
    "segmentation.json": {"segmentation": _segmentation_chart, "coverage": _coverage_chart},
    "storage.json": {"storage": _storage_chart},
    "bin_picking.json": {"bin_picking": _bin_picking_chart},
    "result.json": {
        "sorting_single_view": _sorting_chart(
            "leave-one-out (image)", "single_view", 62.83, "single-view 1-NN accuracy (%)"
        ),
        "sorting_all_views": _sorting_chart(
            "train-test",
            "all_views_summed",
            100.0,
            "all views, summed rule (%)",
        ),
    },
}
