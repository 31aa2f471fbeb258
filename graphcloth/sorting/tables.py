"""The sorting study's tables: markdown (``sorting.md``) and JSON rows (``result.json``)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graphcloth.sorting.experiment import (
    STUDY_ALL_VIEWS,
    STUDY_SECONDS_PER_ITEM,
    STUDY_SINGLE_VIEW,
    SortingResult,
    SortingRow,
)

__all__ = ["confusions_as_json", "markdown_tables", "rows_as_dicts"]


def _confusion_lines(result: SortingResult) -> list[str]:
    lines = ["## Items sorted, true category (rows) against predicted (columns)", ""]
    heads = list(result.categories)
    for protocol, matrices in result.confusions.items():
        for pair, matrix in matrices.items():
            wrong = int(matrix.sum() - np.trace(matrix))
            lines += [
                f"{protocol}, {pair}: {wrong} of {int(matrix.sum())} items wrong",
                "",
                "| true \\ predicted | " + " | ".join(heads) + " |",
                "|---" * (len(heads) + 1) + "|",
            ]
            lines += [
                f"| {category} | " + " | ".join(str(v) for v in row) + " |"
                for category, row in zip(result.categories, matrix.tolist(), strict=True)
            ]
            lines.append("")
    return lines


def markdown_tables(result: SortingResult, *, seconds_per_item: float) -> str:
    """One markdown table per protocol, the study's figures beside."""
    lines = []
    views_per_item = result.views // result.items
    for protocol in dict.fromkeys(r.protocol for r in result.rows):
        lines += [
            f"### {protocol}",
            "",
            f"| combination | single view % | all {views_per_item} views, closest view % "
            "| summed % | vote % | rescaled % |",
            "|---|---|---|---|---|---|",
        ]
        for r in (r for r in result.rows if r.protocol == protocol):
            many = [
                "-" if np.isnan(v) else f"{v:.2f}"
                for v in (
                    r.all_views,
                    r.all_views_summed,
                    r.all_views_vote,
                    r.all_views_rescaled,
                )
            ]
            lines.append(f"| {r.combination} | {r.single_view:.2f} | " + " | ".join(many) + " |")
        lines += [
            f"| *study (best combination)* | *{STUDY_SINGLE_VIEW:.2f}* | *{STUDY_ALL_VIEWS:.0f}* "
            "| | | |",
            "",
        ]
    lines += _confusion_lines(result)
    lines += [
        f"{result.items} items, {result.views} views. Seconds per item: "
        f"{seconds_per_item:.1f} s capture (simulation + rendering) + "
        f"{result.feature_seconds / result.items:.2f} s features and 1-NN of every protocol "
        f"(study: about {STUDY_SECONDS_PER_ITEM:.0f} s per item).",
        "",
    ]
    return "\n".join(lines)


def rows_as_dicts(rows: Sequence[SortingRow]) -> list[dict[str, object]]:
    """JSON-ready rows (NaN as None)."""
    return [
        {
            "protocol": r.protocol,
            "combination": r.combination,
            "single_view": r.single_view,
            "all_views": None if np.isnan(r.all_views) else r.all_views,
            "all_views_summed": None if np.isnan(r.all_views_summed) else r.all_views_summed,
            "all_views_vote": None if np.isnan(r.all_views_vote) else r.all_views_vote,
            "all_views_rescaled": (
                None if np.isnan(r.all_views_rescaled) else r.all_views_rescaled
            ),
        }
        for r in rows
    ]


def confusions_as_json(result: SortingResult) -> dict[str, object]:
    """JSON-ready confusion matrices: the category order and, per protocol and pair, rows of
    item counts (true category by row, predicted by column)."""
    return {
        "categories": list(result.categories),
        "matrices": {
            protocol: {pair: matrix.tolist() for pair, matrix in matrices.items()}
            for protocol, matrices in result.confusions.items()
        },
    }
