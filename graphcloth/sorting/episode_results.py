"""What a sorting episode records (per grasp, per item, the episode) and the recorder that writes
its looks, silhouettes, plans, result and video."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass
class GraspRecord:
    """One grasp of an item: where, how many bobbing tries, what came up, its two views.

    Attributes
    ----------
    attempt : int
        From 0, within the item.
    zone : str
        ``"pile"`` or ``"drop"``.
    look : dict
        :meth:`graphcloth.sorting.perception.SortLook.to_json`.
    bobbing_heights : list of float
        Closing heights planned, world z, m.
    tries : int
        Closings made (1 = the first height held).
    grasp_height_m : float or None
        Closing height that held, above the table top, m.
    held_items : list of int
        Pile items the gripper held (0-based).
    double, wrong_item : bool
        More than one item held; the item being sorted not among them.
    speeds, hang_s : list of float
        Per photograph (front, side): fastest vertex, m/s, and seconds hung before it, s.
    photographed : bool
        Both silhouettes taken.
    reason : str or None
        What went wrong.
    """

    attempt: int
    zone: str
    look: dict = field(default_factory=dict)
    bobbing_heights: list[float] = field(default_factory=list)
    tries: int = 0
    grasp_height_m: float | None = None
    held_items: list[int] = field(default_factory=list)
    double: bool = False
    wrong_item: bool = False
    speeds: list[float] = field(default_factory=list)
    hang_s: list[float] = field(default_factory=list)
    photographed: bool = False
    reason: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "attempt": self.attempt, "zone": self.zone, "look": self.look,
            "bobbing_heights_m": self.bobbing_heights, "tries": self.tries,
            "grasp_height_m": self.grasp_height_m, "held_items": self.held_items,
            "double": self.double, "wrong_item": self.wrong_item, "speeds_m_s": self.speeds,
            "hang_s": self.hang_s, "photographed": self.photographed, "reason": self.reason,
        }  # fmt: skip


@dataclass
class ItemRecord:
    """One item taken from the pile and classified.

    Attributes
    ----------
    round : int
        From 0: the ``round``-th item taken.
    item : int or None
        Pile item held at the first grasp (0-based; None: nothing was held).
    true, predicted : str or None
        Categories.
    view_predictions : list of str
        Each silhouette's 1-NN category.
    grasps : list of GraspRecord
    views_done : int
        Grasps with both silhouettes.
    masks, greys : list of np.ndarray
        The silhouettes (not written to JSON).
    wall_time_s, robot_time_s : float
        Wall and simulated seconds for this item, s.
    stopped : str or None
        Why the episode stopped at this item.
    """

    round: int
    item: int | None = None
    true: str | None = None
    predicted: str | None = None
    view_predictions: list[str] = field(default_factory=list)
    grasps: list[GraspRecord] = field(default_factory=list)
    views_done: int = 0
    masks: list[np.ndarray] = field(default_factory=list)
    greys: list[np.ndarray] = field(default_factory=list)
    wall_time_s: float = 0.0
    robot_time_s: float = 0.0
    stopped: str | None = None

    @property
    def correct(self) -> bool:
        """Classified as its true category."""
        return self.true is not None and self.predicted == self.true

    def to_json(self) -> dict[str, Any]:
        return {
            "round": self.round, "item": self.item, "true": self.true,
            "predicted": self.predicted, "correct": self.correct, "views": len(self.masks),
            "view_predictions": self.view_predictions,
            "single_view_correct": (
                None if self.true is None
                else float(np.mean([p == self.true for p in self.view_predictions]))
                if self.view_predictions else None
            ),
            "grasps": [g.to_json() for g in self.grasps], "wall_time_s": self.wall_time_s,
            "robot_time_s": self.robot_time_s, "stopped": self.stopped,
        }  # fmt: skip


@dataclass
class SortResult:
    """A sorting episode: every item's record, what ended in the basket.

    Attributes
    ----------
    categories : list of str
        The pile's items' categories (0-based item order).
    items : list of ItemRecord
    in_basket : list of int
        Items inside the basket at the end.
    final_centroids : list of list of float
        Each item's mean vertex at the end, world (x, y, z), m.
    wall_time_s : float
    stopped : str or None
    provenance : dict
    """

    categories: list[str]
    items: list[ItemRecord] = field(default_factory=list)
    in_basket: list[int] = field(default_factory=list)
    final_centroids: list[list[float]] = field(default_factory=list)
    wall_time_s: float = 0.0
    stopped: str | None = None
    provenance: dict = field(default_factory=dict)

    @property
    def accuracy(self) -> float:
        """Share of the pile's items classified correctly, in [0, 1]."""
        return sum(item.correct for item in self.items) / len(self.categories)

    def to_json(self) -> dict[str, Any]:
        per_item = [i.wall_time_s for i in self.items if i.masks]
        return {
            "accuracy": self.accuracy,
            "scores": [
                {
                    "item": i.item,
                    "true": i.true,
                    "predicted": i.predicted,
                    "correct": i.correct,
                    "views": len(i.masks),
                    "wall_s": i.wall_time_s,
                    "robot_s": i.robot_time_s,
                }
                for i in self.items
            ],  # fmt: skip
            "seconds_per_item": float(np.mean(per_item)) if per_item else None,
            "categories": self.categories,
            "in_basket": self.in_basket,
            "final_centroids_m": self.final_centroids,
            "items": [i.to_json() for i in self.items],
            "wall_time_s": self.wall_time_s,
            "stopped": self.stopped,
            "provenance": self.provenance,
        }


