"""The storage episode: Baxter clears a pile of cloth from the table into the baskets.

``overhead RGB-D -> segment -> pick plan (one grasp point per area, top of the pile first)
-> grasp with the arm on the grasp point's side (a parallel gripper closing on the pile,
robots.pile_grasp, its fingertips where bin picking's pinch model puts them:
graphcloth.pipeline.store_pinch) -> lift until the cloth's seen reach clears the rim -> OMPL
transit to above that arm's basket -> lower until that reach meets the contents -> release
(4 cm off the basket's centre towards its back wall; graphcloth.pipeline.store_carry) -> home
-> perceive again`` (one attempt's motion and its outcome:
:mod:`graphcloth.pipeline.store_grasp`), until every item is in a basket, every item left is
on the floor, no cloth area is left on the table within the arms' reach nor on a basket's rim (cloth
hanging over a wall, grasped again once the table is clear), or the attempt budget
(:attr:`StoreConfig.attempts`, twice the items by default) is spent. Success as in the
study: every item ends inside a basket (:meth:`robots.pile.Pile.share_inside`, at least
``stored_share`` of its vertices). The
workcell (:func:`graphcloth.pipeline.workcell.storage_workcell`) lays the pile between the
arms where both reach, with a basket beside it on each side.

Each attempt is one :class:`GraspOutcome`: which items the fingers held (an empty grasp, a
double grasp, the wrong item: not the item seen at the grasp pixel), which ended in the
basket, which fell off the table onto the floor, the reason of a failure, its wall time and
its simulated robot time. The episode runs
on :func:`graphcloth.pipeline.runner.run_episode`, as fold and flatten do.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.ndimage

from graphcloth.pipeline.provenance import provenance
from graphcloth.pipeline.results import EpisodeResult, StepResult, StepTimings
from graphcloth.pipeline.runner import run_episode
from graphcloth.pipeline.store_carry import scene_heights
from graphcloth.pipeline.store_grasp import execute_grasp
from graphcloth.pipeline.store_pinch import StorePinch
from graphcloth.pipeline.store_repair import crossing_items, repair_heights, repair_parts
from graphcloth.pipeline.store_results import GraspOutcome, StoreRecorder, StoreResult, StoreView
from graphcloth.pipeline.store_scene import OVERHANG_PIXELS, RIM_PARTS_REACH, StoreScene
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


def named_segmenter(name: str):
    """The segmenter an episode config names: Felzenszwalb's, or None for ``"oracle"`` (the
    renderer's labels)."""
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
    segmenter = named_segmenter(config.segmentation) if segmenter is None else segmenter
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
    result.items_fallen = [int(i) for i in np.flatnonzero(scene.fallen())]
    shares = scene.basket_shares()
    result.final_items = [
        {"center_m": np.round(v.mean(axis=0), 3).tolist(), "basket_share": round(float(q), 3)}
        for v, q in zip(scene.pile.vertices(), shares, strict=True)
    ]
    return result


