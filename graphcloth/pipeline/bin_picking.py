"""The bin-picking episode: Baxter picks garments out of a cart one at a time.

``overhead RGB-D -> segmentation (Felzenszwalb, or the renderer's labels) -> one box per item
in the cart -> boxes topmost first (mean height of their 3-D points), those another item lies
on last (:mod:`graphcloth.pipeline.bin_cover`) -> per box the filter
chain (invalid depth, box edge, height percentiles, other boxes, the last failed grasp,
the cart's walls, a pinch that would take another item too) -> the point nearest the
centroid of what remains -> the picking motion (:mod:`graphcloth.pipeline.bin_motion`; on a
planning failure the next box) -> a parallel gripper closing on the cart's cloth with its
fingertips where the descent put them (:mod:`graphcloth.pipeline.bin_pinch`: the middle of
the heights that pinch the item alone, half a layer spacing into a flat item;
:func:`robots.pile_grasp.close_gripper` holds every layer reaching above the fingertips, so
double and empty grasps happen; a close on nothing goes lower, :mod:`~.bin_bob`) -> release
over the drop-off mat -> home -> look again``, until the cart is empty, no box keeps a grasp
point (with ``join_pieces``, also not one garment's pieces, :mod:`~.bin_pieces`), or the pick
budget is spent. A pick succeeds when exactly one item leaves the cart. The episode runs on
:func:`graphcloth.pipeline.runner.run_episode`; this module looks and chooses each pick, and
:mod:`graphcloth.pipeline.bin_execute` carries it out and scores it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from graphcloth.grasp.base import GraspError
from graphcloth.pipeline.bin_chain import chain_filters, pinch_descent
from graphcloth.pipeline.bin_cover import covered_boxes, free_first_order
from graphcloth.pipeline.bin_detect import detect_boxes, draw_boxes
from graphcloth.pipeline.bin_execute import execute_pick
from graphcloth.pipeline.bin_motion import plan_pick_motion
from graphcloth.pipeline.bin_pieces import piece_groups
from graphcloth.pipeline.bin_results import BinPickRecorder, BinPickResult, PickOutcome
from graphcloth.pipeline.bin_scene import ARM, BinScene
from graphcloth.pipeline.provenance import provenance
from graphcloth.pipeline.results import EpisodeResult, StepResult, StepTimings
from graphcloth.pipeline.runner import run_episode
from graphcloth.pipeline.store_results import StoreView
from graphcloth.pipeline.storing import named_segmenter
from planners.motion import MotionPlanningError
from planners.motion.ompl_planning import ompl_seed
from planners.timing import timed

__all__ = [
    "BinPickRecorder",
    "BinPickResult",
    "PickOutcome",
    "run_bin_pick_episode",
]


def run_bin_pick_episode(
    scene: BinScene,
    *,
    segmenter: Any = None,
    rng: int | np.random.Generator = 1,
    on_frame: Callable[[], None] | None = None,
    recorder: BinPickRecorder | None = None,
) -> BinPickResult:
    """Empty the scene's cart onto the drop-off mat, one pick at a time.

    Parameters
    ----------
    scene : BinScene
    segmenter : object with ``segment(rgb, depth) -> Segmentation``, optional
        Default: ``scene.config.detection`` by name (``"oracle"``: the renderer's labels;
        ``"learned"``: the pixel detector in ``scene.config.detector_file``).
    rng : int or numpy.random.Generator
        Seeds the motion planning (pick ``k`` uses ``seed + 5 k``, and ``+ 1``, ``+ 2`` for its
        later plans).
    on_frame : callable, optional
        Called about every 0.2 simulated seconds while the arm moves (video frames).
    recorder : BinPickRecorder, optional
        Receives each view's overlays, plan and motion.

    Returns
    -------
    BinPickResult
    """
    config = scene.config
    if segmenter is None and config.detection == "learned":
        from graphcloth.pipeline.bin_learned import PixelDetector

        segmenter = PixelDetector.load(config.detector_file)
        method = config.detection
    elif segmenter is None:
        segmenter = named_segmenter(config.detection)
        method = config.detection
    else:
        method = getattr(segmenter, "name", "custom")
    seed = ompl_seed(rng)
    result = BinPickResult(items=config.items, settled_s=scene.settled_s + scene.rest.seconds)
    result.episode.provenance = provenance(
        config=config.to_json(),
        seeds={"cart": config.seed, "episode": seed},
        scene={"detection": method, "motion": config.motion},
    )
    task = _BinPickTask(scene, segmenter, seed, result, on_frame, recorder)
    run_episode(scene, task, result.episode)
    result.items_left = int(scene.in_cart().sum())
    return result


class _BinPickTask:
    """One pick per step."""

    def __init__(self, scene, segmenter, seed, result, on_frame, recorder) -> None:
        self.scene, self.segmenter, self.seed, self.result = scene, segmenter, seed, result
        self.on_frame, self.recorder = on_frame, recorder
        self.failed: tuple[float, float] | None = None  # the last failed grasp pixel
        self.rest = scene.rest  # how the cloth came to rest before the next picture
        self._chosen_box: int | None = None

    def begin(self, result: EpisodeResult) -> bool:
        return True

    def run_step(self, k: int, result: EpisodeResult) -> StepResult | None:
        scene, config = self.scene, self.scene.config
        if not scene.in_cart().any():
            return None
        if k >= config.picks:
            result.stopped = f"pick budget of {config.picks} spent"
            return None
        outcome = PickOutcome(k)
        outcome.rest = self.rest.to_json()
        outcome.rest_note = None if self.rest.at_rest else self.rest.note()
        timings = StepTimings()
        with timed() as pick_time:
            with timed() as perceiving:
                view = scene.view()
                heights = scene.heights(view)
                labels, inside = self._labels(view), scene.cart_contents(view)
                boxes = detect_boxes(labels, inside, min_pixels=config.min_box_px)
                covered = np.zeros(len(boxes), dtype=bool)
                if config.covered_last:
                    cloth = inside & (labels > 0)
                    step = config.layer_spacing / 2.0
                    covered = covered_boxes(boxes, cloth, heights, step=step)
            timings.perception_s = perceiving.seconds
            outcome.boxes = len(boxes)
            outcome.covered = [int(i) for i in np.flatnonzero(covered)]
            with timed() as planning:
                chosen = self._choose_any(k, view, heights, boxes, covered, outcome)
            timings.motion_planning_s = planning.seconds
            outcome.planning_s = planning.seconds
            self._record_view(k, view, boxes, chosen, outcome)
            if chosen is None:
                result.stopped = f"nothing to pick before pick {k}: {outcome.reason}"
                return None
            grasp, motion, xy = chosen
            record = StepResult(k, -1, -1, xy, xy, arm=ARM, timings=timings)
            record.pick_target_m = grasp.tolist()
            record.release_m = motion.waypoints[-1].tolist()
            simulation_s, self.rest = execute_pick(scene, motion, outcome, on_frame=self.on_frame)
            record.timings.simulation_s = simulation_s
        outcome.wall_time_s = pick_time.seconds
        if not outcome.success:
            self.failed = outcome.pick_xy
            record.reason = outcome.reason
        record.placed_correctly = outcome.success
        self.result.picks.append(outcome)
        result.steps.append(record)
        return record

    def stop_after(self, k: int, record: StepResult, result: EpisodeResult) -> str | None:
        return None if self.scene.in_cart().any() else "the cart is empty"

    def _labels(self, view) -> np.ndarray:
        if self.segmenter is None:
            return view.labels.astype(np.int32)
        return np.asarray(self.segmenter.segment(view.rgb, view.depth).labels)

    def _choose_any(self, k, view, heights, boxes, covered, outcome):
        """:meth:`_choose`, then where it finds nothing the second choices: the boxes whole
        to the pinch (with ``pinch_step``), one garment's pieces joined (with
        ``join_pieces``), points nearer the walls (with ``wall_fallback``)."""
        config = self.scene.config
        chosen = self._choose(k, view, heights, boxes, covered, None, outcome)
        if chosen is None and config.pinch_step is not None:
            # every box emptied with the parts: a garment folded on itself steps too, and a
            # pick of it whole beats no pick
            outcome.unparted = True
            outcome.skipped.clear()
            outcome.reason = None
            chosen = self._choose(k, view, heights, boxes, covered, None, outcome, parted=False)
        if chosen is None and config.join_pieces and len(boxes) > 1:
            # every box emptied: pieces of one garment (the last one in the cart, split by the
            # segmentation) take each other's points with the others filter
            groups = piece_groups(boxes, heights, step=config.layer_spacing / 2.0)
            outcome.pieces = [int(g) for g in groups]
            outcome.skipped.clear()
            outcome.reason = None
            chosen = self._choose(k, view, heights, boxes, covered, groups, outcome, parted=False)
        if chosen is None and config.wall_fallback is not None:
            # every point near a wall: the planner's own collision checks with the walls
            # (a yaw along the wall, the fingers' width from it) decide what is reachable
            outcome.near_wall = True
            outcome.skipped.clear()
            outcome.reason = None
            chosen = self._choose(
                k, view, heights, boxes, covered, None, outcome, parted=False,
                wall_clearance=config.wall_fallback,
            )  # fmt: skip
        return chosen

    def _choose(
        self, k, view, heights, boxes, covered, groups, outcome, *, parted=True,
        wall_clearance=None,
    ):  # fmt: skip
        """The first box (free ones topmost first, then covered ones topmost first) that
        keeps a grasp point and whose motion plans, boxes of one of ``groups`` (one garment's
        pieces; None: every box its own) not each other's ``others``, the pinch parting each
        box at ``pinch_step`` with ``parted``, the walls' clearance ``wall_clearance`` (None:
        the config's); None (the reason in ``outcome``) when no box does."""
        from graphcloth.grasp.box_grasps import grasp_boxes
        from robots.pile_grasp import BAXTER_GRIPPER

        scene, config = self.scene, self.scene.config
        descent = pinch_descent(scene, view, parted=parted)
        filters = chain_filters(scene, view, descent, self.failed, wall_clearance=wall_clearance)
        left = list(range(len(boxes)))
        while left:
            try:
                kept = [boxes[i] for i in left]
                order = free_first_order(kept, heights, covered[left])
                chosen = grasp_boxes(
                    kept, view.depth, heights=heights, order=order,
                    groups=None if groups is None else groups[left],
                    **filters,
                )  # fmt: skip
            except GraspError as error:
                outcome.reason = str(error)
                return None
            outcome.skipped += [f"box {left[i]}: {why}" for i, why in chosen.skipped]
            index = left[chosen.box]
            best = chosen.points.best
            surface = view.camera.pixel_to_world(best.xy[0], best.xy[1], best.depth)
            # the pinch filter kept this point for the box's item (its group's pixels), so
            # its fingertip height is finite
            same = [index] if groups is None else np.flatnonzero(groups == groups[index])
            own = np.any([boxes[j].pixels(heights.shape) for j in same], axis=0)
            tip = float(descent.tips(np.array([best.xy]), own)[0])
            grasp = np.array([surface[0], surface[1], tip + BAXTER_GRIPPER.pad_length / 2.0])
            release = np.array(
                [*scene.drop_off.center_xy, scene.workcell.table.top_z + config.release_height]
            )
            try:
                motion = plan_pick_motion(
                    scene.planner, grasp, release, start=scene.arm_q(), home=scene.home,
                    mode=config.motion, waypoint_z=scene.cart.rim_z + config.above_cart,
                    approach_height=config.approach_height, timeout_s=config.timeout_s,
                    rng=self.seed + 5 * k,
                )  # fmt: skip
            except MotionPlanningError as error:
                outcome.skipped.append(f"box {index}: motion: {type(error).__name__}: {error}")
                left.remove(index)
                continue
            outcome.box = list(boxes[index].xyxy)
            outcome.pick_xy = best.xy
            outcome.grasp_m = grasp.tolist()
            x, y = (int(round(c)) for c in best.xy)
            seen = int(view.labels[y, x])
            outcome.intended_item = seen - 1 if seen > 0 else None
            self._chosen_box = index
            return grasp, motion, best.xy
        outcome.reason = "no box's pick could be planned"
        return None

    def _record_view(self, k, view, boxes, chosen, outcome) -> None:
        if self.recorder is None:
            return
        from graphcloth.grasp.base import GraspCandidate
        from planners.task.pick import Place, pick_plan

        skipped = sorted({int(s.split(":")[0].split()[1]) for s in outcome.skipped})
        index = self._chosen_box if chosen is not None else None
        overlay = draw_boxes(
            view.rgb, boxes, order=range(len(boxes)), chosen=index, skipped=skipped,
            grasp_xy=outcome.pick_xy, failed_xy=self.failed,
        )  # fmt: skip
        self.recorder.boxes(k, overlay)
        areas = np.zeros(view.labels.shape, dtype=np.int32)
        for n, box in enumerate(boxes, start=1):
            areas[box.pixels(areas.shape)] = n
        plan = None
        if chosen is not None:
            grasp, motion, xy = chosen
            x, y = (int(round(c)) for c in xy)
            candidate = GraspCandidate(xy, float(view.depth[y, x]), 0.0, "filter_chain")
            place = Place(world=tuple(float(c) for c in motion.waypoints[-1]), name="drop_off")
            plan = pick_plan(
                {index + 1: candidate}, camera=view.camera, place=place,
                image_size=(view.rgb.shape[1], view.rgb.shape[0]),
            ).plan  # fmt: skip
            self.recorder.motion(k, motion.to_json())
        self.recorder.viewed(StoreView(k, view.rgb, view.depth, view.labels, areas, plan))
