"""The storage episode: Baxter clears a pile of cloth from the table into the basket.

``overhead RGB-D -> segment -> pick plan (one grasp point per area, top of the pile first)
-> grasp (a parallel gripper closing on the pile, robots.pile_grasp) -> lift -> OMPL transit
to above the basket -> lower -> release -> home -> perceive again``, until every item is in
the basket, no cloth area is left on the table, or the attempt budget
(:attr:`StoreConfig.attempts`, twice the items by default) is spent. Success as in the study:
every item ends inside the basket (:meth:`robots.pile.Pile.share_inside`, at least
``stored_share`` of its vertices).

Each attempt is one :class:`GraspOutcome`: which items the fingers held (an empty grasp, a
double grasp, the wrong item: not the item seen at the grasp pixel), which ended in the
basket, the reason of a failure, its wall time and its simulated robot time. The episode runs
on :func:`graphcloth.pipeline.runner.run_episode`, as fold and flatten do.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from graphcloth.pipeline.provenance import provenance
from graphcloth.pipeline.results import EpisodeResult, StepResult, StepTimings
from graphcloth.pipeline.runner import run_episode
from graphcloth.pipeline.scoring import covered_area
from graphcloth.pipeline.store_config import StoreConfig
from planners.motion import Carry, MotionPlanningError, execute_trajectory, pick_and_place
from planners.motion.ompl_planning import ompl_seed
from planners.task.pick import PickPlan, Place
from planners.timing import timed

__all__ = [
    "LOWEST_GRASP_HEIGHT",
    "GraspOutcome",
    "StoreRecorder",
    "StoreResult",
    "StoreScene",
    "StoreView",
    "run_store_episode",
]

#: Lowest grasp frame above the table top, m: with the frame 2.3 cm or less above the top,
#: the straight descent of a top-down pick in front of Baxter ends in collision with the table
#: (Pinocchio/coal, fingertips) or out of IK's reach; at 2.4 cm the pads (reaching 1.85 cm
#: below the frame) still meet a single layer lying flat (3 mm cloth radius about vertices
#: 3 mm above the top).
LOWEST_GRASP_HEIGHT = 0.024
#: How :func:`graphcloth.grasp.plan_picks` names the area an error is about.
_AREA_ERROR = re.compile(r"area (\d+)\b")
#: Margin kept round the basket's footprint when cloth seen there is left out of the areas, m.
_BASKET_MARGIN = 0.03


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
    held_items : list of int
        Items the fingers held.
    stored_items : list of int
        Items that entered the basket during this attempt.
    success : bool
        At least one item entered the basket.
    empty, double, wrong_item : bool
        Nothing held; more than one item held; the intended item not among those held.
    staged : bool
        The item lay beyond the reach of the arm on the basket's side: the other arm moved
        it to :attr:`StoreConfig.staging_xy` instead.
    grasp_height_m : float or None
        Height of the grasp frame above the table top as the fingers closed, m.
    reason : str or None
        Why nothing was stored (planning, empty grasp, dropped on the way).
    wall_time_s : float
    robot_time_s : float
        Simulated time of the arm's motion (to the pick, carry, release, home), s.
    """

    attempt: int
    pick_xy: tuple[float, float] | None = None
    area: int | None = None
    strategy: str | None = None
    intended_item: int | None = None
    held_items: list[int] = field(default_factory=list)
    stored_items: list[int] = field(default_factory=list)
    success: bool = False
    empty: bool = False
    double: bool = False
    wrong_item: bool = False
    staged: bool = False
    grasp_height_m: float | None = None
    reason: str | None = None
    wall_time_s: float = 0.0
    robot_time_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {
            "attempt": self.attempt,
            "pick_xy": None if self.pick_xy is None else [float(c) for c in self.pick_xy],
            "area": self.area,
            "strategy": self.strategy,
            "intended_item": self.intended_item,
            "held_items": [int(k) for k in self.held_items],
            "stored_items": [int(k) for k in self.stored_items],
            "success": self.success,
            "empty": self.empty,
            "double": self.double,
            "wrong_item": self.wrong_item,
            "staged": self.staged,
            "grasp_height_m": self.grasp_height_m,
            "reason": self.reason,
            "wall_time_s": self.wall_time_s,
            "robot_time_s": self.robot_time_s,
        }