class _StoreTask:
    """One grasp per step: the first pick of a fresh plan not near a failed grasp."""

    def __init__(self, scene, segmenter, seed, result, on_frame, on_view) -> None:
        self.scene, self.segmenter, self.seed, self.result = scene, segmenter, seed, result
        self.on_frame, self.on_view = on_frame, on_view
        self.failed: list[tuple[float, float]] = []
        #: failed grasps of the basket views (``StoreConfig.wall_view``), world (x, y), m
        self.wall_failed: list[tuple[float, float]] = []

    def begin(self, result: EpisodeResult) -> bool:
        return True

    def run_step(self, k: int, result: EpisodeResult) -> StepResult | None:
        config, scene = self.scene.config, self.scene
        if scene.stored().all():
            return None
        if (scene.stored() | scene.fallen()).all():
            fallen = np.flatnonzero(scene.fallen()).tolist()
            result.stopped = f"items {fallen} fell off the table onto the floor, out of reach"
            return None
        if k >= config.attempts:
            result.stopped = f"attempt budget of {config.attempts} spent"
            return None
        timings = StepTimings()
        outcome = GraspOutcome(k)
        with timed() as attempt_time:
            with timed() as resting:
                rest = scene.come_to_rest()  # the picture sees where the cloth stays
            outcome.rest = rest.to_json()
            timings.simulation_s += resting.seconds
            with timed() as perceiving:
                view = scene.view()
                labels = basket_labels = self._labels(view)
                areas = self._areas(view, labels)
            timings.perception_s = perceiving.seconds
            with timed() as planning:
                table_z = scene.table_top_z + LOWEST_GRASP_HEIGHT
                plan, pinch, reason = self._plan_on(
                    areas, view, labels, table_z, config.min_area_px
                )
                table_pinch = pinch
                if plan is None:
                    # the table is clear: cloth hanging over a basket's rim is grasped again,
                    # on the rim or inside the basket (no lower than above its floor)
                    rim = self._areas(view, basket_labels, rim=True)
                    floor_grasp_z = (
                        scene.table_top_z + scene.workcell.basket.wall + LOWEST_GRASP_HEIGHT
                    )
                    small = max(1, config.min_area_px // 4)
                    plan, pinch, on_rim = self._plan_on(
                        rim, view, basket_labels, floor_grasp_z, small
                    )
                    if plan is None and config.rim_parts:
                        # the segmentation's areas gave no rim grasp: the cloth it left
                        # unlabelled near the walls, in connected parts (only here does the
                        # option part from the defaults, so a trial without a rim-part grasp
                        # is the defaults' trial)
                        parts = self._rim_parts(view, basket_labels)
                        part_areas = self._areas(view, parts, rim=True)
                        part_areas[part_areas <= basket_labels.max()] = 0
                        plan, part_pinch, on_parts = self._plan_on(
                            part_areas, view, parts, floor_grasp_z, small
                        )
                        if plan is None:
                            on_rim = f"{on_rim}; its unlabelled parts: {on_parts}"
                        else:
                            rim, pinch, outcome.rim_part = part_areas, part_pinch, True
                    if plan is None:
                        reason = f"{reason}; on the baskets' rims: {on_rim}"
                        # last, the table's small areas: what the reach band leaves of an
                        # item lying mostly beyond it (x 0.79-0.81 m on held-out piles)
                        pinch = table_pinch
                        plan, on_table = self._plan(areas, view, pinch, small)
                        if plan is None:
                            reason = f"{reason}; on the table, {small} pixels: {on_table}"
                        if plan is None and config.regrasp_inside:
                            # the rules see nothing left, yet items are out (the episode
                            # goes on): what lies inside a basket, laid in again
                            inside = self._areas(view, labels, inside=True)
                            plan, pinch, within = self._plan_on(
                                inside, view, inside, floor_grasp_z, small
                            )
                            if plan is None:
                                reason = f"{reason}; inside the baskets: {within}"
                            else:
                                areas, outcome.rim = inside, True
                        if plan is None and config.wall_repair:
                            # the pile's camera proposes nothing, yet items are out: an item
                            # seen from over a basket hanging over its wall, grasped where
                            # that view sees it (only here does the option part from the
                            # defaults)
                            repaired = self._repair_plan(table_z, floor_grasp_z, small)
                            if repaired[0] is None:
                                reason = f"{reason}; repair picks: {repaired[-1]}"
                            else:
                                plan, pinch, areas, view, outcome.repair_part, cloth, _ = repaired
                                outcome.rim = True
                        if plan is None and config.wall_view:
                            # the pile's camera proposes nothing, yet items are out: look
                            # from over each basket for cloth hanging over its walls
                            plan, wall_pinch, wall_areas, wall_view, over = self._wall_plan(
                                floor_grasp_z, small
                            )
                            if plan is None:
                                reason = f"{reason}; seen over the baskets: {over}"
                            else:
                                pinch, areas, view = wall_pinch, wall_areas, wall_view
                                outcome.rim = outcome.wall_view = True
                    else:
                        areas, outcome.rim = rim, True
            timings.task_planning_s = planning.seconds
            if self.on_view is not None:
                self.on_view(StoreView(k, view.rgb, view.depth, view.labels, areas, plan))
            if plan is None:
                result.stopped = (
                    f"no cloth area left on the table or a basket's rim before attempt {k}: "
                    f"{reason}"
                )  # fmt: skip
                fallen = np.flatnonzero(scene.fallen()).tolist()
                if fallen:
                    result.stopped += f" (items {fallen} fell off the table onto the floor)"
                return None
            pick = plan.steps[0]
            outcome.pick_xy, outcome.area = pick.pick.xy, pick.area
            outcome.strategy = pick.strategy
            x, y = (int(round(c)) for c in pick.pick.xy)
            seen = int(view.labels[y, x])
            outcome.intended_item = seen - 1 if seen > 0 else None
            record = StepResult(k, pick.pick.node, -1, pick.pick.xy, pick.pick.xy, timings=timings)
            tip, outcome.pinched = pinch.fingertips(pick.pick.xy, areas == pick.area)
            outcome.fingertips_m = tip - scene.table_top_z
            heights = None
            if config.carry == "hanging":
                item = pinch.item(areas == pick.area)
                if outcome.repair_part is not None:
                    # a basket view's segment takes in bare wall and floor too: the hang is
                    # the cloth's (a quick item's 0.37 m read 0.49 m in the one-item scene)
                    item = item & cloth
                heights = scene_heights(scene, pinch.descent.world, item, pick.world)
                if outcome.repair_part is not None:
                    heights = repair_heights(
                        heights, drape=scene.workcell.basket.size[2], rim_z=scene.rim_z,
                        clearance=config.carry_clearance,
                        highest_z=scene.table_top_z + config.highest_carry,
                    )  # fmt: skip
            self._execute(k, pick, tip, heights, outcome, record)
        outcome.wall_time_s = attempt_time.seconds
        if not outcome.success and (outcome.wall_view or outcome.repair_part is not None):
            # the basket view's pixels are not the pile view's: kept as world points
            self.wall_failed.append(tuple(float(c) for c in pick.world[:2]))
        elif not outcome.success:
            self.failed.append(pick.pick.xy)
            record.reason = outcome.reason
        self.result.grasps.append(outcome)
        result.steps.append(record)
        return record

    def stop_after(self, k: int, record: StepResult, result: EpisodeResult) -> str | None:
        if self.scene.stored().all():
            return "every item is in the basket"
        return None

    def _labels(self, view) -> np.ndarray:
        """The segmented areas (H, W) to pick from: the overhead view's segmentation (the
        renderer's labels without a segmenter)."""
        if self.segmenter is None:
            return view.labels.astype(np.int32)
        return np.asarray(self.segmenter.segment(view.rgb, view.depth).labels)

    def _rim_parts(self, view, labels: np.ndarray) -> np.ndarray:
        """``labels`` (H, W) with the cloth they give no area near a basket's walls
        (:meth:`StoreScene.near_walls` within :data:`RIM_PARTS_REACH`) labelled by its
        connected parts, each a new area: Felzenszwalb's table removal drops every segment
        that touches the image's border, as the baskets' contents do, so an item left over a
        wall had no area on the rim (tuning pile 1007, fifteenth pass)."""
        ring = self.scene.near_walls(view.depth, view.camera, RIM_PARTS_REACH)
        parts = scipy.ndimage.label(ring & (labels == 0), structure=np.ones((3, 3)))[0]
        return np.where(parts > 0, parts + int(labels.max()), labels).astype(labels.dtype)

    def _areas(
        self, view, labels: np.ndarray, *, rim: bool = False, inside: bool = False
    ) -> np.ndarray:
        """The areas grasped from: ``labels`` on the table within reach (``rim``: on a
        basket's rim, and inside the basket those areas' parts away from its walls;
        ``inside``: the connected parts of the cloth seen inside the baskets, away from their
        walls, whatever ``labels``), away from the failed grasps."""
        if inside:
            # the cloth seen there, in connected parts: Felzenszwalb's table removal drops
            # every segment that touches the image's border, as the baskets' contents do
            keep = self.scene.in_basket(view.depth, view.camera)
            labels = scipy.ndimage.label(keep)[0]
        elif rim:
            keep = self.scene.on_rim(view.depth, view.camera)
            # an area seen on a rim hangs over the wall: its part inside the basket counts too
            over = np.setdiff1d(np.unique(labels[keep]), [0])
            keep |= self.scene.in_basket(view.depth, view.camera) & np.isin(labels, over)
            # cloth seen hanging down a wall's outer face: the cloth inside along that wall
            keep |= self.scene.over_wall(view.depth, view.camera)
        else:
            keep = self.scene.on_table(view.depth, view.camera)
        # a grasp point that failed is not tried again: every strategy then picks elsewhere
        # in its area (the table's scale: camera focal length / distance to the table)
        radius = self.scene.config.failed_radius * view.camera.focal / np.nanmedian(view.depth)
        rows, cols = np.indices(labels.shape)
        for x, y in self.failed:
            keep &= (cols - x) ** 2 + (rows - y) ** 2 > radius**2
        return np.where(keep, labels, 0)

    def _wall_plan(
        self, lowest_grasp_z: float, min_pixels: int
    ) -> tuple[PickPlan | None, StorePinch | None, np.ndarray | None, Any, str | None]:
        """A grasp on cloth hanging over a basket's wall, seen from over that basket
        (``StoreConfig.wall_view``): the plan over the part inside the basket of one of
        :meth:`StoreScene.wall_parts` (away from the failed wall grasps), the pinch of those
        parts, the area planned on, the basket view, and why no plan (all None but the last
        where no part gives one).

        The parts of both baskets are tried in turn, the most cloth seen over a wall with
        them first: an item let go of over a wall hangs a third to four fifths of itself
        outside (the held-out piles' items left out), where a stored item only dips a corner
        over it (tuning pile 642: the right basket's stored item, tried first, twice).
        """
        scene = self.scene
        radius = scene.config.failed_radius
        candidates = []
        for arm in scene.baskets:
            view = scene.wall_view(arm)
            parts = scene.wall_parts(view.depth, view.camera, arm)
            areas = np.where(scene.in_basket(view.depth, view.camera), parts, 0)
            points = view.camera.depth_to_points(view.depth)
            for x, y in self.wall_failed:
                with np.errstate(invalid="ignore"):
                    areas[np.hypot(points[..., 0] - x, points[..., 1] - y) <= radius] = 0
            over = scene.over_walls(view.depth, view.camera, arm)
            hung = np.bincount(parts[over & (parts > 0)], minlength=int(parts.max()) + 1)
            candidates += [
                (int(hung[part]), arm, part, view, parts, areas)
                for part in np.setdiff1d(np.unique(areas), [0])
            ]
        if not candidates:
            return None, None, None, None, "no cloth over the walls"
        why = []
        for hung, arm, part, view, parts, areas in sorted(
            candidates, key=lambda c: -c[0]
        ):  # fmt: skip
            one = np.where(areas == part, areas, 0)
            plan, pinch, reason = self._plan_on(
                one, view, parts, lowest_grasp_z, min_pixels, failed=[]
            )
            if plan is not None:
                return plan, pinch, one, view, None
            why.append(f"{arm} part {part} ({hung} px over a wall): {reason}")
        return None, None, None, None, "; ".join(why)

    def _repair_plan(
        self, table_grasp_z: float, floor_grasp_z: float, min_pixels: int
    ) -> tuple[
        PickPlan | None, StorePinch | None, np.ndarray | None, Any, str | None,
        np.ndarray | None, str,
    ]:  # fmt: skip
        """A repair pick (``StoreConfig.wall_repair``): in each basket's view
        (:meth:`StoreScene.wall_view`), segmented as the pile's view is, the segments seen over
        a wall and inside the basket or beside it (:func:`store_repair.crossing_items`), the
        most of it outside first, each planned on its part outside the basket (fingertips
        no lower than ``table_grasp_z``), then inside, then on the inside part of the segment
        adjoining it over the wall (``floor_grasp_z``; world z, m;
        :func:`store_repair.repair_parts`), away from the failed basket-view grasps.

        Returns
        -------
        tuple
            The plan, its pinch (of the basket view's segments), the area planned on, the
            basket view, the part's name (``"outside"``, ``"inside"``, ``"adjoining"``), the
            cloth seen in that view (:meth:`StoreScene.cloth_seen`, (H, W) bool) and why there
            is no plan ("" with a plan); all but the last None where no part gives a plan.
        """
        scene = self.scene
        radius = scene.config.failed_radius
        candidates, cloths = [], {}
        for arm in scene.baskets:
            view = scene.wall_view(arm)
            labels = self._labels(view)
            points = view.camera.depth_to_points(view.depth)
            low, high = scene.baskets[arm]
            with np.errstate(invalid="ignore"):
                mine = np.all((points[..., :2] >= low[:2]) & (points[..., :2] <= high[:2]), -1)
                away = np.ones(view.depth.shape, dtype=bool)
                for x, y in self.wall_failed:
                    away &= ~(np.hypot(points[..., 0] - x, points[..., 1] - y) <= radius)
            inside = scene.in_basket(view.depth, view.camera) & mine & away
            outside = scene.beside_basket(view.depth, view.camera, arm) & away
            over = scene.over_walls(view.depth, view.camera, arm)
            cloths[id(view)] = scene.cloth_seen(view.depth, view.camera)
            crossings = crossing_items(
                labels, over, inside, outside, min_over_px=OVERHANG_PIXELS
            )  # fmt: skip
            candidates += [(c, arm, view, labels, over, inside, outside) for c in crossings]
        if not candidates:
            return None, None, None, None, None, None, "no segment over a wall"
        why = []
        for crossing, arm, view, labels, over, inside, outside in sorted(
            candidates, key=lambda c: (-c[0].share_out, -c[0].over_px)
        ):  # fmt: skip
            for part, area in repair_parts(labels, crossing, over, inside, outside):
                lowest = table_grasp_z if part == "outside" else floor_grasp_z
                plan, pinch, reason = self._plan_on(
                    area, view, labels, lowest, min_pixels, failed=[]
                )  # fmt: skip
                if plan is not None:
                    return plan, pinch, area, view, part, cloths[id(view)], ""
                why.append(f"{arm} {crossing}, {part}: {reason}")
        return None, None, None, None, None, None, "; ".join(why)

    def _plan_on(
        self, areas: np.ndarray, view, labels: np.ndarray, lowest_grasp_z: float, min_pixels: int,
        *, failed: list[tuple[float, float]] | None = None,
    ) -> tuple[PickPlan | None, StorePinch, str | None]:  # fmt: skip
        """:meth:`_plan` with the pinch of ``labels``' cloth, whose fingertips go no lower than
        ``lowest_grasp_z`` (m, world); the plan, that pinch, and why no plan."""
        pinch = StorePinch.of_view(
            view, labels, layer_spacing=self.scene.config.layer_spacing,
            lowest_grasp_z=lowest_grasp_z,
        )  # fmt: skip
        plan, why = self._plan(areas, view, pinch, min_pixels, failed=failed)
        return plan, pinch, why

    def _plan(
        self, areas: np.ndarray, view, pinch: StorePinch, min_pixels: int,
        *, failed: list[tuple[float, float]] | None = None,
    ) -> tuple[PickPlan | None, str | None]:  # fmt: skip
        """A pick plan over the areas; an area the strategy or its graph cannot handle is
        left out (its error kept); where no area is left, the plan is made without graphs,
        then with the fallback strategy. The filter chain drops the points no descent pinches
        the item alone at (its ``pinch`` filter, as in bin picking). ``failed``: the failed
        grasp pixels of ``view`` (default: the pile view's)."""
        from graphcloth.grasp import plan_picks

        config, scene = self.scene.config, self.scene
        # the plan names the right arm's basket; each pick goes to the basket of the arm that
        # executes it (the arm on the item's side, chosen in _execute)
        place = Place(world=(*scene.basket_xy("right").tolist(), float(scene.rim_z)))
        left_out: list[str] = []
        strategies = dict.fromkeys(
            (config.strategy, config.fallback_strategy or config.strategy)
        )  # fmt: skip
        for strategy in strategies:
            for graph in dict.fromkeys((config.graph, "none")):
                remaining = areas.copy()
                options = {"pinch": pinch.takes_more} if strategy == "filter_chain" else {}
                while True:
                    try:
                        return plan_picks(
                            remaining, view.depth, camera=view.camera, place=place,
                            strategy=strategy, graph=graph, min_pixels=min_pixels,
                            failed=self.failed if failed is None else failed, **options,
                        ).plan, None  # fmt: skip
                    except ValueError as error:
                        left_out.append(f"{strategy}: {error}")
                        named = _AREA_ERROR.match(str(error))
                        if named is None:
                            break
                        remaining[remaining == int(named.group(1))] = 0
        return None, "; ".join(dict.fromkeys(left_out))

    def _execute(
        self, k: int, pick, tip: float, heights: dict | None, outcome: GraspOutcome,
        record: StepResult,
    ) -> None:  # fmt: skip
        """One attempt's motion and its outcome (:func:`store_grasp.execute_grasp`)."""
        execute_grasp(
            self.scene, pick, tip, heights, outcome, record, attempt=k, seed=self.seed,
            on_frame=self.on_frame,
        )  # fmt: skip
