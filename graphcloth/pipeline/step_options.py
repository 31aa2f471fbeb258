"""The options of one pick-and-place step (:class:`StepOptions`), made by an episode config
(:meth:`graphcloth.pipeline.config.FoldConfig.step_options`,
:meth:`graphcloth.pipeline.flatten_config.FlattenConfig.step_options`)."""

from __future__ import annotations

from dataclasses import dataclass

from planners.motion.carries import Carry

__all__ = ["StepOptions"]


@dataclass(frozen=True)
class StepOptions:
    """How one pick-and-place step grounds, moves and checks (made by an episode config).

    Attributes
    ----------
    carry : Carry
        The carry of :func:`planners.motion.pick_and_place`.
    grasp_radius : float
        Garment vertices within this distance of the closed gripper's grasp point are held, m.
    release_height : float
        The gripper lets go this far above the surface under the place, metres.
    overfold : float
        The release lies this far beyond the place, away from the pick, metres (0: at it).
    top_layer : float or None
        Hold only the vertices within this height of the highest one in reach, metres.
    max_carry : float or None
        Carry a node at most this far towards its place in one step, metres.
    timeout_s : float
        OMPL time limit of each transit, seconds.
    gripper_dwell_s : float
        The arm holds still this long at each gripper event, seconds.
    tracking_tolerance : float
        Largest joint gap accepted between where the arm stopped and a trajectory's start,
        radians.
    slip_tolerance : float
        A held vertex that ends this much farther from the gripper than at the grasp has
        slipped, metres.
    settle_s : float
        Simulated time the cloth settles after a step, seconds.
    timing : str
        How the Cartesian moves are timed (:func:`planners.motion.pick_and_place`'s
        ``timing``; default ``"stop"``).
    robot_only_transits : bool
        Run the empty-handed motions in the scene without the garment
        (:attr:`~graphcloth.pipeline.scene.GarmentScene.robot_simulation`; default False).
    release_pause_s : float
        The arm holds still at the release point this long before letting go, simulated
        seconds (default 0; it stops sooner once the cloth rests).
    release_open_s : float
        The hold on the cloth eases over this long before it lets go, simulated seconds
        (default 0: at once; :func:`graphcloth.pipeline.step_execution.ease_release`).
    short_releases_m : tuple of float
        Where neither the over-folded release nor the target itself is reachable, the release
        is tried this far short of the target along the carry, in order, metres (default
        none).
    grasp_vertices : int or None
        Hold at most this many of the vertices in reach, nearest first (default None: every
        grasp slot; :meth:`robots.cloth_runtime.Cloth.grasp`'s ``most``).
    turn_patch : bool
        Turn the held patch over with the carry (:mod:`graphcloth.pipeline.patch_turn`;
        default False: it keeps its offsets in the gripper's frame).
    """

    carry: Carry
    grasp_radius: float
    release_height: float
    overfold: float
    top_layer: float | None
    max_carry: float | None
    timeout_s: float
    gripper_dwell_s: float
    tracking_tolerance: float
    slip_tolerance: float
    settle_s: float
    timing: str = "stop"
    robot_only_transits: bool = False
    release_pause_s: float = 0.0
    release_open_s: float = 0.0
    short_releases_m: tuple[float, ...] = ()
    grasp_vertices: int | None = None
    turn_patch: bool = False
