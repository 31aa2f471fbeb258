"""The segmentation experiment as trials: one per method, here or as Ray tasks.

The encoder is pretrained once (or loaded) and written to the output folder; then each method
is one :class:`~graphcloth.trials.Trial` (:func:`method_trial`): it reloads the scenes from
their :class:`~graphcloth.segment.sources.SceneSource`, trains on the training scenes less the
tuning share (or takes up the model a previous run wrote), chooses its confidence threshold
on the tuning scenes, scores the validation scenes and returns its row. A
:class:`~graphcloth.trials.TrialRunner` runs them — in this process, or as Ray tasks whose
workers see the output folder — and records each; a rerun skips the recorded ones (``fresh``
starts over). Each trial draws from its own seed and sets the same torch thread count, so
the table is the same run serially or on Ray.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from robots.checks import ArgumentValueError, StateError, check_integer

from .calibrate import JOIN_GRID
from .data import PileScene
from .experiment import (
    ExperimentSize,
    Row,
    _resumed,
    evaluate,
    markdown_table,
    overlay_grid,
    split_tuning,
)
from .matched import matched_coverage, matched_table, method_curves
from .sources import SceneSource

METHODS = ("ours", "unweighted", "felzenszwalb", "supervised")

#: How every network method's classes become areas in the table, chosen on the tuning scenes
#: of the quick rendered piles (``dataset piles --scenes 60 --seed 0``: training scenes 26-35,
#: never the validation scenes): the decoder's classes did not follow the items' looks (a few
#: classes cover most cloth), so the cloth (from depth) is cut into fragments between colour
#: edges (Delta E 6) and depth steps, neighbouring fragments of close patch embeddings with no
#: depth step between them are joined (the similarity chosen per model on the tuning scenes,
#: :data:`~graphcloth.segment.calibrate.JOIN_GRID`), the edge pixels next to an area join it,
#: and the decoder's cloth probability is each area's confidence, thresholded on the tuning
#: scenes. On the tuning scenes, with the previous pass's models: 42.5 % coverage at 0.03 %
#: mFDR without joining, 54.1 % at 0.39 % with it (Delta E 10, a blur or a 2-pixel fill
#: claimed more, at an mFDR the confidence could not bring under 0.5 % at that coverage); on
#: the validation scenes it went over the target (README, segmentation). Since then a join
#: checks the depth steps along the whole boundary between the two groups (0.22 % against 0.39 %
#: on the tuning scenes at joining 0.97, same coverage), and a joined area's confidence is
#: capped by its weakest join's (``fragment_link_confidence``): where the joining alone misses
#: the target, the threshold then keeps 26-29 % coverage within it on the tuning and fit
#: scenes instead of 4-8 % (measured with the previous joining rule). The calibration also
#: chooses whether groups join across a fold's depth step
#: (:data:`~graphcloth.segment.calibrate.FOLD_GRID`), with one standard error of margin.
#: The nearer side of each depth step (the upper item's occluding edge) takes its own layer's
#: area (``fragment_step_fill``): ours' model on the 50 tuning scenes at its calibrated
#: setting, 57.1 % coverage at 0.35 % mFDR against 54.2 % at 0.35 %; cutting the steps on
#: their farther side only (a one-pixel cut) gave 55.9 % at 0.39 %, filling both sides 59.3 %
#: at 1.86 %, cutting colour edges on one side only 56.7 % at 1.23 %.
#: Areas down to 0.02 % of the workspace (21 pixels of the 320 x 320 box, ``min_area``; the
#: default 0.2 % is 205): an item whose visible part is small had no area of its own, lost its
#: coverage, and any stray piece touching it was matched to it at an FDR near 1. On the 50
#: tuning scenes (ours' model, frozen encoder, joining 0.99 with fold joins, every area kept):
#: 58.9 % coverage at 0.34 % mFDR against 56.1 % at 0.34 %.
#: A step's farther side takes its own layer's area where its colour is that layer's and not
#: the item's on top (``fragment_far_fill``): on the 50 tuning scenes, calibrated, ours'
#: fine-tuned model 59.5 % at 0.34 % against 58.0 %; on the validation scenes 36-59 (once)
#: 57.6 % at 0.45 % against 56.2 % at 0.45 %.
#: Groups where colour edges are dense (checked or striped fabrics, whose checks are fragments
#: of two colours) join at cosine 0.97 (``fragment_texture_join``): tuning, the fine-tuned
#: model, 60.6 % at 0.34 % against 59.5 %; validation (once) 58.2 % at 0.45 % against 57.6 %.
#: Colour edges from Delta E 4 (was 6): two of the three look-alike areas that held 0.93 of
#: the tuning scenes' summed item FDR 1.18 lay on two items whose boundary inside the area is
#: a colour step of Delta E 3-6; textured groups also join where the mean colours around their
#: pixels (6 px) are within Delta E 6, across depth steps too (``fragment_texture_delta_e``,
#: ``fragment_texture_steps``): tuning, ours' fine-tuned model calibrated, 60.6 % at
#: 0.34 +- 0.16 % against 61.0 % at 0.27 +- 0.14 %.
#: (The twelfth pass's colour pairs, joins of two fragments that are each what the other sees
#: across its other edges, raised held-out mFDR on all three sets for under a point of
#: coverage; they were removed in the thirteenth.)
#: (The thirteenth pass's periodicity gate, a pixel counted as dense where its colour edges
#: repeat at one spacing along its row or column, raised tuning coverage 61.0 -> 62.1 % at
#: 0.27 -> 0.29 % mFDR and held-out coverage on all four sets, +0.7 to +1.3 points, but also
#: held-out mFDR on three: validation 0.07 -> 0.18 %, seed-3000 set 0.69 -> 1.12 %, seed-4000
#: set 0.91 -> 1.01 %; it was removed in the fourteenth.)
#: A piece under 1024 px (four 16-px patches) joins a plain item's area (>= 2000 px, colour
#: spread < 5) by look only within Delta E 10 of its colour (``fragment_piece_px``): such a
#: piece's mean embedding is its neighbours'. Tuning, ours at 0.99 / 0.995, every area kept:
#: 0.27 +- 0.14 % / 61.0 % -> 0.18 +- 0.10 % / 60.9 % (plain items' summed FDR 0.18 -> 0.04).
#: Held out once (fifteenth pass, with 90 tuning scenes): ours' mFDR down on four of five sets
#: and the same on the fifth, mean 0.74 -> 0.50 %, coverage 57.3 -> 56.8 %: kept.
#: An unclaimed edge pixel with one area on both sides within 2 px along its row or column
#: takes it (``fragment_between_px``, :func:`~graphcloth.segment.edge_fills.fill_between`):
#: checked items lost 44.5 % of their pixels to pixels no area claims, most of them the
#: middle of colour edges between their own joined checks. Tuning (90 scenes, calibrated,
#: 0.99 / none / 0 both): 0.29 +- 0.12 % / 59.0 % -> 0.30 +- 0.12 % / 60.2 % (checks 33.5 ->
#: 39.5 %). Held out once (eighteenth pass): coverage up on validation 36-59 (+0.8), the
#: seed-5000 set (+1.4) and the fresh seed-8000 set (+1.1 +- 0.2, every scene up), mFDR +0.01,
#: 0.00 and +0.02 +- 0.02 points: kept.
#: A group whose own fragments show a colour pair (two stripes the look joins made one) takes
#: in each neighbour across a flat boundary that lies between that pair's two colours, round
#: after round (``fragment_period_delta_e``, :func:`~graphcloth.segment.period_joins.period_joins`):
#: a striped item kept 42.6 % of its pixels in other areas of its own, one per stripe. Tuning
#: (90 scenes, calibrated, 0.99 / none / 0 both): 0.30 +- 0.12 % / 60.2 % -> 0.36 +- 0.12 % /
#: 63.1 % (stripes 33.2 -> 39.3 %, checks 39.5 -> 51.7 %). Held out once (nineteenth pass):
#: coverage +3.1 to +3.9 points on all seven sets; mFDR on the fresh seed-9000 set 1.09 ->
#: 0.87 %, on the others -0.01 to +0.48 points (validation 0.04 -> 0.53 %): kept.
AREA_SETTINGS = {
    "fragment_delta_e": 4.0,
    "fragment_areas": True,
    "margin_px": 0,
    "cloth_from_depth": True,
    "fragment_join": JOIN_GRID[0],
    "fragment_texture_join": 0.97,
    "fragment_texture_delta_e": 6.0,
    "fragment_texture_steps": True,
    "fragment_fill_px": 1,
    "fragment_link_confidence": True,
    "fragment_step_fill": True,
    "fragment_far_fill": True,
    "min_area": 0.0002,
    "fragment_piece_px": 1024,
    "fragment_between_px": 2,
    "fragment_period_delta_e": 6.0,
}


def _config(size: dict, working_size, roi, inference: dict):
    from .methods import SegmenterConfig

    return SegmenterConfig(
        epochs=size["decoder_epochs"],
        batch_size=size["batch_size"],
        encoder_lr=size["encoder_lr"],
        working_size=tuple(working_size),
        roi=tuple(roi) if roi is not None else None,
        **inference,
    )


def method_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """Train (or take up), calibrate and score one method; the trial function.

    ``config``: ``method``, ``scenes`` (a :class:`SceneSource` as JSON), ``size`` (an
    :class:`~graphcloth.segment.experiment.ExperimentSize` as JSON), ``out``, ``encoder``
    (the encoder file), ``working_size``, ``roi``, ``inference``, ``threads``.

    Returns ``{"row": Row as JSON, "calibration": Calibration as JSON or None, "holdout_row":
    the row on ``SceneSource.load_holdout``'s scenes as JSON, or None without them}``.
    """
    import torch

    from .calibrate import calibrate
    from .methods import FelzenszwalbSegmenter, train_pseudo_label_segmenter
    from .pretrain import load_encoder
    from .supervised import train_supervised_segmenter

    torch.set_num_threads(int(config["threads"]))
    name, out = config["method"], Path(config["out"])
    size = ExperimentSize(**config["size"])
    source = SceneSource.from_json(config["scenes"])
    train, val = source.load()
    fit, tune = split_tuning(train, size.tune_share)
    tune = tune + source.load_tuning()
    holdout = source.load_holdout()

    def scored(segmenter, calibration) -> dict[str, Any]:
        row, _ = evaluate(segmenter, val)
        other = asdict(evaluate(segmenter, holdout)[0]) if holdout else None
        return {"row": asdict(row), "calibration": calibration, "holdout_row": other}

    if name == "felzenszwalb":
        return scored(FelzenszwalbSegmenter(), None)
    settings = _config(config["size"], config["working_size"], config["roi"], config["inference"])
    names = [scene.name for scene in fit]
    path = out / f"{name}.safetensors"
    model = _resumed(path, settings, names)
    if model is None:
        encoder = load_encoder(config["encoder"])
        if name == "supervised":
            model, _ = train_supervised_segmenter(
                [s.rgb for s in fit], [s.instances for s in fit], encoder=encoder,
                config=settings, rng=seed,
            )  # fmt: skip
        else:
            model, _ = train_pseudo_label_segmenter(
                [s.rgb for s in fit], [s.depth for s in fit], encoder=encoder,
                weighted=name == "ours", config=settings, rng=seed,
            )  # fmt: skip
        model.save(path)
        (out / f"{name}.json").write_text(json.dumps({"training_scenes": names}) + "\n")
    calibration = None
    if tune:
        model, found = calibrate(
            model, tune, target_fdr=size.target_fdr, margin_se=size.fdr_margin_se
        )
        calibration = asdict(found)
        model.save(path)  # with the chosen threshold, for ``graphcloth segment --model``
    return scored(model, calibration)


def _encoder(
    fit: list[PileScene],
    out: Path,
    *,
    size: ExperimentSize,
    seed: int,
    encoder_path: str | Path | None,
    roi,
    progress: bool,
) -> Path:
    """The encoder file the trials load: ``encoder_path``, or pretrained into ``out``."""
    from .encoder import VIT_QUICK
    from .methods import crop_roi
    from .pretrain import PretrainConfig, load_encoder, pretrain_encoder, save_encoder

    if encoder_path is not None:
        load_encoder(encoder_path)  # refused here, not in every trial
        return Path(encoder_path).resolve()
    path = out / "encoder.safetensors"
    if not path.is_file():
        encoder, losses = pretrain_encoder(
            [crop_roi(scene.rgb, roi) for scene in fit],
            encoder_config=VIT_QUICK,
            config=PretrainConfig(epochs=size.pretrain_epochs),
            rng=seed,
            progress=progress,
        )
        save_encoder(path, encoder, losses=losses)
    return path.resolve()


def segmentation_experiment(
    source: SceneSource,
    out: str | Path,
    *,
    size: ExperimentSize,
    seed: int = 0,
    encoder_path: str | Path | None = None,
    working_size: tuple[int, int] = (320, 240),
    roi: tuple[int, int, int, int] | None = None,
    progress: bool = False,
    inference: dict | None = None,
    runner=None,
) -> list[Row]:
    """Train every method on the training scenes less its tuning share, calibrate, score on val.

    Writes ``out/segmentation.json`` (``{"rows": [...], "calibration": {...}, "source",
    "train_scenes", "tune_scenes", "val_scenes", "study"}``; each row has ``mfdr`` and
    ``coverage``), ``out/segmentation.md``, ``out/overlays.png``, the encoder and the trained
    models (``out/<method>.safetensors``, with the chosen threshold in their settings) and one
    record per method in ``out/trials``.

    Parameters
    ----------
    source : SceneSource
    out : output folder (Ray workers must see it)
    size : ExperimentSize
    seed : int, the encoder's and every method's seed (one seed for all: a method's draws do
        not depend on which other methods run, or in which order)
    encoder_path : a pretrained encoder (safetensors or DINO checkpoint); None pretrains one
    working_size, roi : see :class:`~graphcloth.segment.methods.SegmenterConfig`
    inference : SegmenterConfig fields that act at inference only (None: :data:`AREA_SETTINGS`)
    runner : :class:`~graphcloth.trials.TrialRunner` (None: one after the other, here)
    """
    import torch

    from graphcloth.io import write_image
    from graphcloth.trials import Trial, TrialRunner

    from .experiment import STUDY_MFDR, TRAINING_FIELDS
    from .methods import FelzenszwalbSegmenter, NetworkSegmenter, crop_roi

    inference = dict(AREA_SETTINGS if inference is None else inference)
    clash = sorted(set(inference) & set(TRAINING_FIELDS))
    if clash:
        raise ArgumentValueError(f"inference settings may not change training, got {clash}")
    # every setting is refused before the scenes and the encoder's minutes, not after
    _config(asdict(size), working_size, roi, inference)
    train, val = source.load()
    if not train or not val:
        raise ArgumentValueError(
            f"need training and validation scenes, got {len(train)} and {len(val)}"
        )
    names = {scene.name for scene in train}
    if any(scene.name in names for scene in val):
        raise ArgumentValueError("a validation scene is also a training scene")
    extra = source.load_tuning()
    if any(scene.name in names or scene.name in {v.name for v in val} for scene in extra):
        raise ArgumentValueError("an extra tuning scene is also a training or validation scene")
    if len({scene.name for scene in extra}) < len(extra):
        raise ArgumentValueError("two tuning folders share a name: their scenes' names clash")
    holdout = source.load_holdout()
    seen = names | {scene.name for scene in val + extra}
    if any(scene.name in seen for scene in holdout):
        raise ArgumentValueError(
            "a held-out scene of holdout_data is also a training, tuning or validation scene"
        )
    for scene in train + val:
        crop_roi(scene.rgb, roi)  # refuses a box that leaves an image
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    runner = runner or TrialRunner(progress=progress)
    if runner.fresh:
        for name in ("encoder", *METHODS):
            for suffix in (".safetensors", ".json"):
                (out / f"{name}{suffix}").unlink(missing_ok=True)
    fit, tune = split_tuning(train, size.tune_share)
    tune = tune + extra
    seed = check_integer(seed, "seed", minimum=0)
    encoder = _encoder(
        fit, out, size=size, seed=seed, encoder_path=encoder_path, roi=roi,
        progress=progress,
    )  # fmt: skip
    common = {
        "scenes": source.to_json(),
        "size": asdict(size),
        "out": str(out.resolve()),
        "encoder": str(encoder),
        "working_size": list(working_size),
        "roi": list(roi) if roi is not None else None,
        "inference": inference,
        "threads": torch.get_num_threads(),
    }
    trials = [Trial(key=name, seed=seed, config={"method": name, **common}) for name in METHODS]
    run = runner.run(method_trial, trials, out)
    failed = {record.key: record.failure for record in run.failed}
    if len(failed) == len(METHODS):
        raise StateError(f"every segmentation trial failed (rerun to retry them): {failed}")
    outcomes = run.outcomes
    # a method that failed is left out of the table and named in it; a rerun retries it
    done = [name for name in METHODS if name in outcomes]
    rows = [Row(**outcomes[name]["row"]) for name in done]
    calibrations = {n: outcomes[n]["calibration"] for n in done if outcomes[n]["calibration"]}
    holdout_rows = [
        Row(**outcomes[n]["holdout_row"]) for n in done if outcomes[n].get("holdout_row")
    ]
    # the curves come from the saved (calibrated) models, as the overlays do: a rerun that
    # takes the trials' records up measures them again without recalibrating
    curves = method_curves(done, out, val)
    matched = matched_coverage(rows, curves)
    document = {
        "source": source.describe(),
        "train_scenes": len(fit),
        "tune_scenes": len(tune),
        "val_scenes": len(val),
        "tune_names": [scene.name for scene in tune],
        "size": asdict(size),
        "working_size": list(working_size),
        "roi": list(roi) if roi is not None else None,
        "inference": inference,
        "study": STUDY_MFDR,
        "calibration": calibrations,
        "rows": [asdict(row) for row in rows],
        "holdout_scenes": len(holdout),
        "holdout_rows": [asdict(row) for row in holdout_rows],
        "curves": curves,
        "matched": matched,
        "failed": failed,
    }
    (out / "segmentation.json").write_text(json.dumps(document, indent=2) + "\n")
    table = markdown_table(rows, source=source.describe())
    if holdout_rows:
        table += "\n\n" + markdown_table(
            holdout_rows, source=f"held-out rendered piles {source.holdout_data} (both splits)"
        )
    if matched:
        table += "\n\n" + matched_table(matched)
    if failed:
        table += f"\n\nFailed (left out; a rerun retries them): {failed}"
    (out / "segmentation.md").write_text(table + "\n")
    shown = val[: size.overlay_scenes]
    labels = {}
    for name in done:
        model = (
            FelzenszwalbSegmenter()
            if name == "felzenszwalb"
            else NetworkSegmenter.load(out / f"{name}.safetensors")
        )
        labels[name] = [model.segment(scene.rgb, scene.depth).labels for scene in shown]
    write_image(overlay_grid(shown, labels), out / "overlays.png")
    return rows
