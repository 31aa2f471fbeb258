"""The bin-picking study in simulation: picks out of a cart per detection and motion, with the
study's figures beside.

Rows: (detection, motion) for detection in Felzenszwalb's segments (annotation-free), the
pixel detector trained on rendered carts (``learned``, the study's trained detector's row:
fitted once per experiment on carts of seeds :data:`~graphcloth.pipeline.bin_learned.TRAIN_SEED`
and up, written to ``out/models`` and read by every trial) and the renderer's labels
(``oracle``, an upper bound), motion the study's in-cart waypoints or the motion planner
alone. Trial ``t`` of an experiment seeded ``s`` fills cart seed ``s + t`` (every
row sees the same carts) and plans with ``rng = s + t + 1``. Each trial is one
:func:`~graphcloth.pipeline.bin_picking.run_bin_pick_episode`, run through
:class:`graphcloth.trials.TrialRunner` (one record per trial, resume, ``--fresh``, Ray).
Per row: picks, successes (exactly one item out of the cart), double and empty grasps, items
removed, simulated and wall seconds per pick; trials whose simulation diverged are counted
apart and left out.
"""

from __future__ import annotations

import argparse
from contextlib import ExitStack
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

import numpy as np

from graphcloth.pipeline.bin_config import MAX_SEED, BinPickConfig
from graphcloth.pipeline.bin_results import STUDY
from graphcloth.trials import Trial, TrialRunner
from robots.checks import ArgumentValueError, as_seed, check_integer

__all__ = [
    "BIN_COLUMNS",
    "BIN_ROWS",
    "FULL_BIN",
    "QUICK_BIN",
    "BinSize",
    "bin_pick_trial",
    "bin_picking_experiment",
    "bin_picking_markdown",
    "bin_picking_trials",
    "register_bin_experiment",
]

#: (detection, motion) of each row.
BIN_ROWS = (
    ("felzenszwalb", "waypoints"),
    ("felzenszwalb", "planner"),
    ("oracle", "waypoints"),
    ("oracle", "planner"),
    ("learned", "waypoints"),
    ("learned", "planner"),
)
BIN_COLUMNS = (
    "detection", "motion", "trials", "failed", "unstable", "items", "picks", "successes",
    "success_pct", "double_grasps", "empty_grasps", "dragged", "items_removed",
    "sim_s_per_pick",
    "wall_s_per_pick", "settle_s_per_cart", "views_moving", "bobbed", "pieces_choices",
    "unparted_choices", "near_wall_choices",
)  # fmt: skip


@dataclass(frozen=True)
class BinSize:
    """How big a bin-picking experiment is: trials per row, items per cart, mesh, images."""

    trials: int
    items: int
    edge_length: float
    image_size: tuple[int, int]
    rows: tuple[tuple[str, str], ...] = BIN_ROWS

    def __post_init__(self) -> None:
        check_integer(self.trials, "trials", minimum=1, maximum=10_000)
        check_integer(self.items, "items", minimum=1, maximum=60)
        for row in self.rows:
            if tuple(row) not in BIN_ROWS:
                raise ArgumentValueError(f"unknown row {row!r}; expected some of {BIN_ROWS}")


#: The study's 10 stress trials, with carts of 8 garments here (it had 65 a trial).
FULL_BIN = BinSize(trials=10, items=8, edge_length=0.05, image_size=(320, 240))
#: Minutes on 2 cores: one cart of 3 garments, Felzenszwalb with both motions, the oracle
#: with the waypoints.
QUICK_BIN = BinSize(trials=1, items=3, edge_length=0.05, image_size=(320, 240), rows=BIN_ROWS[:3])


