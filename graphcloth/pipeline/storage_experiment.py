"""The study's storage tables in simulation: storage success per segmentation and per grasp.

Table 1 analogue: segmentation method x storage success, grasping with the wrinkle strategy.
Table 2 analogue: grasp strategy x storage success, with one segmentation. Each row runs
``trials`` seeded storage episodes (:func:`~graphcloth.pipeline.storing.run_store_episode`):
trial ``t`` of an experiment seeded ``s`` builds pile seed ``s + t`` (every row sees the same
piles) and plans with ``rng = s + t + 1``. Per row: storage success (every item in the
basket), items stored, and per grasp the rates of success, empty, double and wrong-item
grasps, with the simulated robot time and the wall time per grasp. Episodes whose simulation
diverged are counted apart and left out of the rates.

Each (row, pile seed) is one :class:`~graphcloth.trials.Trial` (:func:`storage_trials`, run by
:func:`storage_trial`, which returns the episode's ``StoreResult.to_json()``), recorded under
``out/trials`` by a :class:`~graphcloth.trials.TrialRunner` (here or on Ray); the tables are
rebuilt from the records (:func:`storage_table`), so a stopped experiment resumes.

Rows run by name: ``felzenszwalb`` and ``oracle`` (the renderer's ground-truth labels: an
upper bound, not a method). The study's own method and its network baselines (ours,
unweighted pseudo-labels, supervised) need trained :class:`~graphcloth.segment.methods.
NetworkSegmenter` files (``models``: row name -> path; each trial loads its own, so Ray
workers need only the path); rows without one are reported as not run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from graphcloth.pipeline.store_config import StoreConfig
from graphcloth.trials import Trial, TrialRecord, TrialRun, TrialRunner
from robots.checks import ArgumentValueError, as_seed

__all__ = [
    "FULL_STORAGE",
    "NETWORK_ROWS",
    "QUICK_STORAGE",
    "SEGMENTATION_ROWS",
    "STORAGE_COLUMNS",
    "STRATEGY_ROWS",
    "STUDY_SEGMENTATION",
    "STUDY_STRATEGY",
    "StorageSize",
    "storage_experiment",
    "storage_markdown",
    "storage_table",
    "storage_trial",
    "storage_trials",
]

#: Table 1's rows (segmentation, grasping with the wrinkle strategy).
SEGMENTATION_ROWS = ("ours", "unweighted", "felzenszwalb", "supervised", "oracle")
#: Table 1's rows that need a trained segmenter (:class:`graphcloth.segment.methods.
#: NetworkSegmenter`; its saved name is the row name).
NETWORK_ROWS = ("ours", "unweighted", "supervised")
#: Table 2's rows (grasp strategy).
STRATEGY_ROWS = ("wrinkles", "chamfer", "filter_chain", "centroid", "highest")
#: The study's storage success (%, 50 real-robot trials per row) beside Table 1's rows: its
#: method, then its baselines STEGO / CGRSeg / HP (not the same methods as our rows).
STUDY_SEGMENTATION = {"ours": 94.0, "STEGO": 80.0, "CGRSeg": 74.0, "HP": 66.0}
#: The study's grasp-strategy comparison: 94 % with wrinkles, 76 % and 44 % with its two
#: grasp-point baselines.
STUDY_STRATEGY = {"wrinkles": 94.0, "baseline 1": 76.0, "baseline 2": 44.0}
STORAGE_COLUMNS = (
    "table", "segmentation", "strategy", "trials", "failed", "unstable", "success_pct",
    "items_stored",
    "grasps", "grasp_success_pct", "empty_pct", "double_pct", "wrong_item_pct",
    "robot_s_per_grasp", "wall_s_per_grasp", "study_pct",
)  # fmt: skip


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


def _row(table: str, segmentation: str, strategy: str, records: list, study: Any) -> dict:
    """A table row from the trials' records (outcomes: :meth:`StoreResult.to_json`)."""
    results = [r.outcome for r in records if not r.failed]
    scored = [r for r in results if r["unstable"] is None]
    grasps = [g for r in scored for g in r["grasps"]]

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
        "trials": len(records),
        "failed": len(records) - len(results),
        "unstable": len(results) - len(scored),
        "success_pct": pct(r["success"] for r in scored),
        "items_stored": mean(r["items_stored"] for r in scored),
        "grasps": len(grasps),
        "grasp_success_pct": pct(g["success"] for g in grasps),
        "empty_pct": pct(g["empty"] for g in grasps),
        "double_pct": pct(g["double"] for g in grasps),
        "wrong_item_pct": pct(g["wrong_item"] for g in grasps),
        "robot_s_per_grasp": mean(g["robot_time_s"] for g in grasps if g["robot_time_s"] > 0),
        "wall_s_per_grasp": mean(g["wall_time_s"] for g in grasps),
        "study_pct": study,
    }


