"""The study's storage tables in simulation: storage success per segmentation and per grasp.

Table 1 analogue: segmentation method x storage success, grasping with the wrinkle strategy.
Table 2 analogue: grasp strategy x storage success, with one segmentation. Each row runs
``trials`` seeded storage episodes (:func:`~graphcloth.pipeline.storing.run_store_episode`):
trial ``t`` of an experiment seeded ``s`` builds pile seed ``s + t`` (every row sees the same
piles) and plans with ``rng = s + t + 1``. Per row: storage success (every item in the
basket), items stored, and per grasp the rates of success, empty, double and wrong-item
grasps, with the simulated robot time and the wall time per grasp. Episodes whose simulation
diverged are counted apart and left out of the rates.

Rows run by name: ``felzenszwalb`` and ``oracle`` (the renderer's ground-truth labels: an
upper bound, not a method). The study's own method and its network baselines (ours,
unweighted pseudo-labels, supervised) need trained :class:`~graphcloth.segment.methods.
NetworkSegmenter` models: pass them in ``segmenters`` (name -> object with ``segment``);
rows without one are reported as not run.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from graphcloth.pipeline.store_config import StoreConfig
from robots.checks import ArgumentValueError, as_seed

__all__ = [
    "FULL_STORAGE",
    "QUICK_STORAGE",
    "SEGMENTATION_ROWS",
    "STORAGE_COLUMNS",
    "STRATEGY_ROWS",
    "STUDY_SEGMENTATION",
    "STUDY_STRATEGY",
    "StorageSize",
    "register_storage_experiment",
    "storage_experiment",
    "storage_markdown",
]

#: Table 1's rows (segmentation, grasping with the wrinkle strategy).
SEGMENTATION_ROWS = ("ours", "unweighted", "felzenszwalb", "supervised", "oracle")
#: Table 2's rows (grasp strategy).
STRATEGY_ROWS = ("wrinkles", "chamfer", "filter_chain", "centroid", "highest")
#: The study's storage success (%, 50 real-robot trials per row) beside Table 1's rows: its
#: method, then its baselines STEGO / CGRSeg / HP (not the same methods as our rows).
STUDY_SEGMENTATION = {"ours": 94.0, "STEGO": 80.0, "CGRSeg": 74.0, "HP": 66.0}
#: The study's grasp-strategy comparison: 94 % with wrinkles, 76 % and 44 % with its two
#: grasp-point baselines.
STUDY_STRATEGY = {"wrinkles": 94.0, "baseline 1": 76.0, "baseline 2": 44.0}
STORAGE_COLUMNS = (
    "table", "segmentation", "strategy", "trials", "unstable", "success_pct", "items_stored",
    "grasps", "grasp_success_pct", "empty_pct", "double_pct", "wrong_item_pct",
    "robot_s_per_grasp", "wall_s_per_grasp", "study_pct",
)  # fmt: skip


#: What ``storage.json`` keeps of each trial.
_TRIAL_KEYS = ("success", "items_stored", "items", "grasps", "wall_time_s", "stopped")


@dataclass(frozen=True)
class StorageSize:
    """How big a storage experiment is: trials per row, items per pile, mesh and images."""

    trials: int
    items: int
    edge_length: float
    image_size: tuple[int, int]

    def __post_init__(self) -> None:
        if self.trials < 1 or not 1 <= self.items <= 7:
            raise ArgumentValueError(f"need trials >= 1 and 1 <= items <= 7, got {self}")


#: The study's size: 50 trials per row of the 7-item reference pile.
FULL_STORAGE = StorageSize(trials=50, items=7, edge_length=0.05, image_size=(320, 240))
#: CI size: one trial per row of a 2-item pile, coarse mesh, small images.
QUICK_STORAGE = StorageSize(trials=1, items=2, edge_length=0.08, image_size=(160, 120))


def _row(table: str, segmentation: str, strategy: str, results: list, study: Any) -> dict:
    scored = [r for r in results if r.episode.scored]
    grasps = [g for r in scored for g in r.grasps]

    def pct(values) -> float | None:
        values = list(values)
        return round(100.0 * float(np.mean(values)), 1) if values else None

    def mean(values) -> float | None:
        values = list(values)
        return round(float(np.mean(values)), 2) if values else None

    return {
        "table": table,
        "segmentation": segmentation,
        "strategy": strategy,
        "trials": len(results),
        "unstable": len(results) - len(scored),
        "success_pct": pct(r.success for r in scored),
        "items_stored": mean(r.items_stored for r in scored),
        "grasps": len(grasps),
        "grasp_success_pct": pct(g.success for g in grasps),
        "empty_pct": pct(g.empty for g in grasps),
        "double_pct": pct(g.double for g in grasps),
        "wrong_item_pct": pct(g.wrong_item for g in grasps),
        "robot_s_per_grasp": mean(g.robot_time_s for g in grasps if g.robot_time_s > 0),
        "wall_s_per_grasp": mean(g.wall_time_s for g in grasps),
        "study_pct": study,
    }


def _not_run(table: str, segmentation: str, strategy: str, study: Any) -> dict:
    row = dict.fromkeys(STORAGE_COLUMNS, None)
    row.update(table=table, segmentation=segmentation, strategy=strategy, trials=0)
    row["study_pct"] = study
    return row


def storage_experiment(
    size: StorageSize,
    *,
    rng: int = 0,
    segmenters: Mapping[str, Any] | None = None,
    strategy_segmentation: str = "felzenszwalb",
    segmentation_rows: Sequence[str] = SEGMENTATION_ROWS,
    strategy_rows: Sequence[str] = STRATEGY_ROWS,
    config: StoreConfig | None = None,
    on_trial=None,
) -> list[dict]:
    """Run both storage tables; returns one dict per row (:data:`STORAGE_COLUMNS`).

    Parameters
    ----------
    size : StorageSize
    rng : int
        The experiment's seed ``s`` (>= 0): trial ``t`` builds pile seed ``s + t``.
    segmenters : mapping of str -> segmenter, optional
        Trained segmentation models by row name (``"ours"``, ``"unweighted"``,
        ``"supervised"``); rows named neither here nor in
        :data:`~graphcloth.pipeline.store_config.SEGMENTATIONS` are reported as not run.
    strategy_segmentation : str
        Segmentation of Table 2's rows (a name of ``segmenters`` or of ``SEGMENTATIONS``).
    segmentation_rows, strategy_rows : sequence of str
        The rows to run.
    config : StoreConfig, optional
        Further episode settings (items, mesh, images and seed come from ``size`` and the
        trial).
    on_trial : callable, optional
        Called with (row name, trial, StoreResult) after each episode (progress).

    Returns
    -------
    list of dict
    """
    from graphcloth.pipeline.store_config import SEGMENTATIONS
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.pipeline.storing import run_store_episode

    rng = as_seed(rng, name="storage_experiment")
    segmenters = dict(segmenters or {})
    base = StoreConfig() if config is None else config
    base = replace(base, items=size.items, edge_length=size.edge_length, image_size=size.image_size)

    def available(name: str) -> bool:
        return name in segmenters or name in SEGMENTATIONS

    def run_row(segmentation: str, strategy: str, label: str) -> list:
        results = []
        for trial in range(size.trials):
            named = segmentation if segmentation in SEGMENTATIONS else "felzenszwalb"
            trial_config = replace(base, seed=rng + trial, segmentation=named, strategy=strategy)
            with StoreScene(trial_config) as scene:
                result = run_store_episode(
                    scene, segmenter=segmenters.get(segmentation), rng=rng + trial + 1
                )
            results.append(result)
            if on_trial is not None:
                on_trial(label, trial, result)
        return results

    rows = []
    for name in segmentation_rows:
        study = STUDY_SEGMENTATION.get(name)
        if not available(name):
            rows.append(_not_run("1", name, "wrinkles", study))
            continue
        rows.append(_row("1", name, "wrinkles", run_row(name, "wrinkles", name), study))
    if not available(strategy_segmentation):
        raise ArgumentValueError(
            f"Table 2's segmentation {strategy_segmentation!r} is neither given in segmenters "
            f"nor one of {SEGMENTATIONS}"
        )
    for strategy in strategy_rows:
        study = STUDY_STRATEGY.get(strategy)
        if strategy == "wrinkles" and strategy_segmentation in segmentation_rows:
            # the same episodes as Table 1's row of that segmentation
            same = next(r for r in rows if r["segmentation"] == strategy_segmentation)
            rows.append({**same, "table": "2", "study_pct": study})
            continue
        results = run_row(strategy_segmentation, strategy, strategy)
        rows.append(_row("2", strategy_segmentation, strategy, results, study))
    return rows


def storage_markdown(rows: list[dict], *, size: StorageSize, seed: int) -> str:
    """Both tables as markdown, with the protocol and the study's figures stated."""
    from graphcloth.learn.reports import markdown_table

    def shown(row: dict) -> dict:
        empty = "not run" if row["trials"] == 0 else "-"
        return {k: (empty if v is None and k != "study_pct" else v) for k, v in row.items()}

    one = [shown(r) for r in rows if r["table"] == "1"]
    two = [shown(r) for r in rows if r["table"] == "2"]
    text = (
        f"# Storage in simulation ({size.trials} trial(s) per row, {size.items}-item piles, "
        f"mesh {size.edge_length} m, images {size.image_size[0]}x{size.image_size[1]}, "
        f"pile seeds {seed}..{seed + size.trials - 1})\n\n"
        "Success: every item ends inside the basket. Simulated MuJoCo episodes, not the "
        "study's real Baxter; `oracle` is the renderer's ground-truth labels (an upper "
        "bound).\n\n## Table 1: segmentation x storage success (wrinkle grasps)\n\n"
    )
    text += markdown_table(one, STORAGE_COLUMNS)
    text += (
        "\nThe study (50 real trials per row): ours 94 %, STEGO 80 %, CGRSeg 74 %, HP 66 %.\n"
        "\n## Table 2: grasp strategy x storage success\n\n"
    )
    text += markdown_table(two, STORAGE_COLUMNS)
    text += "\nThe study: wrinkles 94 %, its grasp-point baselines 76 % and 44 %.\n"
    return text


