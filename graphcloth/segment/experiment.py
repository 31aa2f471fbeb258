"""``graphcloth experiment segmentation``: the study's Table 1 analogue on pile images.

Every method is trained on the training scenes only and scored on the validation scenes
(:mod:`graphcloth.segment.metrics`); nothing about the validation scenes enters any choice
(the thresholds are fixed in :class:`~graphcloth.segment.methods.SegmenterConfig`). The table
is written as markdown and JSON (``mfdr`` and ``coverage`` per method) beside the study's
figures (real photographs of real piles, their protocol; ours are simulated or synthetic
scenes), with a PNG of every method's areas on the same validation scenes.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from robots.checks import ArgumentValueError, as_generator

from .data import PileScene
from .interface import Segmenter
from .metrics import score_image, summarise

# The study's Table 1 (mFDR on its real piles); the row each of ours stands beside.
STUDY_MFDR = {"ours": 0.0, "STEGO": 0.0323, "HP": 0.0513, "CGRSeg": 0.0424}
STUDY_ROW = {
    "ours": "ours",
    "unweighted": "STEGO / HP",
    "felzenszwalb": None,
    "supervised": "CGRSeg",
}
ANNOTATION_FREE = {"ours": True, "unweighted": True, "felzenszwalb": True, "supervised": False}


@dataclass(frozen=True)
class ExperimentSize:
    """Scenes and training lengths.

    Attributes
    ----------
    train_scenes, val_scenes : int, used when scenes are synthetic (a dataset brings its split)
    pretrain_epochs : int, encoder pretraining epochs
    decoder_epochs : int, decoder training epochs (the study: 50)
    batch_size : int, decoder batch (the study: 16; quick runs take 4, for 4 times the steps)
    encoder_lr : float, encoder fine-tuning rate (the study: 1e-4; quick runs freeze it: 0)
    overlay_scenes : int, validation scenes drawn in the overlay PNG
    """

    train_scenes: int
    val_scenes: int
    pretrain_epochs: int
    decoder_epochs: int
    batch_size: int = 16
    encoder_lr: float = 1e-4
    overlay_scenes: int = 3


QUICK = ExperimentSize(
    train_scenes=24,
    val_scenes=24,
    pretrain_epochs=100,
    decoder_epochs=100,
    batch_size=4,
    encoder_lr=0.0,
)
FULL = ExperimentSize(train_scenes=640, val_scenes=440, pretrain_epochs=100, decoder_epochs=50)


@dataclass(frozen=True)
class Row:
    """One method's line of the table (see :class:`~graphcloth.segment.metrics.Summary`)."""

    method: str
    annotation_free: bool
    mfdr: float
    coverage: float
    covered_share: float
    mfdr_covered: float
    miou: float
    pixel_accuracy: float
    unmatched_share: float
    ms_per_frame: float
    study_row: str | None
    study_mfdr: float | None


def evaluate(segmenter: Segmenter, scenes: list[PileScene]) -> tuple[Row, list[np.ndarray]]:
    """Score ``segmenter`` on ``scenes``; returns its row and its label images."""
    labels, scores, elapsed = [], [], 0.0
    for scene in scenes:
        start = time.perf_counter()
        found = segmenter.segment(scene.rgb, scene.depth)
        elapsed += time.perf_counter() - start
        labels.append(found.labels)
        scores.append(score_image(found.labels, scene.instances))
    s = summarise(scores)
    study = STUDY_ROW.get(segmenter.name)
    study_mfdr = None
    if study is not None:
        study_mfdr = min(STUDY_MFDR[name.strip()] for name in study.split("/"))
    row = Row(
        method=segmenter.name,
        annotation_free=ANNOTATION_FREE.get(segmenter.name, True),
        mfdr=s.mfdr,
        coverage=s.coverage,
        covered_share=s.covered_share,
        mfdr_covered=s.mfdr_covered,
        miou=s.miou,
        pixel_accuracy=s.pixel_accuracy,
        unmatched_share=s.unmatched_share,
        ms_per_frame=1000.0 * elapsed / len(scenes),
        study_row=study,
        study_mfdr=study_mfdr,
    )
    return row, labels


def train_methods(
    train: list[PileScene],
    *,
    size: ExperimentSize,
    rng: int | np.random.Generator = 0,
    encoder_path: str | Path | None = None,
    out: Path | None = None,
    working_size: tuple[int, int] = (320, 240),
    roi: tuple[int, int, int, int] | None = None,
    progress: bool = False,
) -> list[Segmenter]:
    """Pretrain (or load) the encoder and train every method on ``train``.

    The encoder is pretrained on the training images' ``roi`` (the whole images when None).
    """
    from .encoder import VIT_QUICK
    from .methods import (
        FelzenszwalbSegmenter,
        SegmenterConfig,
        crop_roi,
        train_pseudo_label_segmenter,
        train_supervised_segmenter,
    )
    from .pretrain import PretrainConfig, load_encoder, pretrain_encoder, save_encoder

    rng = as_generator(rng, name="train_methods")
    # the sizes are checked before the encoder's minutes of pretraining, not after
    SegmenterConfig(working_size=working_size, roi=roi)
    for scene in train:
        crop_roi(scene.rgb, roi)  # refuses a box that leaves an image
    images = [scene.rgb for scene in train]
    if encoder_path is not None:
        encoder = load_encoder(encoder_path)
    else:
        encoder, losses = pretrain_encoder(
            [crop_roi(image, roi) for image in images],
            encoder_config=VIT_QUICK,
            config=PretrainConfig(epochs=size.pretrain_epochs),
            rng=rng,
            progress=progress,
        )
        if out is not None:
            save_encoder(out / "encoder.safetensors", encoder, losses=losses)
    config = SegmenterConfig(
        epochs=size.decoder_epochs,
        batch_size=size.batch_size,
        encoder_lr=size.encoder_lr,
        working_size=working_size,
        roi=roi,
    )
    depths = [scene.depth for scene in train]
    methods: list[Segmenter] = []
    for weighted in (True, False):
        segmenter, _ = train_pseudo_label_segmenter(
            images,
            depths,
            encoder=encoder,
            weighted=weighted,
            config=config,
            rng=rng,
            progress=progress,
        )
        methods.append(segmenter)
    methods.append(FelzenszwalbSegmenter())
    supervised, _ = train_supervised_segmenter(
        images,
        [scene.instances for scene in train],
        encoder=encoder,
        config=config,
        rng=rng,
        progress=progress,
    )
    methods.append(supervised)
    if out is not None:
        for method in methods:
            if hasattr(method, "save"):
                method.save(out / f"{method.name}.safetensors")
    return methods