class SortRecorder:
    """Writes a sorting episode's files to ``out``: per look ``look_<item>_<k>_rgb.png``,
    ``_disparity.png`` and ``_areas.png`` (the areas tinted, the top item outlined, the grasp
    point marked); per silhouette ``view_<item>_<k>_<front|side>.png``; per grasp
    ``plan_<item>_<k>.json`` (look, bobbing heights, joint paths); :meth:`finish` writes
    ``result.json`` and closes ``episode.mp4``."""

    def __init__(self, out: str | Path, *, fps: float = 10.0) -> None:
        from graphcloth.pipeline.video import VideoWriter

        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self._video = VideoWriter(self.out / "episode.mp4", fps=fps)
        self._render: Callable[[], np.ndarray] | None = None
        self._panel: np.ndarray | None = None

    def watch(self, render: Callable[[], np.ndarray]) -> None:
        """Record video frames from ``render() -> (H, W, 3) uint8`` at every :meth:`frame`."""
        self._render = render

    def frame(self) -> None:
        """One video frame: the robot view beside the last overlay (or silhouette)."""
        from graphcloth.pipeline.video import side_by_side

        if self._render is None:
            return
        robot = self._render()
        panel = np.zeros_like(robot) if self._panel is None else self._panel
        self._video.append(side_by_side(robot, panel))

    def looked(self, sight) -> None:
        """Write one look's overlays."""
        import cv2

        from graphcloth.io import write_image
        from graphcloth.segment.areas import area_palette

        stem = self.out / f"look_{sight.name}"
        write_image(sight.rgb, f"{stem}_rgb.png")
        disparity = np.nan_to_num(sight.disparity.disparity, nan=0.0)
        peak = max(float(disparity.max()), 1.0)
        coloured = cv2.applyColorMap(np.uint8(255 * disparity / peak), cv2.COLORMAP_VIRIDIS)
        coloured[~sight.disparity.valid] = 0
        write_image(coloured[..., ::-1].copy(), f"{stem}_disparity.png")
        palette = np.vstack([[0, 0, 0], area_palette(max(int(sight.areas.max()), 1))])
        tinted = sight.rgb.astype(float)
        cloth = sight.areas > 0
        tinted[cloth] = 0.5 * tinted[cloth] + 0.5 * palette[sight.areas[cloth]]
        overlay = np.round(tinted).astype(np.uint8)
        if sight.region is not None:
            contours, _ = cv2.findContours(
                sight.region.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE
            )
            cv2.drawContours(overlay, contours, -1, (255, 255, 255), 1)
            x, y = (int(round(c)) for c in sight.pick_xy)
            cv2.drawMarker(overlay, (x, y), (255, 0, 0), cv2.MARKER_CROSS, 9, 2)
        write_image(overlay, f"{stem}_areas.png")
        self._panel = overlay

    def viewed(self, name: str, mask: np.ndarray, grey: np.ndarray) -> None:
        """Write one silhouette (the grey image, the mask's outline in white)."""
        import cv2

        from graphcloth.io import write_image

        image = np.repeat(grey[..., None], 3, axis=2)
        contours, _ = cv2.findContours(
            mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE
        )
        cv2.drawContours(image, contours, -1, (255, 255, 255), 1)
        write_image(image, self.out / f"view_{name}.png")
        self._panel = image

    def planned(self, name: str, document: dict) -> None:
        """Write one grasp's plan."""
        (self.out / f"plan_{name}.json").write_text(json.dumps(document))

    def finish(self, result) -> dict[str, Path]:
        """Write ``result.json`` and close ``episode.mp4`` (kept if frames were grabbed)."""
        written = {"result": self.out / "result.json"}
        written["result"].write_text(json.dumps(result.to_json(), indent=1))
        self._video.close()
        if self._video.frame_count:
            written["video"] = self._video.path
        return written