def bin_pick_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One bin-picking episode: cart ``seed``, planning ``rng = seed + 1``; its result JSON."""
    import torch

    from graphcloth.pipeline.bin_picking import run_bin_pick_episode
    from graphcloth.pipeline.bin_scene import BinScene

    torch.set_num_threads(1)
    episode = BinPickConfig.from_mapping({**config["episode"], "seed": seed})
    with BinScene(episode) as scene:
        result = run_bin_pick_episode(scene, rng=seed + 1)
    return result.to_json()


def bin_picking_experiment(
    size: BinSize,
    *,
    rng: int = 0,
    config: BinPickConfig | None = None,
    runner: TrialRunner | None = None,
    out: str | Path | None = None,
    detector_carts: int = 20,
) -> list[dict[str, Any]]:
    """Run every row's trials; one dict per row (:data:`BIN_COLUMNS`).

    Parameters
    ----------
    size : BinSize
    rng : int
        The experiment's seed ``s`` (>= 0): trial ``t`` fills cart seed ``s + t``.
    config : BinPickConfig, optional
        Further episode settings (items, mesh, images, detection, motion and seed come from
        ``size``, the row and the trial).
    runner : TrialRunner, optional
        Default: serial, no progress bar.
    out : path, optional
        Where the trial records go (``out/trials``) and the learned rows' detector
        (``out/models``, fitted once and reused on resume); None keeps none (the detector
        then lives in a temporary folder for the run).
    detector_carts : int
        Rendered carts the ``learned`` rows' detector is fitted on (>= 1; seeds from
        :data:`~graphcloth.pipeline.bin_learned.TRAIN_SEED`, the experiment's items and
        images).
    """
    seed = as_seed(rng, name="bin_picking_experiment")
    base = BinPickConfig() if config is None else config
    base = replace(base, items=size.items, edge_length=size.edge_length, image_size=size.image_size)
    runner = TrialRunner(progress=False) if runner is None else runner
    check_integer(detector_carts, "detector_carts", minimum=1, maximum=10_000)
    with ExitStack() as stack:
        detector = None
        if any(detection == "learned" for detection, _ in size.rows):
            # no out: the detector lives for this run only
            folder = (
                Path(out) if out is not None else Path(stack.enter_context(TemporaryDirectory()))
            )
            detector = _fitted_detector(folder / "models", size, detector_carts)
        trials = []
        for detection, motion in size.rows:
            chosen = str(detector) if detection == "learned" else None
            row = replace(base, detection=detection, motion=motion, detector_file=chosen)
            episode = row.to_json()
            episode.pop("seed")
            for t in range(size.trials):
                trials.append(
                    Trial(f"{detection}-{motion}-s{seed + t}", seed + t, {"episode": episode})
                )
        run = runner.run(bin_pick_trial, trials, out)
    by_key = {record.key: record for record in run.records}
    rows = []
    for detection, motion in size.rows:
        records = [by_key[f"{detection}-{motion}-s{seed + t}"] for t in range(size.trials)]
        rows.append(_row(detection, motion, records))
    return rows


#: The per-trial table's columns: the row's and the cart's, then its scores.
TRIAL_COLUMNS = (
    "detection", "motion", "cart", "picks", "successes", "double_grasps", "empty_grasps",
    "dragged", "items_removed", "sim_s_per_pick", "wall_s_per_pick",
    "settle_s_per_cart", "views_moving", "bobbed", "pieces_choices", "unparted_choices",
    "near_wall_choices", "trial_wall_min",
)  # fmt: skip


def bin_picking_trials(size: BinSize, *, rng: int, out: str | Path) -> list[dict[str, Any]]:
    """One row per trial of an experiment run into ``out`` (:data:`TRIAL_COLUMNS`): each
    cart's picks, successes, double and empty grasps, simulated and wall seconds per pick, and
    the trial's wall minutes (its worker's, the whole episode); a failed or unstable trial
    counts no picks. Trials not run yet are left out."""
    from graphcloth.trials import load_records

    seed = as_seed(rng, name="bin_picking_trials")
    records = load_records(out)
    rows = []
    for detection, motion in size.rows:
        for t in range(size.trials):
            record = records.get(f"{detection}-{motion}-s{seed + t}")
            if record is None:
                continue
            row = _row(detection, motion, [record])
            row["cart"] = seed + t
            row["trial_wall_min"] = round(record.wall_time_s / 60.0, 1)
            rows.append({column: row[column] for column in TRIAL_COLUMNS})
    return rows


def _fitted_detector(folder: Path, size: BinSize, carts: int) -> Path:
    """The learned rows' pixel detector file in ``folder``: fitted on ``carts`` rendered carts
    of the experiment's items and images (seeds from ``TRAIN_SEED``), or the one a run
    before left there for the same training set."""
    import json

    from graphcloth.pipeline.bin_learned import TRAIN_SEED, PixelDetector, rendered_carts

    # the carts render with the default fall: a file fitted on another fall's carts is stale
    trained_on = {
        "carts": [TRAIN_SEED, TRAIN_SEED + carts], "items": size.items,
        "image_size": list(size.image_size), "edge_length": size.edge_length,
        "fall_air_drag": BinPickConfig().fall_air_drag,
    }  # fmt: skip
    path, about = folder / "bin_pixel_detector.pkl", folder / "bin_pixel_detector.json"
    if path.is_file() and about.is_file() and json.loads(about.read_text()) == trained_on:
        return path
    views = rendered_carts(
        range(TRAIN_SEED, TRAIN_SEED + carts), items=size.items, image_size=size.image_size,
        edge_length=size.edge_length,
    )  # fmt: skip
    PixelDetector.train(views, rng=0).save(path)
    about.write_text(json.dumps(trained_on))
    return path


def _row(detection: str, motion: str, records: list) -> dict[str, Any]:
    finished = [r.outcome for r in records if not r.failed]
    scored = [o for o in finished if o["unstable"] is None]
    picks = [p for o in scored for p in o["picks"]]
    executed = [p for p in picks if p["robot_time_s"] > 0]

    def mean(values) -> float | None:
        values = list(values)
        return round(float(np.mean(values)), 2) if values else None

    successes = sum(p["success"] for p in picks)
    return {
        "detection": detection,
        "motion": motion,
        "trials": len(records),
        "failed": len(records) - len(finished),
        "unstable": len(finished) - len(scored),
        "items": sum(o["items"] for o in scored),
        "picks": len(picks),
        "successes": successes,
        "success_pct": round(100.0 * successes / len(picks), 1) if picks else None,
        "double_grasps": sum(p["double"] for p in picks),
        "empty_grasps": sum(p["empty"] for p in picks),
        # one item held, more than one out of the cart
        "dragged": sum(len(p["held_items"]) == 1 and len(p["removed_items"]) > 1 for p in picks),
        "items_removed": sum(o["items"] - o["items_left"] for o in scored),
        "sim_s_per_pick": mean(p["robot_time_s"] for p in executed),
        "wall_s_per_pick": mean(p["wall_time_s"] for p in picks),
        # simulated seconds from the drop to the first picture; pictures taken at the rest cap
        "settle_s_per_cart": mean(o["settled_s"] for o in scored),
        "views_moving": sum(p.get("rest_note") is not None for p in picks),
        # picks whose first close held nothing and went lower (bob_step); picks chosen with
        # one garment's pieces joined (join_pieces)
        "bobbed": sum(p.get("bobs", 0) > 0 for p in picks),
        "pieces_choices": sum(p.get("pieces") is not None for p in picks),
        # picks chosen with the boxes whole after the parts kept no point (pinch_step), and at
        # the walls' fallback clearance (wall_fallback)
        "unparted_choices": sum(p.get("unparted", False) for p in picks),
        "near_wall_choices": sum(p.get("near_wall", False) for p in picks),
    }


def bin_picking_markdown(rows: list[dict[str, Any]], *, size: BinSize, seed: int) -> str:
    """The table as markdown, the protocol and the study's figures stated."""
    from graphcloth.learn.reports import markdown_table

    shown = [{k: ("-" if v is None else v) for k, v in row.items()} for row in rows]
    study = {
        "detection": "study (trained detector)", "motion": "waypoints", "trials": STUDY["trials"],
        "failed": "-", "unstable": "-", "items": STUDY["items"], "picks": "-", "successes": "-",
        "success_pct": STUDY["success_pct"], "double_grasps": STUDY["double_grasps"],
        "empty_grasps": "-", "dragged": "-", "items_removed": "-",
        "sim_s_per_pick": STUDY["seconds_per_pick"],
        "wall_s_per_pick": "-", "settle_s_per_cart": "-", "views_moving": "-", "bobbed": "-",
        "pieces_choices": "-", "unparted_choices": "-", "near_wall_choices": "-",
    }  # fmt: skip
    text = (
        f"# Bin picking in simulation ({size.trials} trial(s) per row, carts of {size.items} "
        f"garments, mesh {size.edge_length} m, images {size.image_size[0]}x"
        f"{size.image_size[1]}, cart seeds {seed}..{seed + size.trials - 1})\n\n"
        "A pick succeeds when exactly one item leaves the cart. Simulated MuJoCo episodes, "
        "not the study's real robot (its row: 650 items over 10 stress trials, seconds per "
        "pick of the real arm); `oracle` is the renderer's labels (an upper bound).\n\n"
    )
    return text + markdown_table([*shown, study], BIN_COLUMNS)