def segmentation_experiment(
    train: list[PileScene],
    val: list[PileScene],
    out: str | Path,
    *,
    size: ExperimentSize,
    rng: int | np.random.Generator = 0,
    encoder_path: str | Path | None = None,
    source: str = "",
    working_size: tuple[int, int] = (320, 240),
    roi: tuple[int, int, int, int] | None = None,
    progress: bool = False,
) -> list[Row]:
    """Train every method on ``train``, score it on ``val``, write the table and overlays.

    Writes ``out/segmentation.json`` (``{"rows": [...], "source", "train_scenes",
    "val_scenes", "study"}``; each row has ``mfdr`` and ``coverage``), ``out/segmentation.md``,
    ``out/overlays.png`` and the trained models (``out/<method>.safetensors``).
    """
    from graphcloth.io import write_image

    if not train or not val:
        raise ArgumentValueError(
            f"need training and validation scenes, got {len(train)} and {len(val)}"
        )
    names = {scene.name for scene in train}
    if any(scene.name in names for scene in val):
        raise ArgumentValueError("a validation scene is also a training scene")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    methods = train_methods(
        train,
        size=size,
        rng=rng,
        encoder_path=encoder_path,
        out=out,
        working_size=working_size,
        roi=roi,
        progress=progress,
    )
    rows, labels = [], {}
    for method in methods:
        row, found = evaluate(method, val)
        rows.append(row)
        labels[method.name] = found
    document = {
        "source": source,
        "train_scenes": len(train),
        "val_scenes": len(val),
        "size": asdict(size),
        "working_size": list(working_size),
        "roi": list(roi) if roi is not None else None,
        "study": STUDY_MFDR,
        "rows": [asdict(row) for row in rows],
    }
    (out / "segmentation.json").write_text(json.dumps(document, indent=2) + "\n")
    (out / "segmentation.md").write_text(markdown_table(rows, source=source) + "\n")
    shown = val[: size.overlay_scenes]
    write_image(
        overlay_grid(shown, {n: v[: len(shown)] for n, v in labels.items()}), out / "overlays.png"
    )
    return rows


def markdown_table(rows: list[Row], *, source: str = "") -> str:
    """The table as markdown, with the study's figures beside."""
    lines = [
        f"Validation scenes: {source}" if source else "",
        "",
        "| method | annotation-free | mFDR | coverage | items >= 60% covered | mIoU | PA "
        "| unmatched area | ms/frame | study row | study mFDR |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        study = f"{100 * r.study_mfdr:.2f}%" if r.study_mfdr is not None else "-"
        lines.append(
            f"| {r.method} | {'yes' if r.annotation_free else 'no'} | {100 * r.mfdr:.2f}% "
            f"| {100 * r.coverage:.1f}% | {100 * r.covered_share:.1f}% | {100 * r.miou:.1f}% "
            f"| {100 * r.pixel_accuracy:.1f}% | {100 * r.unmatched_share:.1f}% "
            f"| {r.ms_per_frame:.0f} | {r.study_row or '-'} | {study} |"
        )
    return "\n".join(lines).strip("\n")


def overlay_grid(scenes: list[PileScene], labels: dict[str, list[np.ndarray]]) -> np.ndarray:
    """Rows = scenes; columns = the image with its items, then each method's areas."""
    import cv2

    from .areas import area_palette

    def tinted(rgb: np.ndarray, label: np.ndarray, title: str) -> np.ndarray:
        canvas = rgb.copy()
        n = int(label.max(initial=0))
        palette = area_palette(max(n, 1))
        mask = label > 0
        canvas[mask] = (0.35 * canvas[mask] + 0.65 * palette[label[mask] - 1]).astype(np.uint8)
        canvas[~mask] = (0.5 * canvas[~mask]).astype(np.uint8)
        edges = cv2.morphologyEx(label.astype(np.uint16), cv2.MORPH_GRADIENT, np.ones((3, 3)))
        canvas[edges > 0] = 255
        cv2.putText(
            canvas, title, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA
        )
        return canvas

    rows = []
    for k, scene in enumerate(scenes):
        cells = [tinted(scene.rgb, scene.instances, "items")]
        cells += [tinted(scene.rgb, found[k], name) for name, found in labels.items()]
        rows.append(np.concatenate(cells, axis=1))
    return np.concatenate(rows, axis=0)
