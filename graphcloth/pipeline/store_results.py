"""What a storage episode records: each look at the pile, each grasp's outcome, the episode's
result, and the recorder that writes them with the video."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from graphcloth.pipeline.results import EpisodeResult
from planners.task.pick import PickPlan


@dataclass(frozen=True, eq=False)
class StoreView:
    """One overhead look at the pile: the images, the areas picked from, the plan.

    Attributes
    ----------
    attempt : int
    rgb : np.ndarray, shape (H, W, 3) uint8
    depth : np.ndarray, shape (H, W) float32
        Metres along the optical axis.
    truth : np.ndarray, shape (H, W) uint8
        The renderer's item on top per pixel (0 none, k = item k - 1).
    areas : np.ndarray, shape (H, W) int
        The segmentation's cloth areas on the table (the basket left out).
    plan : PickPlan or None
    """

    attempt: int
    rgb: np.ndarray
    depth: np.ndarray
    truth: np.ndarray
    areas: np.ndarray
    plan: PickPlan | None


@dataclass
class GraspOutcome:
    """One attempt to put an item in the basket.

    Attributes
    ----------
    attempt : int
        From 0.
    pick_xy : tuple of float or None
        Grasp pixel (column, row).
    area : int or None
        Segmented area picked from.
    strategy : str or None
        Grasp strategy that chose the point (the fallback's name where it did).
    intended_item : int or None
        Item seen on top at the grasp pixel (0-based; None: the table).
    rim : bool
        The grasp was on cloth hanging over a basket's rim (no area was left on the table).
    rim_part : bool
        That rim grasp was on a connected part of the cloth the segmentation left unlabelled
        near a basket's walls (``StoreConfig.rim_parts``; the segmentation's areas gave no
        rim grasp): where a trial with that option parts from the defaults.
    wall_view : bool
        That rim grasp was planned in a basket's view (``StoreConfig.wall_view``: the pile's
        camera proposed nothing) on cloth seen hanging over the basket's wall: where a trial
        with that option parts from the defaults.
    repair_part : str or None
        A repair pick (``StoreConfig.wall_repair``: the pile's camera proposed nothing) on an
        item seen over a basket's wall, grasped on its part ``"outside"`` the basket or
        ``"inside"`` it; None: not one.
    held_items : list of int
        Items the fingers held.
    stored_items : list of int
        Items that entered the basket during this attempt.
    fallen_items : list of int
        Items that fell off the table onto the floor during this attempt
        (:meth:`~graphcloth.pipeline.store_scene.StoreScene.fallen`): out of reach, the
        episode can no longer succeed.
    success : bool
        At least one item entered the basket.
    empty, double, wrong_item : bool
        Nothing held; more than one item held; the intended item not among those held.
    arm : str or None
        The arm that picked (``"left"`` or ``"right"``; it releases over its own basket);
        None where neither arm found a motion.
    home_failure : str or None
        Why the arm found no way home after the release (it then stays where it is).
    grasp_height_m : float or None
        Height of the grasp frame above the table top as the fingers closed, m.
    fingertips_m : float or None
        Planned height of the fingertips above the table top, m
        (:meth:`~graphcloth.pipeline.store_pinch.StorePinch.fingertips`).
    pinched : bool or None
        The depth image left a fingertip height that holds the seen item alone (False: the
        window was empty and the fingertips went half a layer spacing into the point).
    cloth_top_m : float or None
        Height above the table top of the highest point of the cloth's mesh between the
        pads as they closed, m (None: no cloth there); more than the cloth's radius below
        the fingertips, nothing is held (the cloth sank or slid after the view).
    cloth_under_m : float or None
        Height above the table top of the highest cloth vertex under the pads' footprint as
        they closed, at any height, m (None: none): for an empty grasp, how far the cloth lay
        below the fingertips (the pile kept settling after the look: a freshly dropped
        7-item pile's top sinks about 4 mm/s).
    rest : dict or None
        How the pile came to rest before this attempt's picture
        (:meth:`robots.rest.Rest.to_json`: seconds, speed m/s, test, at_rest).
    reason : str or None
        Why nothing was stored (planning, empty grasp, dropped on the way).
    wall_time_s : float
    robot_time_s : float
        Simulated time of the arm's motion (to the pick, carry, release, home), s.
    carry : dict or None
        The carry's heights (:meth:`~graphcloth.pipeline.store_carry.CarryHeights.to_json`:
        the estimated hanging length, the transit's and the release's world z, m); None with
        ``StoreConfig.carry="fixed"`` or where no motion was planned.
    hung_m : float or None
        How far below the grasp frame the held items' lowest vertex hung as the gripper
        opened, m (the simulation's record, to check the estimate; None: nothing held).
    held_box_m : list of float or None
        World (x min, y min, x max, y max) of the held items' vertices as the gripper opened,
        m (the simulation's record: where the cloth hung against the basket's walls).
    """

    attempt: int
    pick_xy: tuple[float, float] | None = None
    area: int | None = None
    strategy: str | None = None
    intended_item: int | None = None
    rim: bool = False
    rim_part: bool = False
    wall_view: bool = False
    repair_part: str | None = None
    held_items: list[int] = field(default_factory=list)
    stored_items: list[int] = field(default_factory=list)
    fallen_items: list[int] = field(default_factory=list)
    success: bool = False
    empty: bool = False
    double: bool = False
    wrong_item: bool = False
    arm: str | None = None
    home_failure: str | None = None
    grasp_height_m: float | None = None
    fingertips_m: float | None = None
    pinched: bool | None = None
    cloth_top_m: float | None = None
    cloth_under_m: float | None = None
    rest: dict[str, Any] | None = None
    reason: str | None = None
    wall_time_s: float = 0.0
    robot_time_s: float = 0.0
    carry: dict[str, float] | None = None
    hung_m: float | None = None
    held_box_m: list[float] | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "attempt": self.attempt,
            "pick_xy": None if self.pick_xy is None else [float(c) for c in self.pick_xy],
            "area": self.area,
            "strategy": self.strategy,
            "intended_item": self.intended_item,
            "rim": self.rim,
            "rim_part": self.rim_part,
            "wall_view": self.wall_view,
            "repair_part": self.repair_part,
            "held_items": [int(k) for k in self.held_items],
            "stored_items": [int(k) for k in self.stored_items],
            "fallen_items": [int(k) for k in self.fallen_items],
            "success": self.success,
            "empty": self.empty,
            "double": self.double,
            "wrong_item": self.wrong_item,
            "arm": self.arm,
            "home_failure": self.home_failure,
            "grasp_height_m": self.grasp_height_m,
            "fingertips_m": self.fingertips_m,
            "pinched": self.pinched,
            "cloth_top_m": self.cloth_top_m,
            "cloth_under_m": self.cloth_under_m,
            "rest": self.rest,
            "reason": self.reason,
            "wall_time_s": self.wall_time_s,
            "robot_time_s": self.robot_time_s,
            "carry": self.carry,
            "hung_m": None if self.hung_m is None else round(self.hung_m, 4),
            "held_box_m": self.held_box_m,
        }


@dataclass
class StoreResult:
    """A storage episode: its grasps, what ended in the basket, the runner's record.

    Attributes
    ----------
    items : int
    items_stored : int
        Items inside the basket at the end.
    items_fallen : list of int
        Items on the floor at the end (fallen off the table: dropped, dragged or knocked).
    grasps : list of GraspOutcome
        (:meth:`to_json` also counts those on a rim part, ``rim_part_grasps``: 0 where the
        trial ran as with ``StoreConfig.rim_parts`` off; and ``wall_view_grasps``, those
        planned in a basket's view, ``StoreConfig.wall_view``; and ``repair_grasps``, the
        repair picks, ``StoreConfig.wall_repair``.)
    final_items : list of dict
        Where each item ended: ``center_m`` (mean of its vertices, world, m) and
        ``basket_share`` (share of its vertices inside the basket holding most of it).
    episode : EpisodeResult
        ``kind="store"``: one step per attempt, wall time, stop reason, provenance.
    """

    items: int
    items_stored: int = 0
    items_fallen: list[int] = field(default_factory=list)
    grasps: list[GraspOutcome] = field(default_factory=list)
    final_items: list[dict[str, Any]] = field(default_factory=list)
    episode: EpisodeResult = field(default_factory=lambda: EpisodeResult("store", None))

    @property
    def success(self) -> bool:
        """Every item ended inside the basket (and the simulation stayed stable)."""
        return self.episode.scored and self.items_stored == self.items

    def to_json(self) -> dict[str, Any]:
        episode = self.episode.to_json()
        return {
            "success": self.success,
            "items_stored": self.items_stored,
            "items": self.items,
            "items_fallen": [int(k) for k in self.items_fallen],
            "grasps": [g.to_json() for g in self.grasps],
            "rim_part_grasps": sum(g.rim_part for g in self.grasps),
            "wall_view_grasps": sum(g.wall_view for g in self.grasps),
            "repair_grasps": sum(g.repair_part is not None for g in self.grasps),
            "final_items": self.final_items,
            "wall_time_s": self.episode.wall_time_s,
            "stopped": self.episode.stopped,
            "unstable": self.episode.unstable,
            "steps": episode["steps"],
            "provenance": episode["provenance"],
        }

    def save(self, path: str | Path) -> None:
        """Write :meth:`to_json` to ``path``."""
        import json

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_json(), indent=1))


class StoreRecorder:
    """Writes a storage episode's views, plans, result and video to ``out``.

    Pass :meth:`viewed` as ``on_view`` and :meth:`frame` as ``on_frame`` (after :meth:`watch`)
    to :func:`run_store_episode`. Per attempt ``k`` it writes ``view_k_rgb.png``,
    ``view_k_areas.png`` (the areas tinted over the image), ``view_k_plan.png`` (the pick plan
    drawn) and ``plan_k.json``; :meth:`finish` writes ``result.json`` and ``episode.mp4``.
    """

    def __init__(self, out: str | Path, *, fps: float = 10.0) -> None:
        from graphcloth.pipeline.video import VideoWriter

        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        # Frames are encoded as they come (H.264, streamed), not kept in memory.
        self._video = VideoWriter(self.out / "episode.mp4", fps=fps)
        self._render: Callable[[], np.ndarray] | None = None

    def watch(self, render: Callable[[], np.ndarray]) -> None:
        """Record video frames from ``render() -> (H, W, 3) uint8`` at every :meth:`frame`."""
        self._render = render

    def frame(self) -> None:
        """Grab one video frame."""
        if self._render is not None:
            self._video.append(self._render())

    def viewed(self, view: StoreView) -> None:
        """Write the overlays (and the plan) of one look at the pile."""
        from graphcloth.draw import draw_plan
        from graphcloth.io import write_image
        from graphcloth.segment.areas import area_palette

        stem = self.out / f"view_{view.attempt}"
        write_image(view.rgb, f"{stem}_rgb.png")
        palette = np.vstack([[0, 0, 0], area_palette(max(int(view.areas.max()), 1))])
        tinted = view.rgb.astype(float)
        cloth = view.areas > 0
        tinted[cloth] = 0.5 * tinted[cloth] + 0.5 * palette[view.areas[cloth]]
        write_image(np.round(tinted).astype(np.uint8), f"{stem}_areas.png")
        if view.plan is not None:
            write_image(draw_plan(view.rgb, view.plan), f"{stem}_plan.png")
            view.plan.save(self.out / f"plan_{view.attempt}.json")

    def finish(self, result: StoreResult) -> dict[str, Path]:
        """Write ``result.json`` and close ``episode.mp4`` (written if frames were grabbed)."""
        written = {"result": self.out / "result.json"}
        result.save(written["result"])
        self._video.close()
        if self._video.frame_count:
            written["video"] = self._video.path
        return written
