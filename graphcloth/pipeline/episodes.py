"""Fold and flatten episodes: perceive, plan, move and score, one pick-and-place step at a time.

``image -> mask -> graph -> plan -> pixels + depth -> world points -> grasp poses ->
pick-and-place trajectories (Cartesian carries, :mod:`graphcloth.pipeline.carry`) -> MuJoCo
execution -> score``, with the wall time of every stage.

Folding turns each held part over along a half circle about the fold line (``carry="arc"``)
and releases it slightly beyond its target (:data:`FOLD_OVERFOLD`), on cloth that collides
with itself, so that folded layers lie on the garment rather than pass through it.

Flattening differs from folding in how a step handles the cloth: it lifts the picked node
only 3 cm, holds the top layer only and carries the node at most 5 cm per step before looking
again. The garments are light (0.2 kg/m^2) and slide over the table as a whole once a pull
has taken up the slack of the part held: on a displaced short sleeve top (seed 1) a full
12 cm pull of every layer under the gripper moved the whole garment 9 cm and doubled the
contour error, where the top layer pulled 5 cm spread the folded-up hem (score 0.40).

Failure policy (:data:`~graphcloth.pipeline.results.FAILURE_POLICIES`): a step that fails
(perception, IK, motion planning, nothing grasped, grasp slipped) is recorded with its reason
and scored as not placed; the episode then goes on with the next step (``"continue"``, the
default) or ends (``"stop"``). A diverged simulation always ends the episode, which is then
marked unstable and left out of the scores.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import networkx as nx
import numpy as np

from graphcloth.graphs import GraphError, contour_graph
from graphcloth.pipeline.carry import CarryMotion, pick_carry_place
from graphcloth.pipeline.grasping import grasp_targets
from graphcloth.pipeline.perception import Observation, PerceptionError, surface_point
from graphcloth.pipeline.results import FAILURE_POLICIES, EpisodeResult, StepResult, StepTimings
from graphcloth.pipeline.scene import GarmentScene
from graphcloth.pipeline.scoring import DEFAULT_PLACE_RADIUS, placement_error
from graphcloth.planning import fold_skeleton
from planners.motion import GripperEvent, MotionPlanner, MotionPlanningError, execute_trajectory
from planners.task import (
    MATCHES,
    Plan,
    PlanError,
    Step,
    Target,
    flatten_error,
    flatten_plan,
    flatten_score,
    fold_plan,
    match_nodes,
)
from robots.simulation import Simulation, SimulationError

__all__ = ["PerceptionRecord", "flatten", "fold"]

#: Folding lifts the held part this high (metres) before carrying it over the rest.
FOLD_LIFT_HEIGHT = 0.1
#: A released fold springs back towards its pick by about the cloth's elastogravity length
#: ``(B / (rho g)) ** (1 / 3)``, 1.0 cm at the default fabric's bending rigidity B and areal
#: density rho, more where the folded part is large: folds release this far (metres) beyond
#: their place target, as a person folding over-folds slightly. Short sleeve tops, seeds 0
#: and 1: 1 of 8 folds placed within 3 cm without, 6 of 8 with; long sleeve tops 5 of 6
#: either way.
FOLD_OVERFOLD = 0.015
#: A fold lets the held layer go this far (metres) above the layer under its place.
FOLD_RELEASE_HEIGHT = 0.01
#: Flattening puts the dragged part down on the table (metres above it when let go).
FLATTEN_RELEASE_HEIGHT = 0.0
#: Flattening lifts it only this high (metres): the part is dragged across the table.
FLATTEN_LIFT_HEIGHT = 0.03
#: Flattening holds the top layer only: vertices within this height (metres, less than the
#: 6 mm between two stacked layers of the 3 mm-radius cloth) of the highest one in reach.
FLATTEN_TOP_LAYER = 0.004
#: Flattening carries a node at most this far (metres) per step.
FLATTEN_MAX_CARRY = 0.05
#: A flattening step may raise the error by this share without ending the episode: a step
#: that slid the garment a little often leaves a part that the next one spreads (displaced
#: trousers, seed 3: 84.9 -> 86.2 px, then 41.5 px).
FLATTEN_WORSE_TOLERANCE = 0.1
#: When a flattening pick cannot be started (its points or its motion), the nodes this many
#: ring steps on either side of it, pulled to their own targets, are tried before the
#: next-ranked pick: the same part, held elsewhere. On displaced trousers (seed 1) the
#: way up after releasing the swung-out leg was blocked (a straight 0.1 m retreat, blocked
#: at 0.07-0.10 m) for nodes 42-46, not for 41 or 47.
FLATTEN_NEIGHBOUR_STEPS = 3
#: The arm holds still this long at each gripper event while the fingers move, seconds.
GRIPPER_DWELL = 0.3
#: The way back home is planned from the end of the pick and place, and the arm stops within
#: its tracking error of there (1.2e-3 rad seen): accept this much at a trajectory's start,
#: radians.
START_TOLERANCE = 0.01
#: A grasped vertex that ends farther than this beyond its distance from the grasp point at
#: the grasp has slipped, metres.
SLIP_TOLERANCE = 0.03


@dataclass(frozen=True, eq=False)
class PerceptionRecord:
    """What one perception pass saw: the observation, its graph and the plan made on it."""

    step: int
    observation: Observation
    graph: nx.Graph
    plan: Plan


class _StepFailed(Exception):
    """A step could not be completed; its message is the reason."""


class _NotStarted(_StepFailed):
    """A step failed before the arm moved (its points or its motion): the cloth is untouched."""


def _check_policy(policy: str) -> None:
    if policy not in FAILURE_POLICIES:
        raise ValueError(f"on_failure must be one of {FAILURE_POLICIES}, got {policy!r}")


def _run_step(
    scene: GarmentScene,
    observation: Observation,
    step: Step,
    record: StepResult,
    *,
    grasp_radius: float,
    lift_height: float,
    seed: int,
    carry: str = "line",
    overfold: float = 0.0,
    top_layer: float | None = None,
    release_height: float = 0.0,
    max_carry: float | None = None,
    timeout_s: float,
    on_frame: Callable[[], None] | None,
) -> None:
    """Ground, plan and execute one step into ``record``; raise _StepFailed with a reason."""
    began = time.perf_counter()
    try:
        pick_surface = surface_point(observation, step.pick.xy)
        place_surface = surface_point(observation, step.place.xy)
        if max_carry is not None:
            place_surface = _within_reach(observation, pick_surface, place_surface, max_carry)
    except PerceptionError as error:
        raise _NotStarted(f"perception: {error}") from error
    targets = grasp_targets(
        pick_surface, place_surface, scene.table_top_z, release_height=release_height
    )
    record.arm = targets.arm
    record.pick_target_m = targets.pick.tolist()
    record.place_target_m = targets.place.tolist()
    # an over-folded release can lie beyond the arm's reach (trousers' waist): then release
    # over the target itself
    releases = [targets.place + overfold * _horizontal_direction(targets.pick, targets.place)]
    if overfold > 0.0:
        releases.append(targets.place)
    record.timings.perception_s += time.perf_counter() - began
    began = time.perf_counter()
    planner = scene.planners[targets.arm]
    try:
        motion, release = _carry_to_first_reachable(
            planner, targets.pick, releases, start=scene.arm_q(targets.arm), carry=carry,
            lift_height=lift_height, timeout_s=timeout_s, seed=seed,
        )  # fmt: skip
        record.release_m = release.tolist()
        back = planner.plan(
            motion.end_q, scene.home[targets.arm], timeout_s=timeout_s, seed=seed + 2
        )
    except MotionPlanningError as error:
        raise _NotStarted(f"motion planning: {type(error).__name__}: {error}") from error
    finally:
        record.timings.motion_planning_s += time.perf_counter() - began
    grasp_problem: list[str] = []
    hold_offset: list[float] = []

    def on_gripper(event: GripperEvent, simulation: Simulation) -> None:
        site = scene.grasp_site(event.arm)
        if event.action == "close":
            held = scene.cloth.grasp(event.arm, site, grasp_radius, top_layer=top_layer)
            if len(held) == 0:
                grasp_problem.append(
                    f"nothing grasped: no garment vertex within {grasp_radius} m of the gripper"
                )
                return
            # held vertices come nearest first
            record.grasped_vertex = held[0]
            hold_offset.append(float(np.linalg.norm(scene.cloth.vertices()[held[0]] - site[:3, 3])))
        else:
            if record.grasped_vertex is not None:
                gap = np.linalg.norm(scene.cloth.vertices()[record.grasped_vertex] - site[:3, 3])
                if gap > hold_offset[0] + SLIP_TOLERANCE:
                    grasp_problem.append(
                        f"grasp slipped: the held vertex is {gap:.3f} m from the gripper, "
                        f"{hold_offset[0]:.3f} m at the grasp"
                    )
            scene.cloth.release(event.arm)

    def frame(simulation: Simulation) -> None:
        on_frame()

    began = time.perf_counter()
    try:
        for trajectory, callback in ((motion.trajectory, on_gripper), (back.trajectory, None)):
            execute_trajectory(
                trajectory, scene.simulation, on_gripper_event=callback,
                on_frame=None if on_frame is None else frame, gripper_dwell_s=GRIPPER_DWELL,
                start_tolerance=START_TOLERANCE,
            )  # fmt: skip
        scene.settle(0.5)
    finally:
        record.timings.simulation_s += time.perf_counter() - began
    if grasp_problem:
        raise _StepFailed(grasp_problem[0])


def _carry_to_first_reachable(
    planner: MotionPlanner, pick: np.ndarray, releases: list[np.ndarray], **options
) -> tuple[CarryMotion, np.ndarray]:
    """The carry from ``pick`` to the first of ``releases`` the arm can reach, and that release.

    Raises the last one's :class:`~planners.motion.MotionPlanningError` if none is reachable.
    """
    for release in releases[:-1]:
        try:
            return pick_carry_place(planner, pick, release, **options), release
        except MotionPlanningError:
            continue
    return pick_carry_place(planner, pick, releases[-1], **options), releases[-1]


def _horizontal_direction(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Unit vector (3,) from ``start`` towards ``end`` in the horizontal plane (0 if above)."""
    offset = np.array([end[0] - start[0], end[1] - start[1], 0.0])
    length = float(np.linalg.norm(offset))
    return offset / length if length > 0.0 else offset