def register_bin_experiment(experiment_subparsers: argparse._SubParsersAction) -> None:
    """Add ``bin-picking`` to the ``graphcloth experiment`` sub-commands."""
    from graphcloth.cli.trials import add_trial_options

    parser = experiment_subparsers.add_parser(
        "bin-picking", help="bin picking: picks out of a cart per detection and motion"
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--seed", type=int, default=100, help="first trial's cart seed")
    parser.add_argument("--quick", action="store_true", help="minutes on 2 CPU cores")
    parser.add_argument("--trials", type=int, help="trials per row (overrides the size)")
    parser.add_argument("--items", type=int, help="garments per cart (overrides the size)")
    parser.add_argument(
        "--detection", action="append", choices=sorted({d for d, _ in BIN_ROWS}),
        help="keep only this detection's rows (repeatable; default every row of the size)",
    )  # fmt: skip
    parser.add_argument(
        "--motion", action="append", choices=sorted({m for _, m in BIN_ROWS}),
        help="keep only this motion's rows (repeatable; default every row of the size)",
    )  # fmt: skip
    parser.add_argument(
        "--config", type=Path, default=None,
        help="TOML or JSON file of BinPickConfig fields for every episode (items, mesh, "
        "images, detection, motion and seed come from the size, the row and the trial)",
    )  # fmt: skip
    parser.add_argument(
        "--detector-carts", type=int, default=20,
        help="rendered carts the learned rows' pixel detector is fitted on (seeds 1000000..)",
    )  # fmt: skip
    add_trial_options(parser)
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    import json

    from graphcloth.cli import UsageError
    from graphcloth.cli.trials import sized, trial_runner
    from graphcloth.learn.reports import markdown_table, write_csv
    from graphcloth.pipeline.provenance import provenance

    size = sized(QUICK_BIN if args.quick else FULL_BIN, trials=args.trials, items=args.items)
    for column, kept in enumerate((args.detection, args.motion)):
        if kept:
            size = replace(size, rows=tuple(r for r in size.rows if r[column] in kept))
    if not size.rows:
        raise UsageError("--detection and --motion leave no row of the experiment")
    try:
        check_integer(args.seed, "--seed", minimum=0, maximum=MAX_SEED - size.trials)
    except ValueError as error:
        raise UsageError(str(error)) from error
    config = None
    if args.config is not None:
        from graphcloth.pipeline.config import read_config_file

        try:
            config = BinPickConfig.from_mapping(read_config_file(args.config))
        except (TypeError, ValueError) as error:
            raise UsageError(str(error)) from error
    runner = trial_runner(args)
    try:
        check_integer(args.detector_carts, "--detector-carts", minimum=1, maximum=10_000)
    except ValueError as error:
        raise UsageError(str(error)) from error
    rows = bin_picking_experiment(
        size, rng=args.seed, config=config, runner=runner, out=args.out,
        detector_carts=args.detector_carts,
    )  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, args.out / "bin_picking.csv", columns=BIN_COLUMNS)
    trials = bin_picking_trials(size, rng=args.seed, out=args.out)
    write_csv(trials, args.out / "bin_picking_trials.csv", columns=TRIAL_COLUMNS)
    text = bin_picking_markdown(rows, size=size, seed=args.seed)
    text += "\n## Per trial\n\n" + markdown_table(
        [{k: ("-" if v is None else v) for k, v in row.items()} for row in trials], TRIAL_COLUMNS
    )
    (args.out / "bin_picking.md").write_text(text)
    record = {
        "rows": rows,
        "trials": trials,
        "size": asdict(size),
        "config": None if config is None else config.to_json(),
        "study": STUDY,
        "provenance": provenance(config=asdict(size), seeds={"experiment": args.seed}),
    }
    (args.out / "bin_picking.json").write_text(json.dumps(record, indent=1, default=str))
    print(text, end="")
    return 0
