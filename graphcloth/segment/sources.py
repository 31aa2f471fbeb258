"""Where the segmentation experiment's scenes come from (:class:`SceneSource`).

A rendered pile dataset (or synthetic stand-in piles) gives the training and validation
scenes; more datasets of other seeds give extra tuning scenes and a second held-out set. The
source travels to each trial as JSON, so that every trial reloads the same scenes.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from .data import PileScene


@dataclass(frozen=True)
class SceneSource:
    """Where the scenes come from: a rendered pile dataset, or synthetic stand-in piles.

    Attributes
    ----------
    data : str or None, a ``graphcloth dataset piles`` folder (None: synthetic piles)
    train_scenes, val_scenes : int, at most this many scenes of each split (in index order)
    seed : int, the synthetic piles' seed (unused with ``data``)
    image_size : (width, height) of synthetic piles, pixels
    tune_data : str, tuple of str or None, more ``graphcloth dataset piles`` folders (each
        drawn with another seed) whose scenes, both splits, are tuning scenes too: the
        thresholds and joinings are chosen on them with the tuning share of the training
        scenes (None: none). The tuning mFDR is carried by a few scenes (on the 50 tuning
        scenes of the fourteenth pass four held 95 % of the summed item FDR), so its
        standard error needs many scenes to mean what it says
    holdout_data : str or None, a third ``graphcloth dataset piles`` folder (another seed)
        whose scenes, both splits, are scored as a second held-out set beside the validation
        scenes, once the choices are made (None: none)
    """

    data: str | None
    train_scenes: int
    val_scenes: int
    seed: int = 0
    image_size: tuple[int, int] = (320, 240)
    tune_data: str | tuple[str, ...] | None = None
    holdout_data: str | None = None

    @property
    def tuning_folders(self) -> tuple[str, ...]:
        """The folders of ``tune_data``, in order (none without it)."""
        if self.tune_data is None:
            return ()
        return (self.tune_data,) if isinstance(self.tune_data, str) else tuple(self.tune_data)

    def load(self) -> tuple[list[PileScene], list[PileScene]]:
        """(training scenes, validation scenes)."""
        from .data import load_piles
        from .synthetic import synthetic_split

        if self.data is not None:
            return (
                load_piles(self.data, split="train", limit=self.train_scenes),
                load_piles(self.data, split="val", limit=self.val_scenes),
            )
        return synthetic_split(
            self.train_scenes, self.val_scenes, rng=self.seed, image_size=self.image_size
        )

    def load_tuning(self) -> list[PileScene]:
        """The extra tuning scenes of ``tune_data`` (both splits of each folder, in order)."""
        from .data import load_piles

        return [
            scene
            for folder in self.tuning_folders
            for split in ("train", "val")
            for scene in load_piles(folder, split=split)
        ]

    def load_holdout(self) -> list[PileScene]:
        """The second held-out set's scenes (both splits of ``holdout_data``; none without it)."""
        from .data import load_piles

        if self.holdout_data is None:
            return []
        return load_piles(self.holdout_data, split="train") + load_piles(
            self.holdout_data, split="val"
        )

    def describe(self) -> str:
        if self.data is not None:
            return f"rendered piles {self.data}"
        return "synthetic stand-in piles (2-D composited garments)"

    def to_json(self) -> dict[str, Any]:
        document = {**asdict(self), "image_size": list(self.image_size)}
        if not isinstance(self.tune_data, str | None):
            document["tune_data"] = list(self.tune_data)
        return document

    @classmethod
    def from_json(cls, document: dict[str, Any]) -> SceneSource:
        tune = document.get("tune_data")
        tune = tuple(tune) if isinstance(tune, list) else tune
        return cls(**{**document, "image_size": tuple(document["image_size"]), "tune_data": tune})