def _within_reach(
    observation: Observation, pick: np.ndarray, place: np.ndarray, max_carry: float
) -> np.ndarray:
    """``place``, or the surface point ``max_carry`` metres from ``pick`` on the way to it."""
    offset = place[:2] - pick[:2]
    distance = float(np.hypot(*offset))
    if distance <= max_carry:
        return place
    xy = pick[:2] + offset * (max_carry / distance)
    u, v, _ = observation.camera.world_to_pixel(np.array([xy[0], xy[1], place[2]]))
    return surface_point(observation, (u, v))


def _snap(
    graph: nx.Graph, xy: tuple[float, float], radius: float, *, leaves_only: bool = False
) -> tuple[float, float]:
    """The position of the graph node (or leaf) nearest ``xy`` within ``radius`` pixels, else
    ``xy``."""
    nodes = [n for n, kind in graph.nodes(data="kind") if not leaves_only or kind == "leaf"]
    if not nodes:
        return float(xy[0]), float(xy[1])
    positions = np.array([graph.nodes[n]["pos"] for n in nodes], float)
    distance = np.hypot(*(positions - np.asarray(xy, float)).T)
    k = int(np.argmin(distance))
    return tuple(positions[k].tolist()) if distance[k] <= radius else (float(xy[0]), float(xy[1]))


