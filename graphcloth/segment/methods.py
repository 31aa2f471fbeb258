"""The segmentation methods, all behind :class:`~graphcloth.segment.interface.Segmenter`.

- ``ours``: a self-supervised patch encoder, k-means pseudo-labels on cosine distance and a CNN
  + upsampling decoder trained with the ``M_W``-weighted cross-entropy
  (:func:`train_pseudo_label_segmenter` with ``weighted=True``);
- ``unweighted``: the same pipeline with plain pseudo-label cross-entropy (``weighted=False``,
  the STEGO / HP family's setting);
- ``felzenszwalb``: graph-based segmentation (``skimage.segmentation.felzenszwalb``, k = 500)
  with the table removed (:class:`FelzenszwalbSegmenter`);
- ``supervised``: the same encoder and decoder trained on ground-truth masks, an annotated
  upper bound (:func:`~graphcloth.segment.supervised.train_supervised_segmenter`).

From classes to cloth areas (network methods): each pixel takes its most probable class; pixels
below ``threshold`` probability, or of a background class, are 0 ("not cloth or not sure"); with a
depth image, pixels at the table's depth are 0 too, and (``fragment_delta_e``) each fragment of the
cloth between colour edges and depth steps takes the class its claimed pixels clearly vote for, or
stays 0 (:mod:`graphcloth.segment.regions`). A band of ``margin_px`` along every class change and
every depth step (neighbouring depths more than ``depth_step_m`` apart) is set to 0
(:mod:`graphcloth.segment.refine`); every connected part (8-connectivity) of one class is then one
area, parts under ``min_area`` are dropped, and so are areas whose mean certainty is under
``min_confidence`` (chosen on tuning scenes: :mod:`graphcloth.segment.calibrate`). A pseudo-label
class is a *look* (colour and texture) shared across the training images: touching items of
different looks are told apart by their classes; items of the same look are told apart by the depth
step where one lies on the other (layered items in a pile), and not at all where they touch at the
same height or without a depth image. The supervised model has classes table / cloth / item
boundary (class-balanced loss, so that the rare boundary class is learnt) and uses the same depth
steps.
"""

from __future__ import annotations

import json
from dataclasses import asdict, replace
from pathlib import Path

import cv2
import numpy as np
import torch
from torch import nn

from robots.checks import ArgumentValueError

from .decoder import Decoder
from .encoder import PatchEncoder, VitConfig, normalise_images
from .felzenszwalb import FelzenszwalbSegmenter
from .interface import Segmentation, check_rgb, relabel_areas
from .regions import vote_areas
from .settings import SegmenterConfig

# the baseline and the settings lived here first; their users import them from this module
__all__ = [
    "FelzenszwalbSegmenter",
    "NetworkSegmenter",
    "SegmenterConfig",
    "crop_roi",
    "train_pseudo_label_segmenter",
    "vote_areas",
]