def _not_run(table: str, segmentation: str, strategy: str, study: Any) -> dict:
    row = dict.fromkeys(STORAGE_COLUMNS, None)
    row.update(table=table, segmentation=segmentation, strategy=strategy, trials=0)
    row["study_pct"] = study
    return row


def _episode(size: StorageSize, config: StoreConfig | None) -> dict[str, Any]:
    base = StoreConfig() if config is None else config
    base = replace(base, items=size.items, edge_length=size.edge_length, image_size=size.image_size)
    return base.to_json()


def storage_trials(
    size: StorageSize,
    *,
    rng: int = 0,
    models: Mapping[str, str | Path] | None = None,
    strategy_segmentation: str = "felzenszwalb",
    segmentation_rows: Sequence[str] = SEGMENTATION_ROWS,
    strategy_rows: Sequence[str] = STRATEGY_ROWS,
    config: StoreConfig | None = None,
) -> list[Trial]:
    """One :class:`~graphcloth.trials.Trial` per (row, pile seed), run by :func:`storage_trial`.

    Keys ``"t1-<segmentation>-s<seed>"`` (Table 1, wrinkle grasps) and
    ``"t2-<strategy>-s<seed>"`` (Table 2); Table 2's wrinkle row with a segmentation that
    Table 1 runs is those same trials (no trial of its own). Rows that are neither a name of
    :data:`~graphcloth.pipeline.store_config.SEGMENTATIONS` nor given a model get no trial.

    Parameters
    ----------
    size : StorageSize
    rng : int
        The experiment's seed ``s`` (>= 0): trial ``t`` of every row is pile seed ``s + t``.
    models : mapping of str -> path, optional
        Trained segmenters (:meth:`graphcloth.segment.methods.NetworkSegmenter.save` files)
        by row name (``"ours"``, ``"unweighted"``, ``"supervised"``).
    strategy_segmentation : str
        Segmentation of Table 2's rows.
    segmentation_rows, strategy_rows : sequence of str
    config : StoreConfig, optional
        Further episode settings (items, mesh and images come from ``size``, the seed from the
        trial).
    """
    from graphcloth.pipeline.store_config import SEGMENTATIONS

    rng = as_seed(rng, name="storage_experiment")
    models = {name: str(path) for name, path in (models or {}).items()}
    if strategy_rows and not (
        strategy_segmentation in models or strategy_segmentation in SEGMENTATIONS
    ):
        raise ArgumentValueError(
            f"Table 2's segmentation {strategy_segmentation!r} is neither given a model nor one "
            f"of {SEGMENTATIONS}"
        )
    episode = _episode(size, config)
    rows = [("1", name, "wrinkles") for name in segmentation_rows]
    rows += [
        ("2", strategy_segmentation, strategy)
        for strategy in strategy_rows
        if not (strategy == "wrinkles" and strategy_segmentation in segmentation_rows)
    ]
    trials = []
    for table, segmentation, strategy in rows:
        if segmentation not in SEGMENTATIONS and segmentation not in models:
            continue
        label = segmentation if table == "1" else strategy
        for seed in range(rng, rng + size.trials):
            trials.append(
                Trial(
                    key=f"t{table}-{label}-s{seed}",
                    seed=seed,
                    config={
                        "table": table,
                        "segmentation": segmentation,
                        "strategy": strategy,
                        "model": models.get(segmentation),
                        "episode": episode,
                    },
                )
            )
    return trials