def fold(
    scene: GarmentScene,
    category: str | None = None,
    *,
    up: tuple[float, float] = (0.0, -1.0),
    reperceive: bool = True,
    snap_radius_px: float = 40.0,
    on_failure: str = "continue",
    place_radius: float = DEFAULT_PLACE_RADIUS,
    grasp_radius: float = 0.04,
    carry: str = "arc",
    overfold: float = FOLD_OVERFOLD,
    lift_height: float = FOLD_LIFT_HEIGHT,
    timeout_s: float = 1.0,
    seed: int = 1,
    on_frame: Callable[[], None] | None = None,
    on_perception: Callable[[PerceptionRecord], None] | None = None,
) -> EpisodeResult:
    """Fold the scene's garment: overhead view -> skeleton -> fold plan -> Baxter executes it.

    Parameters
    ----------
    scene : GarmentScene
    category : str, optional
        Garment category for the plan (None: the generic leaves-onto-parents plan).
    up : (float, float)
        Image direction from the garment's bottom to its top (the scenes lay garments with the
        neck or waist away from Baxter: image up).
    reperceive : bool
        Look again before every step after the first (default): the step's pick and place
        pixels snap to the nearest leaf (pick) and node (place) of the new skeleton, within
        ``snap_radius_px`` (40 px, about 9 cm on the table: a fold drags the rest of the
        garment by up to about 6 cm), and
        their depths are read from the new view, so that a garment that a previous fold
        pulled along is grasped where it now lies.
    on_failure : str
        ``"continue"`` or ``"stop"`` (see the module docstring).
    place_radius : float
        A step is correct when the grasped vertex ends within this horizontal distance of its
        place target, metres (default :data:`~graphcloth.pipeline.scoring.DEFAULT_PLACE_RADIUS`).
    grasp_radius : float
        Garment vertices within this distance of the closed gripper's grasp point are held,
        metres; the point stays 2.5 cm above the table (fingertip clearance), so 4 cm reaches
        about 3 cm sideways on the cloth, one mesh edge.
    carry : str
        How the held part travels to its place
        (:func:`~graphcloth.pipeline.carry.pick_carry_place`): ``"arc"`` (default) turns it
        over about the fold line halfway between pick and place, ``"line"`` lifts it by
        ``lift_height``, carries it straight and lowers it.
    overfold : float
        The gripper releases this far beyond the place target, along the way from the pick,
        metres (:data:`FOLD_OVERFOLD`); the step is still scored against the target itself.
    lift_height : float
        Height of a ``"line"`` carry, metres.
    timeout_s : float
        OMPL time limit of each transit, seconds.
    seed : int
        Seeds IK restarts and OMPL; step ``k`` uses ``seed + 3 k``.
    on_frame : callable, optional
        Called during execution about every 0.2 simulated seconds (video frames).
    on_perception : callable, optional
        Called with a :class:`PerceptionRecord` after each perception pass (overlays).

    Returns
    -------
    EpisodeResult
        ``kind="fold"``; ``correct_fraction`` = correctly placed steps / planned steps.
    """
    _check_policy(on_failure)
    if not place_radius > 0:
        raise ValueError(f"place_radius must be positive, got {place_radius}")
    started = time.perf_counter()
    result = EpisodeResult("fold", category, policy=on_failure, place_radius_m=place_radius)
    result.initial_coverage = scene.coverage()
    began = time.perf_counter()
    first = StepTimings()
    try:
        observation = scene.observe()
        first.perception_s = time.perf_counter() - began
        began = time.perf_counter()
        skeleton = fold_skeleton(observation.mask, category=category)
        plan = fold_plan(skeleton, category=category, up=up)
    except (PerceptionError, GraphError, PlanError) as error:
        result.stopped = f"perception or planning failed: {error}"
        result.wall_time_s = time.perf_counter() - started
        return result
    first.task_planning_s = time.perf_counter() - began
    result.plan = plan
    if on_perception is not None:
        on_perception(PerceptionRecord(0, observation, skeleton, plan))
    for k, planned in enumerate(plan.steps):
        step = planned
        timings = first if k == 0 else StepTimings()
        if k > 0 and reperceive:
            began = time.perf_counter()
            try:
                observation = scene.observe()
                timings.perception_s = time.perf_counter() - began
                began = time.perf_counter()
                current = fold_skeleton(observation.mask, category=category)
                step = Step(
                    type(planned.pick)(planned.pick.node, _snap(current, planned.pick.xy,
                                                                snap_radius_px, leaves_only=True)),
                    type(planned.place)(planned.place.node, _snap(current, planned.place.xy,
                                                                  snap_radius_px)),
                )  # fmt: skip
                timings.task_planning_s = time.perf_counter() - began
                if on_perception is not None:
                    on_perception(PerceptionRecord(k, observation, current, plan))
            except (PerceptionError, GraphError) as error:
                timings.perception_s = time.perf_counter() - began
                result.steps.append(_failed(k, planned, timings, f"perception: {error}"))
                if on_failure == "stop":
                    result.stopped = f"step {k} failed"
                    break
                continue
        record = StepResult(
            k, planned.pick.node, planned.place.node, step.pick.xy, step.place.xy,
            timings=timings,
        )  # fmt: skip
        result.steps.append(record)
        try:
            _run_step(
                scene, observation, step, record, grasp_radius=grasp_radius, carry=carry,
                overfold=overfold, release_height=FOLD_RELEASE_HEIGHT,
                lift_height=lift_height, seed=seed + 3 * k, timeout_s=timeout_s,
                on_frame=on_frame,
            )  # fmt: skip
        except SimulationError as error:
            record.reason = f"simulation unstable: {error}"
            result.unstable = str(error)
            result.stopped = f"simulation unstable at step {k}"
            break
        except _StepFailed as error:
            record.reason = str(error)
        if record.grasped_vertex is not None and record.place_target_m is not None:
            vertex = scene.cloth.vertices()[record.grasped_vertex]
            record.error_m = placement_error(vertex, np.array(record.place_target_m))
            record.placed_correctly = record.reason is None and record.error_m <= place_radius
        record.coverage = scene.coverage()
        if record.reason is not None and on_failure == "stop":
            result.stopped = f"step {k} failed: {record.reason}"
            break
    result.final_coverage = scene.coverage()
    result.wall_time_s = time.perf_counter() - started
    return result