@dataclass
class StoreResult:
    """A storage episode: its grasps, what ended in the basket, the runner's record.

    Attributes
    ----------
    items : int
    items_stored : int
        Items inside the basket at the end.
    grasps : list of GraspOutcome
    episode : EpisodeResult
        ``kind="store"``: one step per attempt, wall time, stop reason, provenance.
    """

    items: int
    items_stored: int = 0
    grasps: list[GraspOutcome] = field(default_factory=list)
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
            "grasps": [g.to_json() for g in self.grasps],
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


class StoreScene:
    """Baxter, the table, the basket and a settled pile of ``config.items`` (call ``close``).

    Attributes: ``config``, ``world`` (:class:`graphcloth.datasets.piles.PileWorld`),
    ``simulation``, ``pile``, ``workcell``, ``planners`` (built per arm on first use),
    ``home`` (the parked pose per arm), ``basket_low`` / ``basket_high`` (the box an item must
    lie in to count as stored, m).
    """

    def __init__(self, config: StoreConfig) -> None:
        from graphcloth.datasets.piles import (
            REFERENCE_ITEMS,
            PileConfig,
            build_pile_world,
            settle_pile_world,
        )
        from robots.baxter import ARMS, PARKED_POSE
        from robots.pile import PileRenderer
        from robots.rendering import CameraRenderer

        self.config = config
        self.pile_config = PileConfig(
            items=REFERENCE_ITEMS[: config.items],
            image_size=config.image_size,
            edge_length=config.edge_length,
        )
        self.world = build_pile_world(self.pile_config, config.seed, 0)
        self.settled_s = settle_pile_world(self.world, self.pile_config)
        self.simulation = self.world.simulation
        self.pile = self.world.pile
        self.workcell = self.world.workcell
        basket = self.workcell.basket
        top = self.workcell.table.top_z
        half = np.array(basket.size[:2]) / 2.0
        center = np.asarray(basket.center_xy, dtype=float)
        self.basket_low = np.array([*(center - half), top])
        self.basket_high = np.array([*(center + half), top + basket.size[2] + 0.05])
        self.rim_z = top + basket.size[2]
        self.home = {arm: np.array(PARKED_POSE[arm], dtype=float) for arm in ARMS}
        self.planners: dict[str, Any] = {}
        width, height = config.image_size
        self._overhead = PileRenderer(self.simulation.model, height, width)
        video_width, video_height = config.video_size
        self._video = CameraRenderer(self.simulation.model, video_height, video_width)
        self.initial_area = self._table_area(np.zeros(config.items, dtype=bool))

    @property
    def table_top_z(self) -> float:
        """Height of the table top, m."""
        return self.workcell.table.top_z

    def planner(self, arm: str):
        """The arm's :class:`~planners.motion.MotionPlanner` (table and basket as obstacles)."""
        if arm not in self.planners:
            from planners.motion import MotionPlanner
            from robots.baxter import load_baxter
            from robots.scene import workcell_obstacles

            robot = load_baxter(arm).add_obstacles(workcell_obstacles(self.workcell))
            self.planners[arm] = MotionPlanner(robot)
        return self.planners[arm]

    def arm_q(self, arm: str) -> np.ndarray:
        """Current configuration of one arm, radians (shape (7,))."""
        from robots.baxter import arm_joint_names

        names = list(self.simulation.joint_names)
        q = self.simulation.joint_positions()
        return np.array([q[names.index(n)] for n in arm_joint_names(arm)])

    def grasp_site(self, arm: str) -> np.ndarray:
        """World pose (4, 4) of one gripper's grasp frame."""
        from robots.mujoco_baxter import grasp_site_name

        return self.simulation.site_pose(grasp_site_name(arm))

    def stored(self) -> np.ndarray:
        """Which items are inside the basket, (K,) bool."""
        shares = self.pile.share_inside(self.basket_low, self.basket_high)
        return shares >= self.config.stored_share

    def _table_area(self, stored: np.ndarray) -> float:
        left = [v for v, done in zip(self.pile.vertices(), stored, strict=True) if not done]
        return covered_area(np.concatenate(left)) if left else 0.0

    def coverage(self) -> float:
        """Table area the items not yet stored cover / what the whole pile covered at first."""
        return self._table_area(self.stored()) / self.initial_area

    def view(self):
        """The overhead :class:`~robots.pile.PileView` (RGB, depth, ground-truth labels)."""
        from robots.scene import OVERHEAD_CAMERA

        return self._overhead.render(self.simulation.data, OVERHEAD_CAMERA, self.pile)

    def on_table(self, depth: np.ndarray, camera) -> np.ndarray:
        """Pixels (H, W) bool that see the table top away from the basket."""
        rows, cols = np.indices(depth.shape)
        valid = np.isfinite(depth) & (depth > 0)
        points = np.full((*depth.shape, 3), np.nan)
        points[valid] = camera.pixel_to_world(cols[valid], rows[valid], depth[valid])
        table = self.workcell.table
        x, y = points[..., 0], points[..., 1]
        with np.errstate(invalid="ignore"):
            inside = (
                (x >= table.x_range[0]) & (x <= table.x_range[1])
                & (y >= table.y_range[0]) & (y <= table.y_range[1])
            )  # fmt: skip
            near_basket = np.all(
                (points[..., :2] >= self.basket_low[:2] - _BASKET_MARGIN)
                & (points[..., :2] <= self.basket_high[:2] + _BASKET_MARGIN),
                axis=-1,
            )
        return valid & inside & ~near_basket

    def video_frame(self) -> np.ndarray:
        """RGB frame (H, W, 3) uint8 from the video camera."""
        from graphcloth.pipeline.workcell import VIDEO_CAMERA

        return self._video.rgb(self.simulation.data, VIDEO_CAMERA)

    def close(self) -> None:
        """Release the renderers' OpenGL contexts."""
        self._overhead.close()
        self._video.close()

    def __enter__(self) -> StoreScene:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def _segmenter(name: str):
    if name == "felzenszwalb":
        from graphcloth.segment.methods import FelzenszwalbSegmenter

        return FelzenszwalbSegmenter()
    return None  # "oracle": the renderer's labels


