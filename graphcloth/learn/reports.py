"""Experiment reports: markdown tables, CSV files and an accuracy heatmap (PNG, OpenCV)."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from robots.checks import ArgumentValueError


def write_csv(
    rows: Sequence[dict[str, object]], path: str | Path, *, columns: Sequence[str] | None = None
) -> Path:
    """Write rows as a CSV file with a header; returns the path.

    Parameters
    ----------
    rows
        Dicts keyed by column name.
    path
        The file; its folder is created if needed.
    columns
        Column order; default the keys of the first row. Rows may leave columns out (empty
        cells).

    Raises
    ------
    ArgumentValueError
        If there are no rows, or a row has a key that is not a column.
    """
    if not rows:
        raise ArgumentValueError("no rows to write")
    fieldnames = list(rows[0]) if columns is None else list(columns)
    for row in rows:
        extra = set(row) - set(fieldnames)
        if extra:
            raise ArgumentValueError(f"row has keys that are not columns: {sorted(extra)}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fieldnames)
        writer.writeheader()
        writer.writerows(rows)
    return path


def markdown_table(rows: Sequence[dict[str, object]], columns: Sequence[str]) -> str:
    """A GitHub markdown table of ``columns`` of ``rows``."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(str(row[c]) for c in columns) + " |" for row in rows]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Grid:
    """A structure x feature table of one value.

    Attributes
    ----------
    structures, features
        Row and column names, in the order the rows first name them.
    values : (S, F) float64
        The value of each (structure, feature), NaN where no row gives it.
    """

    structures: list[str]
    features: list[str]
    values: np.ndarray


def grid_table(rows: Sequence[dict[str, object]], value: str) -> Grid:
    """The structure x feature grid of ``value`` from rows with "structure" and "feature" keys."""
    structures = list(dict.fromkeys(str(r["structure"]) for r in rows))
    features = list(dict.fromkeys(str(r["feature"]) for r in rows))
    grid = np.full((len(structures), len(features)), np.nan)
    for r in rows:
        grid[structures.index(str(r["structure"])), features.index(str(r["feature"]))] = float(
            r[value]
        )
    return Grid(structures, features, grid)


def grid_markdown(rows: Sequence[dict[str, object]], value: str) -> str:
    """The structure x feature grid of ``value`` as a markdown table."""
    table = grid_table(rows, value)
    structures, features, grid = table.structures, table.features, table.values
    lines = ["| structure \\ feature | " + " | ".join(features) + " |"]
    lines.append("|" + "---|" * (len(features) + 1))
    for name, values in zip(structures, grid, strict=True):
        cells = ["—" if np.isnan(v) else f"{v:.1f}" for v in values]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def draw_heatmap(
    rows: Sequence[dict[str, object]], value: str, path: str | Path, *, title: str
) -> None:
    """Heatmap PNG of the grid: one cell per (structure, feature), labelled with its value."""
    table = grid_table(rows, value)
    structures, features, grid = table.structures, table.features, table.values
    cell_w, cell_h, left, top = 120, 48, 150, 90
    width, height = left + cell_w * len(features), top + cell_h * len(structures) + 10
    canvas = np.full((height, width, 3), 255, np.uint8)
    finite = grid[np.isfinite(grid)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    span = high - low if high > low else 1.0
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(canvas, title, (10, 24), font, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    for j, name in enumerate(features):
        x = left + j * cell_w + 4
        for k, part in enumerate(name.split(" + ")):
            cv2.putText(canvas, part, (x, 48 + 16 * k), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
    for i, name in enumerate(structures):
        y = top + i * cell_h
        cv2.putText(canvas, name, (8, y + 30), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        for j in range(len(features)):
            x = left + j * cell_w
            v = grid[i, j]
            ink = (0, 0, 0)
            if np.isnan(v):
                colour = (220, 220, 220)
            else:
                level = np.uint8(round(255 * (v - low) / span))
                bgr = cv2.applyColorMap(np.array([[level]], np.uint8), cv2.COLORMAP_VIRIDIS)[0, 0]
                colour = tuple(int(c) for c in bgr)
                # Viridis is dark below about 60% of its range: write white on it.
                ink = (255, 255, 255) if level < 150 else (0, 0, 0)
            cv2.rectangle(canvas, (x, y), (x + cell_w - 2, y + cell_h - 2), colour, -1)
            label = "n/a" if np.isnan(v) else f"{v:.1f}"
            cv2.putText(canvas, label, (x + 36, y + 30), font, 0.55, ink, 1, cv2.LINE_AA)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), canvas):
        raise OSError(f"could not write {path}")