def _failed(index: int, step: Step, timings: StepTimings, reason: str) -> StepResult:
    return StepResult(
        index, step.pick.node, step.place.node, step.pick.xy, step.place.xy, reason=reason,
        timings=timings,
    )  # fmt: skip


def flatten(
    scene: GarmentScene,
    target: np.ndarray | None = None,
    *,
    max_steps: int = 4,
    n_nodes: int = 64,
    reperceive: bool = True,
    candidates: int = 3,
    match: str = "warp",
    stop_when_worse: bool = True,
    worse_tolerance: float = FLATTEN_WORSE_TOLERANCE,
    on_failure: str = "continue",
    grasp_radius: float = 0.04,
    lift_height: float = FLATTEN_LIFT_HEIGHT,
    top_layer: float | None = FLATTEN_TOP_LAYER,
    max_carry: float | None = FLATTEN_MAX_CARRY,
    timeout_s: float = 1.0,
    seed: int = 1,
    on_frame: Callable[[], None] | None = None,
    on_perception: Callable[[PerceptionRecord], None] | None = None,
) -> EpisodeResult:
    """Flatten the scene's garment towards a target state, scoring after every step.

    Parameters
    ----------
    scene : GarmentScene
    target : np.ndarray, shape (H, W), bool, optional
        Overhead mask of the target state (default: ``scene.flat_mask``, the garment as it
        lay flat before it was disturbed).
    max_steps : int
        At most this many pick-and-place steps.
    n_nodes : int
        Nodes of both contour graphs.
    reperceive : bool
        True: look and plan one step at a time (each step moves the currently worst node).
        False: plan ``max_steps`` steps from the first view and execute them in order.
    candidates : int
        With ``reperceive``, each view plans this many ranked picks
        (:func:`~planners.task.flatten_plan`); when a pick fails before the arm moves (its
        points cannot be grounded, or its straight carry or way home is blocked) the next one
        is tried in the same step, and the step fails only when all of them do. Each view
        leaves out the parts whose target an earlier step placed (``done_targets``). Before
        the next candidate, the nodes :data:`FLATTEN_NEIGHBOUR_STEPS` ring steps either side
        of a failed one are tried, each pulled to its own matched target.
    match : str
        How plans match current contour nodes to target nodes
        (:func:`~planners.task.flatten_plan`): ``"warp"`` (default), the order-keeping warp
        that leaves nodes which only drifted along the outline in place, or ``"shift"``, the
        error's best cyclic shift. Over displaced garments (seeds 0-3, 4 steps) the warp
        raised the mean final score from 0.37 / 0.27 / 0.02 to 0.41 / 0.28 / 0.28 (long
        sleeve top / short sleeve top / trousers).
    stop_when_worse : bool
        End the episode after a step that raised the error ``e`` by more than
        ``worse_tolerance``: a pull that slid the garment or bunched it again is not followed
        by pulls planned on the worse state.
    worse_tolerance : float
        Share of ``e`` before a step (>= 0) that the step may add without ending the episode
        (:data:`FLATTEN_WORSE_TOLERANCE`); 0: any raise ends it.
    lift_height : float
        As for :func:`fold`; low (:data:`FLATTEN_LIFT_HEIGHT`), so that the grasped part
        slides over the table and the rest of the garment is not hauled along.
    top_layer : float or None
        The gripper holds only the garment vertices within this height (metres) of the
        highest one in reach (:meth:`robots.cloth.Cloth.grasp`): the picked contour node of a
        folded or bunched part is its upper layer, and pulling it alone unfolds the part
        where holding every layer hauled the garment along. None: every layer.
    max_carry : float or None
        A node is carried at most this far (metres) towards its target in one step, then the
        garment is seen again. A light garment lying flat slides over the table as a whole
        once a pull takes up its slack, so a long pull translates the garment rather than
        spreading it. None: all the way.
    on_failure, grasp_radius, timeout_s, seed, on_frame, on_perception
        As for :func:`fold`.

    Returns
    -------
    EpisodeResult
        ``kind="flatten"``; ``errors`` = e before and after each step (pixels), each step's
        ``score`` = (e_initial - e_after) / e_initial.
    """
    _check_policy(on_failure)
    if max_steps < 1:
        raise ValueError(f"max_steps must be >= 1, got {max_steps}")
    if candidates < 1:
        raise ValueError(f"candidates must be >= 1, got {candidates}")
    if match not in MATCHES:
        raise ValueError(f"match must be one of {MATCHES}, got {match!r}")
    if not worse_tolerance >= 0:
        raise ValueError(f"worse_tolerance must be >= 0, got {worse_tolerance}")
    if max_carry is not None and not max_carry > 0:
        raise ValueError(f"max_carry must be positive, got {max_carry}")
    target_mask = scene.flat_mask if target is None else np.asarray(target)
    if target_mask.dtype != bool or target_mask.shape != scene.flat_mask.shape:
        raise ValueError(
            f"target must be a bool mask of shape {scene.flat_mask.shape}, got "
            f"{target_mask.dtype} {target_mask.shape}"
        )
    started = time.perf_counter()
    category = scene.config.category
    result = EpisodeResult("flatten", category, policy=on_failure)
    result.initial_coverage = scene.coverage()
    try:
        goal = contour_graph(target_mask, n_nodes=n_nodes, category=category)
    except GraphError as error:
        raise ValueError(f"the target mask has no usable contour: {error}") from error
    pending: list[Step] = []
    # (observation, contour graph) of the garment as it lies now: the view taken after a step
    # is the next step's
    view = None
    for k in range(max_steps):
        timings = StepTimings()
        began = time.perf_counter()
        try:
            if view is None:
                seen = scene.observe()
                view = (seen, contour_graph(seen.mask, n_nodes=n_nodes, category=category))
            observation, current = view
            timings.perception_s = time.perf_counter() - began
            began = time.perf_counter()
            if k == 0:
                result.errors.append(flatten_error(current, goal))
            if k == 0 or reperceive:
                matched = match_nodes(current, goal, match=match)
                plan = flatten_plan(
                    current, goal, max_steps=candidates if reperceive else max_steps,
                    done_targets=[s.place_node for s in result.steps if s.reason is None],
                    match=matched,
                )  # fmt: skip
                pending = list(plan.steps)
                if result.plan is None:
                    result.plan = plan
            timings.task_planning_s = time.perf_counter() - began
        except (PerceptionError, GraphError, PlanError) as error:
            result.stopped = f"perception or planning failed before step {k}: {error}"
            break
        if on_perception is not None:
            on_perception(PerceptionRecord(k, observation, current, plan))
        if not pending:
            result.stopped = f"no node is off its target before step {k}: nothing to flatten"
            break
        # reperceiving plans ranked candidates for this one step; otherwise the next planned one
        tried = pending if reperceive else pending[:1]
        pending = [] if reperceive else pending[1:]
        if reperceive:
            tried = _with_ring_neighbours(tried, current, goal, matched.target_index)
        try:
            record = _run_first_feasible(
                k, tried, result, scene, observation, timings, grasp_radius=grasp_radius,
                lift_height=lift_height, seed=seed + 3 * k, timeout_s=timeout_s,
                on_frame=on_frame, top_layer=top_layer, max_carry=max_carry,
                release_height=FLATTEN_RELEASE_HEIGHT,
            )  # fmt: skip
        except SimulationError as error:
            result.steps[-1].reason = f"simulation unstable: {error}"
            result.unstable = str(error)
            result.stopped = f"simulation unstable at step {k}"
            break
        began = time.perf_counter()
        view = None
        try:
            seen = scene.observe()
            after = contour_graph(seen.mask, n_nodes=n_nodes, category=category)
            view = (seen, after)
            record.error_px = flatten_error(after, goal)
            record.score = flatten_score(result.errors[0], record.error_px)
            result.errors.append(record.error_px)
        except (PerceptionError, GraphError) as error:
            record.reason = record.reason or f"perception after the step: {error}"
        record.timings.perception_s += time.perf_counter() - began
        record.coverage = scene.coverage()
        if record.reason is not None and on_failure == "stop":
            result.stopped = f"step {k} failed: {record.reason}"
            break
        if (
            stop_when_worse
            and record.error_px is not None
            and record.error_px > (1 + worse_tolerance) * result.errors[-2]
        ):
            result.stopped = (
                f"step {k} raised the error from {result.errors[-2]:.1f} to "
                f"{record.error_px:.1f} px: stopping"
            )
            break
        if not reperceive and not pending:
            break
    result.final_coverage = scene.coverage()
    result.wall_time_s = time.perf_counter() - started
    return result