def run_store_episode(
    scene: StoreScene,
    *,
    segmenter: Any = None,
    rng: int | np.random.Generator = 1,
    on_frame: Callable[[], None] | None = None,
    on_view: Callable[[StoreView], None] | None = None,
) -> StoreResult:
    """Put the scene's pile into the basket, one grasp at a time, looking again after each.

    Parameters
    ----------
    scene : StoreScene
    segmenter : object with ``segment(rgb, depth) -> Segmentation``, optional
        Default: ``scene.config.segmentation`` by name (:data:`SEGMENTATIONS`).
    rng : int or numpy.random.Generator
        Seeds the motion planning (attempt ``k`` uses ``seed + 3 k``).
    on_frame : callable, optional
        Called about every 0.2 simulated seconds while the arm moves (video frames).
    on_view : callable, optional
        Receives each :class:`StoreView` (overlays).

    Returns
    -------
    StoreResult
    """
    config = scene.config
    segmenter = _segmenter(config.segmentation) if segmenter is None else segmenter
    seed = ompl_seed(rng)
    method = config.segmentation if segmenter is None else getattr(segmenter, "name", "custom")
    result = StoreResult(items=config.items)
    result.episode.provenance = provenance(
        config=config.to_json(),
        seeds={"pile": config.seed, "episode": seed},
        scene={"segmentation": method, "pile": scene.pile_config.to_json()},
    )
    task = _StoreTask(scene, segmenter, seed, result, on_frame, on_view)
    run_episode(scene, task, result.episode)
    result.items_stored = int(scene.stored().sum())
    return result