#: Segmenters loaded in this process, by file (a Ray worker loads each once).
_LOADED: dict[str, Any] = {}


def _load_segmenter(path: str):
    if path not in _LOADED:
        import torch

        from graphcloth.segment.methods import NetworkSegmenter

        torch.set_num_threads(1)
        _LOADED[path] = NetworkSegmenter.load(path).eval()
    return _LOADED[path]


def storage_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One storage episode: pile ``seed``, motion planning ``rng = seed + 1``.

    Returns
    -------
    dict
        :meth:`~graphcloth.pipeline.store_results.StoreResult.to_json`.
    """
    from graphcloth.pipeline.store_config import SEGMENTATIONS
    from graphcloth.pipeline.store_scene import StoreScene
    from graphcloth.pipeline.storing import run_store_episode

    segmentation = config["segmentation"]
    named = segmentation if segmentation in SEGMENTATIONS else "felzenszwalb"
    episode = StoreConfig.from_mapping(
        {**config["episode"], "seed": seed, "segmentation": named, "strategy": config["strategy"]}
    )
    segmenter = None if config["model"] is None else _load_segmenter(config["model"])
    with StoreScene(episode) as scene:
        result = run_store_episode(scene, segmenter=segmenter, rng=seed + 1)
    return result.to_json()


def storage_table(
    run: TrialRun,
    *,
    strategy_segmentation: str = "felzenszwalb",
    segmentation_rows: Sequence[str] = SEGMENTATION_ROWS,
    strategy_rows: Sequence[str] = STRATEGY_ROWS,
) -> list[dict]:
    """Both tables from the trials' records: one dict per row (:data:`STORAGE_COLUMNS`);
    a row with no trial is reported as not run."""
    groups: dict[tuple[str, str, str], list[TrialRecord]] = {}
    for record in run.records:
        key = (record.config["table"], record.config["segmentation"], record.config["strategy"])
        groups.setdefault(key, []).append(record)
    rows = []
    for name in segmentation_rows:
        study = STUDY_SEGMENTATION.get(name)
        records = groups.get(("1", name, "wrinkles"))
        rows.append(
            _row("1", name, "wrinkles", records, study)
            if records
            else _not_run("1", name, "wrinkles", study)
        )
    for strategy in strategy_rows:
        study = STUDY_STRATEGY.get(strategy)
        records = groups.get(("2", strategy_segmentation, strategy))
        if strategy == "wrinkles" and strategy_segmentation in segmentation_rows:
            records = groups.get(("1", strategy_segmentation, "wrinkles"))
        rows.append(
            _row("2", strategy_segmentation, strategy, records, study)
            if records
            else _not_run("2", strategy_segmentation, strategy, study)
        )
    return rows


def storage_experiment(
    size: StorageSize,
    *,
    rng: int = 0,
    models: Mapping[str, str | Path] | None = None,
    strategy_segmentation: str = "felzenszwalb",
    segmentation_rows: Sequence[str] = SEGMENTATION_ROWS,
    strategy_rows: Sequence[str] = STRATEGY_ROWS,
    config: StoreConfig | None = None,
    out: str | Path | None = None,
    runner: TrialRunner | None = None,
) -> tuple[list[dict], TrialRun]:
    """Run both storage tables (:func:`storage_trials`, then :func:`storage_table`).

    Parameters
    ----------
    size, rng, models, strategy_segmentation, segmentation_rows, strategy_rows, config
        As in :func:`storage_trials`.
    out : path, optional
        Output folder: each trial is recorded in ``out/trials/<key>.json`` as it finishes,
        and the trials already recorded there are not run again.
    runner : TrialRunner, optional
        Serially in this process (default, no progress bar) or on Ray.

    Returns
    -------
    rows : list of dict
    run : TrialRun
        Every trial's record.
    """
    rows = {
        "strategy_segmentation": strategy_segmentation,
        "segmentation_rows": tuple(segmentation_rows),
        "strategy_rows": tuple(strategy_rows),
    }
    trials = storage_trials(size, rng=rng, models=models, config=config, **rows)
    runner = TrialRunner(progress=False) if runner is None else runner
    run = runner.run(storage_trial, trials, out)
    return storage_table(run, **rows), run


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