def _with_ring_neighbours(
    steps: list[Step], current: nx.Graph, goal: nx.Graph, pairs: np.ndarray
) -> list[Step]:
    """Each step followed by the steps that pull the nodes :data:`FLATTEN_NEIGHBOUR_STEPS`
    ring steps after and before its pick to their matched targets ``pairs[node]``."""
    n = current.number_of_nodes()
    tried = []
    for planned in steps:
        tried.append(planned)
        for offset in (FLATTEN_NEIGHBOUR_STEPS, -FLATTEN_NEIGHBOUR_STEPS):
            node = (planned.pick.node + offset) % n
            place = int(pairs[node])
            tried.append(
                Step(
                    Target(node, current.nodes[node]["pos"]),
                    Target(place, goal.nodes[place]["pos"]),
                )
            )
    return tried


def _run_first_feasible(
    k: int,
    steps: list[Step],
    result: EpisodeResult,
    scene: GarmentScene,
    observation: Observation,
    timings: StepTimings,
    **options,
) -> StepResult:
    """Run the first of ``steps`` that gets past grounding and motion planning as step ``k``.

    Its record is appended to ``result.steps`` and returned; when none of them gets that far,
    the last one's record holds all their reasons. A diverged simulation propagates.
    """
    skipped: list[str] = []
    for step in steps:
        record = StepResult(
            k, step.pick.node, step.place.node, step.pick.xy, step.place.xy, timings=timings
        )
        result.steps.append(record)
        try:
            _run_step(scene, observation, step, record, **options)
        except _NotStarted as error:
            skipped.append(f"node {step.pick.node}: {error}")
            result.steps.pop()
            continue
        except _StepFailed as error:
            record.reason = str(error)
        return record
    record.reason = "; ".join(skipped)
    result.steps.append(record)
    return record