class _StoreTask:
    """One grasp per step: the first pick of a fresh plan not near a failed grasp."""

    def __init__(self, scene, segmenter, seed, result, on_frame, on_view) -> None:
        self.scene, self.segmenter, self.seed, self.result = scene, segmenter, seed, result
        self.on_frame, self.on_view = on_frame, on_view
        self.failed: list[tuple[float, float]] = []

    def begin(self, result: EpisodeResult) -> bool:
        return True

    def run_step(self, k: int, result: EpisodeResult) -> StepResult | None:
        config, scene = self.scene.config, self.scene
        if scene.stored().all():
            return None
        if k >= config.attempts:
            result.stopped = f"attempt budget of {config.attempts} spent"
            return None
        timings = StepTimings()
        outcome = GraspOutcome(k)
        with timed() as attempt_time:
            with timed() as perceiving:
                view = scene.view()
                areas = self._areas(view)
            timings.perception_s = perceiving.seconds
            with timed() as planning:
                plan, reason = self._plan(areas, view)
            timings.task_planning_s = planning.seconds
            if self.on_view is not None:
                self.on_view(StoreView(k, view.rgb, view.depth, view.labels, areas, plan))
            if plan is None:
                result.stopped = f"no cloth area left on the table before attempt {k}: {reason}"
                return None
            pick = self._choose(plan)
            outcome.pick_xy, outcome.area = pick.pick.xy, pick.area
            outcome.strategy = pick.strategy
            x, y = (int(round(c)) for c in pick.pick.xy)
            seen = int(view.labels[y, x])
            outcome.intended_item = seen - 1 if seen > 0 else None
            record = StepResult(k, pick.pick.node, -1, pick.pick.xy, pick.pick.xy, timings=timings)
            self._execute(k, pick, outcome, record)
        outcome.wall_time_s = attempt_time.seconds
        if not outcome.success:
            self.failed.append(pick.pick.xy)
            record.reason = outcome.reason
        self.result.grasps.append(outcome)
        result.steps.append(record)
        return record

    def stop_after(self, k: int, record: StepResult, result: EpisodeResult) -> str | None:
        if self.scene.stored().all():
            return "every item is in the basket"
        return None

    def _areas(self, view) -> np.ndarray:
        if self.segmenter is None:
            labels = view.labels.astype(np.int32)
        else:
            labels = np.asarray(self.segmenter.segment(view.rgb, view.depth).labels)
        return np.where(self.scene.on_table(view.depth, view.camera), labels, 0)

    def _plan(self, areas: np.ndarray, view) -> tuple[PickPlan | None, str | None]:
        """A pick plan over the areas; an area the strategy or its graph cannot handle is
        left out (its error kept); where no area is left, the plan is made without graphs,
        then with the fallback strategy."""
        from graphcloth.grasp import plan_picks

        config, scene = self.scene.config, self.scene
        place = Place(world=(*_basket_xy(scene).tolist(), float(scene.rim_z)))
        left_out: list[str] = []
        strategies = dict.fromkeys(
            (config.strategy, config.fallback_strategy or config.strategy)
        )  # fmt: skip
        for strategy in strategies:
            for graph in dict.fromkeys((config.graph, "none")):
                remaining = areas.copy()
                while True:
                    try:
                        return plan_picks(
                            remaining, view.depth, camera=view.camera, place=place,
                            strategy=strategy, graph=graph, min_pixels=config.min_area_px,
                            failed=self.failed,
                        ).plan, None  # fmt: skip
                    except ValueError as error:
                        left_out.append(f"{strategy}: {error}")
                        named = _AREA_ERROR.match(str(error))
                        if named is None:
                            break
                        remaining[remaining == int(named.group(1))] = 0
        return None, "; ".join(dict.fromkeys(left_out))

    def _choose(self, plan: PickPlan):
        """The first pick farther than 8 pixels from every failed grasp (else the first)."""
        for pick in plan.steps:
            if all(np.hypot(*np.subtract(pick.pick.xy, f)) > 8.0 for f in self.failed):
                return pick
        return plan.steps[0]

    def _execute(self, k: int, pick, outcome: GraspOutcome, record: StepResult) -> None:
        from graphcloth.pipeline.grasping import choose_arm
        from robots.pile_grasp import close_gripper, open_gripper

        config, scene = self.scene.config, self.scene
        surface = np.asarray(pick.world, dtype=float)
        lowest = scene.table_top_z + LOWEST_GRASP_HEIGHT
        target = np.array([surface[0], surface[1], max(surface[2] - config.pinch_depth, lowest)])
        basket = np.array([*_basket_xy(scene), scene.rim_z + config.release_height])
        staging = np.array([*config.staging_xy, scene.table_top_z + config.staging_height])
        # to the basket with the arm on its side; an item beyond that arm's reach is moved by
        # the other arm to the staging point, within it, for a later attempt
        first = choose_arm(target, basket)
        other = "left" if first == "right" else "right"
        tried: list[str] = []
        for arm, place in ((first, basket), (other, staging)):
            planner = scene.planner(arm)
            try:
                with timed() as planning:
                    motion = pick_and_place(
                        planner, target, place, start=scene.arm_q(arm),
                        carry=Carry("transit", lift_height=config.lift_height),
                        timeout_s=config.timeout_s, rng=self.seed + 3 * k,
                    )  # fmt: skip
                    back = planner.plan(
                        motion.end_q, scene.home[arm], timeout_s=config.timeout_s,
                        rng=self.seed + 3 * k + 2,
                    )  # fmt: skip
                break
            except MotionPlanningError as error:
                tried.append(f"{arm} arm: {type(error).__name__}: {error}")
            finally:
                record.timings.motion_planning_s += planning.seconds
        else:
            outcome.reason = "motion planning: " + "; ".join(tried)
            return
        outcome.staged = place is staging
        record.arm = arm
        record.pick_target_m, record.place_target_m = target.tolist(), place.tolist()
        record.release_m = place.tolist()
        before = scene.stored()
        held: list[tuple[int, ...]] = []

        def on_gripper(event, simulation) -> None:
            if event.action == "close":
                site = scene.grasp_site(event.arm)
                grasp = close_gripper(scene.pile, event.arm, site, depth=config.grasp_depth)
                held.append(grasp.items)
                outcome.grasp_height_m = float(site[2, 3] - scene.table_top_z)
            else:
                open_gripper(scene.pile, event.arm)

        def frame(simulation) -> None:
            self.on_frame()

        data = scene.simulation.data
        with timed() as simulating:
            start_time = data.time
            for trajectory, callback in ((motion.trajectory, on_gripper), (back.trajectory, None)):
                execute_trajectory(
                    trajectory, scene.simulation, on_gripper_event=callback,
                    on_frame=None if self.on_frame is None else frame,
                )  # fmt: skip
            outcome.robot_time_s = float(data.time - start_time)
            scene.pile.settle(scene.simulation, config.settle_s, min_seconds=0.2)
        record.timings.simulation_s += simulating.seconds
        items = list(held[0]) if held else []
        outcome.held_items = items
        outcome.stored_items = [int(i) for i in np.flatnonzero(scene.stored() & ~before)]
        outcome.success = bool(outcome.stored_items)
        outcome.empty = not items
        outcome.double = len(items) > 1
        outcome.wrong_item = bool(items) and outcome.intended_item not in items
        record.placed_correctly = outcome.success
        if outcome.empty:
            outcome.reason = "empty grasp: no cloth between the fingertip pads"
        elif outcome.staged:
            outcome.reason = f"items {items} moved to the staging point for the {first} arm"
        elif not outcome.success:
            outcome.reason = f"items {items} held but none ended in the basket"


def _basket_xy(scene: StoreScene) -> np.ndarray:
    """World (x, y) of the basket's centre, m."""
    return (scene.basket_low[:2] + scene.basket_high[:2]) / 2.0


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
