"""The laundry-sorting episode: Baxter takes items one at a time from a pile and classifies each
by the silhouettes it shows hanging from the gripper (``graphcloth sim sort``).

Per item, ``config.grasps`` times::

    look (stereo + Felzenszwalb, the top item of the pile, later of the drop zone; its chamfer
    point; its height from stereo) -> bobbing (lower to just above the estimated height,
    close, lift, check that cloth came up; else open and descend a step further)
    -> OMPL transit to the hanging point above the drop zone -> hang under air drag until
    still -> front silhouette -> turn the wrist 90 deg about the vertical -> still -> side
    silhouette -> lower and let go on the drop zone (after the last grasp: in the basket)
    -> home, out of the overhead camera's view

then the item's views are classified against a database (:func:`classify_views`). The
gripper is :func:`robots.pile_grasp.close_gripper`: it holds whatever cloth lies between its
pads, so empty grasps (bobbing retries) and double grasps happen.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np

from graphcloth.sorting.bobbing import bobbing_heights
from graphcloth.sorting.classify import classify_views
from graphcloth.sorting.episode_results import GraspRecord, ItemRecord, SortResult
from graphcloth.sorting.episode_scene import SortScene
from graphcloth.sorting.perception import SortLook, look
from planners.motion import MotionPlanningError, execute_trajectory
from planners.motion.ompl_planning import ompl_seed
from planners.motion.trajectory import GripperEvent, JointTrajectory, concatenate
from robots.hanging import hang_still

__all__ = ["run_sort_episode"]

#: Extra attempts per item beyond ``grasps`` (a failed grasp is tried again).
_SPARE_ATTEMPTS = 2


def run_sort_episode(
    scene: SortScene,
    database,
    *,
    rng: int | np.random.Generator = 1,
    on_frame: Callable[[], None] | None = None,
    on_look: Callable[[SortLook], None] | None = None,
    on_views: Callable[[str, np.ndarray, np.ndarray], None] | None = None,
    on_plan: Callable[[str, dict], None] | None = None,
) -> SortResult:
    """Sort every item of the scene's pile.

    Parameters
    ----------
    scene : SortScene
    database : graphcloth.sorting.experiment.SilhouetteSet
        Labelled silhouettes of ``scene.config.framing``'s size and scale.
    rng : int or numpy.random.Generator
        Seeds the IK and motion planning (attempt ``k`` uses ``seed + 5 k``).
    on_frame : callable, optional
        Called about every 0.2 simulated seconds (video frames).
    on_look : callable, optional
        Receives each :class:`SortLook` (overlays).
    on_views : callable, optional
        ``on_views(name, mask, grey)`` per silhouette.
    on_plan : callable, optional
        ``on_plan(name, document)`` per grasp: targets and joint paths.

    Returns
    -------
    SortResult
    """
    from graphcloth.pipeline.provenance import provenance

    config = scene.config
    result = SortResult(categories=list(scene.categories))
    result.provenance = provenance(
        config=config.to_json(),
        seeds={"pile": config.seed, "episode": ompl_seed(rng)},
        scene={
            "pile": scene.pile_config.to_json(),
            "pile_index": scene.pile_index,
            "database_views": int(len(database.masks)),
        },
    )
    episode = _SortRun(scene, ompl_seed(rng), on_frame, on_look, on_views, on_plan)
    start = time.perf_counter()
    for index in range(config.items):
        item = episode.sort_one(index)
        if item.masks:
            # a database stored before views had pixel sizes is compared in pixels
            size = None if database.pixel_sizes is None else config.framing.pixel_size()
            c = classify_views(
                item.masks,
                item.greys,
                database,
                combination=config.combination,
                rule=config.rule,
                pixel_size=size,
            )
            item.predicted, item.view_predictions = c.predicted, c.view_predictions
        result.items.append(item)
        if item.stopped:
            result.stopped = item.stopped
            break
    result.wall_time_s = time.perf_counter() - start
    result.in_basket = [int(k) for k in np.flatnonzero(scene.in_basket())]
    result.final_centroids = [v.mean(axis=0).tolist() for v in scene.pile.vertices()]
    return result


class _SortRun:
    def __init__(self, scene, seed, on_frame, on_look, on_views, on_plan) -> None:
        self.scene, self.seed = scene, seed
        self.on_frame, self.on_look, self.on_views, self.on_plan = (
            on_frame, on_look, on_views, on_plan,
        )  # fmt: skip
        self.attempt = 0
        self._chunks = 0
        self._hang_q: np.ndarray | None = None

    # --- one item -------------------------------------------------------------------------
    def sort_one(self, index: int) -> ItemRecord:
        config, scene = self.scene.config, self.scene
        item = ItemRecord(index)
        start, robot_start = time.perf_counter(), scene.simulation.data.time
        zone = "pile"
        for k in range(config.grasps + _SPARE_ATTEMPTS):
            if item.views_done >= config.grasps:
                break
            last = item.views_done == config.grasps - 1
            record = GraspRecord(k, zone)
            item.grasps.append(record)
            name = f"{index}_{k}"
            self.attempt += 1
            sight = look(scene, name, zone)
            record.look = sight.to_json()
            if self.on_look is not None:
                self.on_look(sight)
            if sight.pick_xy is None:
                record.reason = sight.reason
                if zone == "pile" and item.item is None:
                    item.stopped = f"nothing left to pick: {sight.reason}"
                    break
                continue
            try:
                self._grasp_and_photograph(name, sight, record, item, last)
            except MotionPlanningError as error:
                record.reason = f"motion planning: {type(error).__name__}: {error}"
                if not self._recover(record):
                    item.stopped = f"the arm could not get home: {record.reason}"
                    break
            if record.photographed:
                zone = "drop"
        item.wall_time_s = time.perf_counter() - start
        item.robot_time_s = float(scene.simulation.data.time - robot_start)
        if item.item is not None:
            item.true = scene.categories[item.item]
        return item

    def _grasp_and_photograph(self, name, sight, record, item, last) -> None:
        from robots.pile_grasp import open_gripper

        config, scene = self.scene.config, self.scene
        planner = scene.planner()
        document = {"look": sight.to_json(), "motions": {}}
        held = self._bob(sight, record, document)
        if not held:
            record.reason = "empty grasp at every bobbing height"
            self._home(document)
            self._save_plan(name, document)
            return
        record.held_items = list(held)
        if item.item is None:
            item.item = held[0]
        record.wrong_item = item.item not in held
        record.double = len(held) > 1
        clothes = [scene.pile.clothes[k] for k in held]
        # lift and swing clear of the table, to the hanging point above the drop zone
        q = scene.arm_q()
        hang_q = self._hang_configuration(q)
        transit = planner.plan(q, hang_q, timeout_s=config.timeout_s, rng=self._seed(1))
        document["motions"]["to_hang"] = transit.path.tolist()
        self._execute([transit.trajectory])
        seen = []
        for side in ("front", "side"):
            if side == "side":
                turned = self._turned(scene.arm_q())
                document["motions"]["turn"] = turned.tolist()
                self._execute([planner.time_path(turned)])
            hung, speed = hang_still(
                scene.simulation.model, scene.simulation.data, clothes, config.timing,
                on_chunk=self._chunk_frame,
            )  # fmt: skip
            mask, grey = scene.silhouette(held)
            record.hang_s.append(hung)
            record.speeds.append(speed)
            if not mask.any():
                record.reason = f"the silhouette camera saw no cloth ({side})"
                continue
            seen.append((mask, grey))
            if self.on_views is not None:
                self.on_views(f"{name}_{side}", mask, grey)
        record.photographed = len(record.speeds) == 2 and record.reason is None
        if record.photographed:
            # a grasp's views are kept as a (front, side) pair: the planar measures
            # (graphcloth.sorting.planar) read the two together
            item.masks += [mask for mask, _ in seen]
            item.greys += [grey for _, grey in seen]
            item.views_done += 1
        # lower and let go: on the drop zone for the next grasp, in the basket after the last
        if last and record.photographed:
            place = scene.basket_point()
        else:
            place = np.array([*config.drop_xy, scene.table_top_z + config.release_height])
        q = scene.arm_q()
        pre = planner.solve_ik(place, q0=q, rng=self._seed(2))
        lower = planner.plan(q, pre, timeout_s=config.timeout_s, rng=self._seed(3))
        document["motions"]["to_release"] = lower.path.tolist()
        document["release_m"] = place.tolist()
        self._execute([lower.trajectory], opens_at_end=True)
        open_gripper(scene.pile, config.arm)
        self._home(document)
        scene.pile.settle(scene.simulation, 1.0, min_seconds=0.2)
        self._save_plan(name, document)

    # --- bobbing ----------------------------------------------------------------------------
    def _bob(self, sight: SortLook, record: GraspRecord, document: dict) -> tuple[int, ...]:
        from robots.checks import ArgumentValueError
        from robots.geometry import UP
        from robots.pile_grasp import close_gripper, open_gripper

        config, scene = self.scene.config, self.scene
        planner = scene.planner()
        policy = config.bobbing
        floor = scene.table_top_z + policy.floor
        try:
            heights = bobbing_heights(
                float(sight.surface[2]),
                dataclasses.replace(policy, floor=floor),
            )
        except ArgumentValueError:
            # the estimate lies below the floor (stereo under the table): start at the floor
            heights = np.array([floor])
        record.bobbing_heights = [float(h) for h in heights]
        document["bobbing_heights_m"] = record.bobbing_heights
        x, y = float(sight.surface[0]), float(sight.surface[1])
        q = scene.arm_q()
        top = np.array([x, y, heights[0] + config.approach_height])
        pre = planner.solve_ik(top, q0=q, rng=self._seed(0))
        to_pick = planner.plan(q, pre, timeout_s=config.timeout_s, rng=self._seed(0))
        document["motions"]["to_pick"] = to_pick.path.tolist()
        self._execute([to_pick.trajectory])
        for tries, height in enumerate(heights, start=1):
            q = scene.arm_q()
            here = scene.grasp_site()[2, 3]
            down = planner.cartesian_path(q, (height - here) * UP)
            up = planner.cartesian_path(down[-1], config.lift_height * UP)
            document["motions"][f"bob_{tries}"] = np.vstack([down, up[1:]]).tolist()
            grasp = {}

            def on_close(event, simulation, grasp=grasp) -> None:
                grasp["items"] = close_gripper(scene.pile, config.arm, scene.grasp_site()).items

            self._execute(
                [planner.time_path(down), planner.time_path(up)], closes_after=0,
                on_gripper=on_close,
            )  # fmt: skip
            record.tries = tries
            items = grasp.get("items", ())
            # something came up: a held item now has cloth above the lift's half height
            raised = [
                k for k in items
                if scene.pile.clothes[k].vertices()[:, 2].max()
                > height + 0.5 * config.lift_height - 0.05
            ]  # fmt: skip
            if raised:
                record.grasp_height_m = float(height - scene.table_top_z)
                return tuple(items)
            open_gripper(scene.pile, config.arm)
        return ()

    # --- motion helpers ---------------------------------------------------------------------
    def _seed(self, offset: int) -> int:
        return self.seed + 5 * self.attempt + offset

    def _hang_configuration(self, q: np.ndarray) -> np.ndarray:
        if self._hang_q is None:
            self._hang_q = self.scene.planner().solve_ik(self.scene.hang_point, q0=q, rng=self.seed)
        return self._hang_q

    def _turned(self, q: np.ndarray) -> np.ndarray:
        """Path (2, 7): the last wrist joint turned 90 deg, the way its limits allow."""
        robot = self.scene.planner().robot
        turned = q.copy()
        turned[-1] += np.pi / 2 if q[-1] + np.pi / 2 <= robot.upper[-1] else -np.pi / 2
        return np.vstack([q, turned])

    def _home(self, document: dict) -> None:
        scene = self.scene
        q = scene.arm_q()
        back = scene.planner().plan(
            q, scene.home, timeout_s=scene.config.timeout_s, rng=self._seed(4)
        )
        document["motions"]["home"] = back.path.tolist()
        self._execute([back.trajectory])

    def _recover(self, record: GraspRecord) -> bool:
        """After a planning failure: let go of anything held and go home; False if stuck."""
        from robots.pile_grasp import open_gripper

        open_gripper(self.scene.pile, self.scene.config.arm)
        try:
            self._home({"motions": {}})
        except MotionPlanningError as error:
            record.reason += f"; home: {error}"
            return False
        return True

    def _execute(
        self,
        parts: list[JointTrajectory],
        *,
        closes_after: int | None = None,
        opens_at_end: bool = False,
        on_gripper=None,
    ) -> None:
        whole = concatenate(parts)
        arm = self.scene.config.arm
        events = []
        if closes_after is not None:
            close_time = sum(p.duration for p in parts[: closes_after + 1])
            events.append(GripperEvent(close_time, arm, "close"))
        if opens_at_end:
            events.append(GripperEvent(whole.duration, arm, "open"))
        trajectory = JointTrajectory(
            whole.joint_names, whole.times, whole.positions, whole.velocities, tuple(events)
        )
        frame = None if self.on_frame is None else (lambda simulation: self.on_frame())
        execute_trajectory(
            trajectory, self.scene.simulation, on_gripper_event=on_gripper, on_frame=frame
        )

    def _chunk_frame(self) -> None:
        # hang_still calls back every 0.05 s; the video takes a frame every 0.2 s
        self._chunks += 1
        if self.on_frame is not None and self._chunks % 4 == 0:
            self.on_frame()

    def _save_plan(self, name: str, document: dict) -> None:
        if self.on_plan is not None:
            self.on_plan(name, document)