def register_storage_experiment(experiment_subparsers: argparse._SubParsersAction) -> None:
    """Add ``storage`` to the ``graphcloth experiment`` sub-commands."""
    parser = experiment_subparsers.add_parser(
        "storage", help="storage tables: segmentation and grasp strategy x storage success"
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="first trial's pile seed")
    parser.add_argument("--quick", action="store_true", help="minutes on 2 CPU cores")
    parser.add_argument("--trials", type=int, help="trials per row (overrides the size)")
    parser.add_argument("--items", type=int, help="items per pile (overrides the size)")
    parser.set_defaults(func=_run_storage)


def _run_storage(args: argparse.Namespace) -> int:
    import json

    from graphcloth.cli import UsageError
    from graphcloth.learn.reports import write_csv
    from graphcloth.pipeline.provenance import provenance

    size = QUICK_STORAGE if args.quick else FULL_STORAGE
    try:
        size = replace(
            size,
            trials=size.trials if args.trials is None else args.trials,
            items=size.items if args.items is None else args.items,
        )
    except ValueError as error:
        raise UsageError(str(error)) from error
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")

    trials: list[dict] = []

    def progress(label: str, trial: int, result) -> None:
        document = result.to_json()
        trials.append({"row": label, "trial": trial, **{k: document[k] for k in _TRIAL_KEYS}})
        print(
            f"{label} trial {trial}: stored {result.items_stored}/{result.items} "
            f"in {len(result.grasps)} grasps, {result.episode.wall_time_s:.0f} s",
            flush=True,
        )

    rows = storage_experiment(size, rng=args.seed, on_trial=progress)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, args.out / "storage.csv", columns=STORAGE_COLUMNS)
    text = storage_markdown(rows, size=size, seed=args.seed)
    (args.out / "storage.md").write_text(text)
    record = {
        "rows": rows,
        "trials": trials,
        "size": asdict(size),
        "provenance": provenance(config=asdict(size), seeds={"experiment": args.seed}),
    }
    (args.out / "storage.json").write_text(json.dumps(record, indent=1, default=str))
    print(text, end="")
    return 0