class NetworkSegmenter(nn.Module):
    """Encoder + decoder; the classes in ``area_classes`` form cloth areas.

    Parameters
    ----------
    name : str
    encoder : PatchEncoder
    decoder : Decoder
    area_classes : (C,) bool, classes whose connected parts are areas
    config : SegmenterConfig
    cloth_classes : (C,) bool or None, classes whose summed probability is a pixel's cloth
        probability with ``fragment_areas`` (None: ``area_classes``). They differ where a
        class is cloth but no area of its own: the supervised model's item-boundary class,
        which left out of the cloth probability made every area near another item look
        unsure (README, segmentation: its calibrated row claimed 4.9 %)
    """

    def __init__(
        self,
        name: str,
        encoder: PatchEncoder,
        decoder: Decoder,
        area_classes: np.ndarray,
        config: SegmenterConfig,
        cloth_classes: np.ndarray | None = None,
    ) -> None:
        super().__init__()
        self.name = name
        self.encoder = encoder
        self.decoder = decoder
        self.area_classes = np.asarray(area_classes, dtype=bool)
        self.cloth_classes = (
            self.area_classes.copy()
            if cloth_classes is None
            else np.asarray(cloth_classes, dtype=bool)
        )
        self.config = config
        for what, flags in (("area", self.area_classes), ("cloth", self.cloth_classes)):
            if flags.shape != (decoder.classes,):
                raise ArgumentValueError(f"{len(flags)} {what} flags for {decoder.classes} classes")

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Normalised (B, 3, H, W) images -> (B, C, H, W) logits."""
        return self.decoder(self.encoder(images), images)

    @torch.no_grad()
    def network_outputs(self, rgb: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
        """The encoder's patch features (D, h, w) and the decoder's class probabilities
        (C, H', W') at the working size, for an (H, W, 3) uint8 RGB image.

        They depend on the weights, ``roi`` and ``working_size`` only, so that a caller trying
        several inference settings on one image (:func:`~graphcloth.segment.calibrate.calibrate`)
        runs the network once and passes them to :meth:`segment`.
        """
        config = self.config
        small = cv2.resize(
            crop_roi(check_rgb(rgb), config.roi), config.working_size, interpolation=cv2.INTER_AREA
        )
        self.eval()
        inputs = normalise_images(torch.from_numpy(small)[None])
        features = self.encoder(inputs)
        return features[0], torch.softmax(self.decoder(features, inputs)[0], dim=0)

    @torch.no_grad()
    def segment(
        self,
        rgb: np.ndarray,
        depth: np.ndarray | None = None,
        *,
        outputs: tuple[torch.Tensor, torch.Tensor] | None = None,
    ) -> Segmentation:
        """Segment an (H, W, 3) uint8 RGB image; depth ((H, W) metres) splits layered items.

        ``outputs``: :meth:`network_outputs` of this image with the same weights (None: run
        the network here).

        Classes are predicted at the working size and brought back to the input's pixels;
        there, the bands along class changes and depth steps are set to 0
        (:func:`~graphcloth.segment.refine.split_areas`), each connected part becomes an area
        and areas under ``min_confidence`` are dropped. With ``fill_purity``, cloth regions
        between depth steps that one class clearly claims are filled with it first.
        """
        from skimage.measure import label

        from .refine import above_table, drop_unsure_areas, fill_depth_regions, split_areas

        rgb = check_rgb(rgb)
        height, width = rgb.shape[:2]
        if depth is not None and np.shape(depth) != (height, width):
            raise ArgumentValueError(f"depth {np.shape(depth)} must match rgb {(height, width)}")
        config = self.config
        features, softmax = self.network_outputs(rgb) if outputs is None else outputs
        probability, classes = softmax.max(dim=0)
        probability, classes = probability.numpy(), classes.numpy()
        claimed = self.area_classes[classes] & (probability >= config.threshold)
        if config.fragment_areas:
            # what is cloth, whichever cloth class: the areas come from the fragments
            probability = softmax[torch.from_numpy(self.cloth_classes)].sum(dim=0).numpy()
            claimed = probability >= config.threshold
            classes = np.zeros_like(classes)
        x, y, w, h = config.roi or (0, 0, width, height)
        areas = cv2.resize(
            np.where(claimed, classes + 1, 0).astype(np.int32),
            (w, h),
            interpolation=cv2.INTER_NEAREST,
        )
        probability = cv2.resize(probability, (w, h), interpolation=cv2.INTER_LINEAR)
        roi_depth = None if depth is None else crop_roi(np.asarray(depth), config.roi)
        on_cloth = None
        voting = roi_depth is not None and config.fragment_delta_e is not None
        if roi_depth is not None and (
            config.drop_table or config.fill_purity is not None or voting
        ):
            on_cloth = above_table(roi_depth, tolerance_m=config.table_tolerance)
        if on_cloth is not None and config.drop_table:
            areas = np.where(on_cloth, areas, 0)
        use_depth = roi_depth is not None and config.depth_step_m > 0
        use_depth &= not (voting and config.fragment_join_steps)
        # fragment areas already end at the steps, and the steps' fill has decided which
        # step pixels an area takes: the two-sided band would undo it
        use_depth &= not (voting and config.fragment_areas and config.fragment_step_fill)
        links = None
        if voting:
            areas, links = vote_areas(
                areas, crop_roi(rgb, config.roi), roi_depth, on_cloth, config,
                features=features.numpy(),
            )  # fmt: skip
        areas = split_areas(
            areas,
            roi_depth if use_depth else None,
            step_m=config.depth_step_m if use_depth else 1.0,
            margin_px=config.margin_px,
        )
        if on_cloth is not None and use_depth and config.fill_purity is not None:
            # The regions are the cloth minus the depth-step bands: one item's layer each.
            free = split_areas(
                on_cloth.astype(np.int32),
                roi_depth,
                step_m=config.depth_step_m,
                margin_px=config.margin_px,
            )
            regions = label(free, background=0, connectivity=1)
            areas = fill_depth_regions(
                areas, regions, purity=config.fill_purity, support=config.fill_support
            )
        min_area = max(int(np.ceil(config.min_area * areas.size)), 1)
        # joined fragments are one area even where an edge zone leaves them unconnected
        joined = voting and config.fragment_areas and config.fragment_join is not None
        found = relabel_areas(
            areas, probability, min_area=min_area, method=self.name, split=not joined
        )
        if joined and config.fragment_link_confidence:
            found = replace(found, confidence=_weakest_link(found, links))
        labels = np.zeros((height, width), dtype=np.int32)
        labels[y : y + h, x : x + w] = found.labels
        found = replace(found, labels=labels)
        return drop_unsure_areas(found, min_confidence=config.min_confidence)

    def save(self, path: str | Path) -> None:
        """Weights as safetensors; name, encoder shape, classes and config in the metadata."""
        from safetensors.torch import save_file

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tensors = {n: t.detach().contiguous() for n, t in self.state_dict().items()}
        metadata = {
            "name": self.name,
            "vit_config": json.dumps(self.encoder.config.to_dict()),
            "area_classes": json.dumps(self.area_classes.tolist()),
            "cloth_classes": json.dumps(self.cloth_classes.tolist()),
            "segmenter_config": json.dumps(asdict(self.config)),
        }
        save_file(tensors, str(path), metadata=metadata)

    @classmethod
    def load(cls, path: str | Path) -> NetworkSegmenter:
        """A segmenter written by :meth:`save`."""
        from safetensors import safe_open
        from safetensors.torch import load_file

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no segmenter file at {path}")
        try:
            with safe_open(str(path), framework="pt") as handle:
                metadata = handle.metadata() or {}
        except Exception as error:  # safetensors' own error types: a header that does not parse
            raise ArgumentValueError(f"{path} is not a safetensors file: {error}") from error
        if "area_classes" not in metadata:
            raise ArgumentValueError(f"{path} is not a segmenter written by NetworkSegmenter.save")
        settings = json.loads(metadata["segmenter_config"])
        # files of earlier passes carry the settings removed since, off unless tried
        for key, off in _REMOVED_SETTINGS.items():
            if settings.pop(key, off) != off:
                raise ArgumentValueError(f"{path} uses {key}, which was removed")
        settings.pop("fragment_texture_pairs_density", None)  # acted only with the pairs
        settings["working_size"] = tuple(settings["working_size"])
        if settings.get("roi") is not None:
            settings["roi"] = tuple(settings["roi"])
        area_classes = np.array(json.loads(metadata["area_classes"]), dtype=bool)
        # files written before the cloth classes were their own: the area classes
        cloth_classes = np.array(
            json.loads(metadata.get("cloth_classes", metadata["area_classes"])), dtype=bool
        )
        encoder = PatchEncoder(VitConfig(**json.loads(metadata["vit_config"])))
        segmenter = cls(
            metadata["name"],
            encoder,
            Decoder(encoder.config.embed_dim, len(area_classes)),
            area_classes,
            SegmenterConfig(**settings),
            cloth_classes,
        )
        segmenter.load_state_dict(load_file(str(path)))
        return segmenter

    def __repr__(self) -> str:
        return (
            f"NetworkSegmenter(name={self.name!r}, classes={len(self.area_classes)}, "
            f"cloth_classes={int(self.area_classes.sum())}, threshold={self.config.threshold})"
        )


#: settings of earlier passes that were removed, with the value that left them off
_REMOVED_SETTINGS = {
    "fragment_texture_pairs": False,
    "fragment_texture_step_mixture": "window",
    "decoder_trim": None,
    "fragment_texture_periodic": False,
    # the period joins across depth steps of a small mean gap (nineteenth pass, tuning only:
    # +0.4 point of coverage for joins across steps, where one item lies on another)
    "fragment_period_gap_m": None,
    # the fragments cut at their necks (twentieth pass: held out, the calibration it allowed
    # joined across folds and the fresh set's mFDR doubled)
    "fragment_neck_px": 0,
}


def _weakest_link(found: Segmentation, links: np.ndarray) -> np.ndarray:
    """Each area's confidence capped by its weakest join's (one value over a joined area)."""
    values, first = np.unique(found.labels.ravel(), return_index=True)
    capped = links.ravel()[first[values > 0]]
    return np.minimum(found.confidence, capped)


def crop_roi(image: np.ndarray, roi: tuple[int, int, int, int] | None) -> np.ndarray:
    """The ``roi`` (x, y, width, height) box of ``image``; the whole image when None."""
    if roi is None:
        return image
    x, y, w, h = roi
    if x < 0 or y < 0 or y + h > image.shape[0] or x + w > image.shape[1]:
        raise ArgumentValueError(
            f"roi {roi} does not fit an image of {image.shape[1]}x{image.shape[0]}"
        )
    return image[y : y + h, x : x + w]


# the training lives in its own module; its users import it from this one too (at the end:
# it builds NetworkSegmenter, defined above)
from .training import train_pseudo_label_segmenter  # noqa: E402
