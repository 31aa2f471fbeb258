"""One Baxter arm in a scene: collision-free joint trajectories from OMPL, shortened and timed."""

from __future__ import annotations

import numpy as np

from planners.motion.collision import DEFAULT_CLEARANCE, DEFAULT_RESOLUTION, CollisionChecker
from planners.motion.errors import (
    GoalInCollision,
    GoalUnreachable,
    InvalidPath,
    PlannerStatistics,
    StartInCollision,
)
from planners.motion.motion_plan import MotionPlan
from planners.motion.ompl_planning import (
    check_planner_name,
    check_planner_range,
    check_timeout,
    ompl_seed,
    plan_joint_path,
)
from planners.motion.shortcut import shorten_path
from planners.motion.time_parameterisation import (
    default_acceleration_limit,
    merged_waypoints,
    slow_end_caps,
    time_parameterise,
    time_parameterise_through,
)
from planners.motion.trajectory import JointTrajectory
from planners.timing import timed
from robots.baxter import BaxterModel
from robots.checks import (
    ArgumentTypeError,
    ArgumentValueError,
    check_integer,
    check_number,
    check_vector,
)
from robots.kinematics import IKError, solve_ik

#: RRT-Connect's longest extension, radians. OMPL's default (a fifth of the joint space's
#: extent, about 2.4 rad for a Baxter arm) makes long edges that graze obstacles and fail
#: after tens of checked configurations; measured on the suite and random table scenes,
#: 0.5 rad checks about half as many configurations per query (plan and shortcutting).
RRT_CONNECT_RANGE = 0.5


class MotionPlanner:
    """Plans collision-free motions of one Baxter arm among the obstacles of its model.

    Parameters
    ----------
    robot : BaxterModel
        An arm model (``load_baxter("left")``), with scene obstacles added if any.
    planner : str
        OMPL planner name (see :data:`planners.motion.ompl_planning.PLANNER_NAMES`).
    resolution : float
        Largest joint-space step (radians, Euclidean) between configurations checked on edges,
        at least 1e-3.
    acceleration_limit : np.ndarray, shape (7,), optional
        rad/s^2; default: velocity limit / 0.5 s (the URDF has no acceleration limits).
    shortcut_attempts : int
        Random shortcut tries after greedy vertex skipping.
    planner_range : float, optional
        Longest tree extension for planners with a range, radians. Default:
        :data:`RRT_CONNECT_RANGE` for RRT-Connect, OMPL's own default for the others.
    clearance : float
        Least distance kept from scene obstacles at every checked configuration (start and
        goal included), metres. The default (:data:`DEFAULT_CLEARANCE`, 2 mm) keeps paths off
        obstacles between checked configurations; about 1 cm keeps them off under the
        deviations of MuJoCo's tracking controller; 0 allows exact contact.
    direct_first : bool
        Try the straight edge from start to goal before running the OMPL planner (the
        statistics then say ``status="Direct edge"``).
    """

    def __init__(
        self,
        robot: BaxterModel,
        *,
        planner: str = "RRTConnect",
        resolution: float = DEFAULT_RESOLUTION,
        acceleration_limit: np.ndarray | None = None,
        shortcut_attempts: int = 10,
        planner_range: float | None = None,
        clearance: float = DEFAULT_CLEARANCE,
        direct_first: bool = True,
    ):
        if robot.arm is None:
            raise ArgumentValueError(
                "MotionPlanner needs a one-arm model: load_baxter('left'/'right')"
            )
        self.robot = robot
        self.arm = robot.arm
        self.planner = check_planner_name(planner)
        self.checker = CollisionChecker.for_robot(robot, resolution=resolution, clearance=clearance)
        self.velocity_limit = np.asarray(robot.velocity_limit, dtype=np.float64)
        if acceleration_limit is None:
            self.acceleration_limit = default_acceleration_limit(self.velocity_limit)
        else:
            self.acceleration_limit = check_vector(
                acceleration_limit, "acceleration_limit", length=len(self.velocity_limit)
            )
            if not (self.acceleration_limit > 0).all():
                raise ArgumentValueError(
                    f"acceleration_limit must be positive, got {self.acceleration_limit.tolist()}"
                )
        self.shortcut_attempts = check_integer(
            shortcut_attempts, "shortcut_attempts", minimum=0, maximum=100_000
        )
        if planner_range is None and planner == "RRTConnect":
            planner_range = RRT_CONNECT_RANGE
        self.planner_range = check_planner_range(planner_range, planner)
        if not isinstance(direct_first, bool):
            raise ArgumentTypeError(f"direct_first must be True or False, got {direct_first!r}")
        self.direct_first = direct_first

    @property
    def resolution(self) -> float:
        """Edge-checking resolution, radians."""
        return self.checker.resolution

    def _why_invalid(self, q: np.ndarray) -> str:
        if not self.checker.within_limits(q):
            outside = (q < self.robot.lower) | (q > self.robot.upper)
            names = [self.robot.joint_names[i] for i in np.flatnonzero(outside)]
            return f"outside the joint limits of {names}"
        pairs = self.robot.colliding_pairs(q)
        if not pairs:
            return f"closer than the clearance of {self.checker.clearance} m to an obstacle"
        return f"in collision: {pairs}"

    def check_start(self, start: np.ndarray) -> np.ndarray:
        """Return ``start`` as a vector, or raise :class:`StartInCollision` saying why."""
        q = self.robot.check_q(start)
        if not self.checker.is_valid(q):
            raise StartInCollision(f"start configuration is {self._why_invalid(q)}")
        return q

    def check_goal(self, goal: np.ndarray) -> np.ndarray:
        """Return ``goal`` as a vector, or raise :class:`GoalInCollision` saying why."""
        q = self.robot.check_q(goal)
        if not self.checker.is_valid(q):
            raise GoalInCollision(f"goal configuration is {self._why_invalid(q)}")
        return q

    def time_path(
        self,
        path: np.ndarray,
        *,
        through: bool = False,
        tool_speed: float | None = None,
        tool_acceleration: float | None = None,
        tool_end: tuple[float, float] | None = None,
    ) -> JointTrajectory:
        """Timed trajectory through a path within this planner's velocity/acceleration limits.

        Parameters
        ----------
        path : np.ndarray, shape (K, 7)
            Waypoints, radians.
        through : bool
            False (default): stop at every waypoint (:func:`time_parameterise`). True: pass
            through them (:func:`time_parameterise_through`, for the many short segments of a
            Cartesian move); the chord between every two consecutive knots is checked
            collision-free.
        tool_speed, tool_acceleration : float, optional
            With ``through``: the grasp frame moves at most this fast (m/s) and speeds up or
            slows down along the path at most this fast (m/s^2), segment by segment.
        tool_end : (float, float), optional
            With ``through``: ``(length, speed)``, the grasp frame moves at most ``speed``
            (m/s, > 0) on the segments that end within ``length`` (m, > 0) of the path's end,
            measured along its grasp-frame path (a carry that slows down onto its place).

        Raises
        ------
        InvalidPath
            A chord of a path timed through its waypoints collides.
        """
        if not isinstance(through, bool):
            raise ArgumentTypeError(f"through must be True or False, got {through!r}")
        if not through:
            if tool_speed is not None or tool_acceleration is not None or tool_end is not None:
                raise ArgumentValueError(
                    "tool_speed, tool_acceleration and tool_end need through=True"
                )
            return time_parameterise(
                path, self.robot.joint_names, self.velocity_limit, self.acceleration_limit
            )
        points = merged_waypoints(path)
        caps = {}
        if tool_speed is not None or tool_acceleration is not None or tool_end is not None:
            tool = np.array([self.robot.forward_kinematics(q)[:3, 3] for q in points])
            # joint-space length per metre of grasp-frame travel, segment by segment
            with np.errstate(divide="ignore"):
                ratio = np.linalg.norm(np.diff(points, axis=0), axis=1) / np.linalg.norm(
                    np.diff(tool, axis=0), axis=1
                )
            for key, limit in (
                ("segment_speed_limit", tool_speed),
                ("segment_acceleration_limit", tool_acceleration),
            ):
                if limit is not None:
                    caps[key] = check_number(limit, key, minimum=0.0, low_open=True) * ratio
            if tool_end is not None:
                caps["segment_speed_limit"] = slow_end_caps(
                    tool, ratio, caps.get("segment_speed_limit"), tool_end
                )
        trajectory = time_parameterise_through(
            points, self.robot.joint_names, self.velocity_limit, self.acceleration_limit, **caps
        )
        knots = trajectory.positions
        for index, (a, b) in enumerate(zip(knots[:-1], knots[1:], strict=True)):
            if not self.checker.motion_valid(a, b):
                raise InvalidPath(f"the timed path's chord {index} collides")
        return trajectory

    def plan(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        *,
        timeout_s: float = 1.0,
        rng: int | np.random.Generator = 1,
        verify: bool = False,
    ) -> MotionPlan:
        """Collision-free, shortened and timed motion from ``start`` to ``goal``.

        Parameters
        ----------
        start, goal : np.ndarray, shape (7,)
            Configurations of the arm, radians.
        timeout_s : float
            Time limit of the OMPL search, seconds, in (0, inf] (``inf``: until a solution is
            found). It holds whatever the other options: a solution that comes later than
            ``timeout_s`` + :data:`~planners.motion.ompl_planning.LATE_SLACK_S` is refused
            (:class:`PlannerTimeout`). The direct edge tried first and the shortening and
            timing after the search are not counted (they are bounded by one edge check and
            ``shortcut_attempts``).
        rng : int or numpy.random.Generator
            An integer seeds OMPL (1 .. 2**32 - 1) and the shortcutting; a generator draws
            OMPL's seed (:func:`~planners.motion.ompl_planning.ompl_seed`) and then shortcuts.
        verify : bool
            Check the final path again, edge by edge (every edge is already checked as it is
            built; this repeats the work as a safeguard).

        Raises
        ------
        StartInCollision, GoalInCollision
            Invalid start or goal (collision or joint limits).
        PlannerTimeout
            No solution within ``timeout_s``, or only a late one (carries the statistics).
        InvalidPath
            ``verify`` found an invalid edge.
        """
        timeout_s = check_timeout(timeout_s)
        if not isinstance(verify, bool):
            raise ArgumentTypeError(f"verify must be True or False, got {verify!r}")
        start = self.check_start(start)
        goal = self.check_goal(goal)
        counters = (self.checker.state_checks, self.checker.motion_checks)
        edge_states = self.checker.states_in_edges
        seed = ompl_seed(rng)
        shortcut_rng = rng if isinstance(rng, np.random.Generator) else seed
        with timed() as planning:
            if self.direct_first and self.checker.motion_valid(start, goal):
                raw_path = np.vstack([start, goal])
                status = "Direct edge"
            else:
                found = plan_joint_path(
                    self.checker,
                    start,
                    goal,
                    planner=self.planner,
                    timeout_s=timeout_s,
                    rng=seed,
                    planner_range=self.planner_range,
                )
                raw_path, status = found.path, found.statistics.status
        # The statistics cover the direct try too, whether it succeeded or not.
        statistics = PlannerStatistics(
            planner=self.planner,
            status=status,
            plan_time_s=planning.seconds,
            state_checks=self.checker.state_checks - counters[0],
            motion_checks=self.checker.motion_checks - counters[1],
            states_in_edges=self.checker.states_in_edges - edge_states,
        )
        with timed() as simplifying:
            path = shorten_path(
                raw_path,
                self.checker.motion_valid,
                shortcut_rng,
                attempts=self.shortcut_attempts,
                resolution=self.checker.resolution,
            )
        with timed() as parameterising:
            trajectory = self.time_path(path)
        if verify and not self.checker.path_valid(path):
            raise InvalidPath("the post-processed path has an edge in collision")
        return MotionPlan(
            trajectory=trajectory,
            path=path,
            raw_path=raw_path,
            statistics=statistics,
            simplify_time_s=simplifying.seconds,
            parameterise_time_s=parameterising.seconds,
        )

    def solve_ik(
        self,
        target: np.ndarray,
        *,
        q0: np.ndarray | None = None,
        rng: int | np.random.Generator = 0,
    ) -> np.ndarray:
        """Collision-free configuration putting the grasp frame at ``target``.

        Parameters
        ----------
        target : np.ndarray, shape (4, 4) or (3,)
            World pose of the grasp frame, or a position reached top-down (gripper pointing
            down, yaw free). Metres.
        q0 : np.ndarray, shape (7,), optional
            First IK start (default: the ready pose).
        rng : int or numpy.random.Generator
            Seed or generator of the IK restarts.

        Raises
        ------
        GoalUnreachable
            Out of reach, or no collision-free solution found.
        """
        try:
            target = np.asarray(target, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ArgumentTypeError(
                f"target must be a (4, 4) pose or a (3,) position, got {target!r}"
            ) from error
        mode = "top_down" if target.shape == (3,) else "pose"
        try:
            solution = solve_ik(self.robot, target, mode=mode, q0=q0, rng=rng, collision_free=True)
        except IKError as error:
            raise GoalUnreachable(str(error)) from error
        return solution.q

    def cartesian_path(
        self, start: np.ndarray, displacement: np.ndarray, *, step: float = 0.01
    ) -> np.ndarray:
        """Joint path moving the grasp frame along a straight line, orientation kept.

        Parameters
        ----------
        start : np.ndarray, shape (7,)
            Valid configuration, radians.
        displacement : np.ndarray, shape (3,)
            World-frame translation of the grasp frame, metres.
        step : float
            Distance between consecutive IK targets on the line, metres (at least 1e-3).

        Returns
        -------
        np.ndarray, shape (K, 7)
            Waypoints from ``start``; every edge checked collision-free.

        Raises
        ------
        GoalUnreachable
            IK fails on the line, or jumps (more than 0.25 rad in a joint between steps).
        InvalidPath
            The line is blocked (an edge collides).
        """
        displacement = check_vector(displacement, "displacement", length=3)
        # cartesian_waypoints checks the start (limits, collisions); here only its shape
        origin = self.robot.forward_kinematics(self.robot.check_q(start))[:3, 3]
        return self.cartesian_waypoints(start, origin + displacement[None, :], step=step)

    def cartesian_waypoints(
        self, start: np.ndarray, points: np.ndarray, *, step: float = 0.01
    ) -> np.ndarray:
        """Joint path moving the grasp frame through positions joined by lines, orientation kept.

        Parameters
        ----------
        start : np.ndarray, shape (7,)
            Valid configuration, radians.
        points : np.ndarray, shape (P, 3)
            World positions the grasp frame passes through after its start, in order, metres.
        step : float
            Longest distance between consecutive IK targets along each line, metres (at least
            1e-3).

        Returns
        -------
        np.ndarray, shape (K, 7)
            Waypoints from ``start``; every edge checked collision-free.

        Raises
        ------
        GoalUnreachable
            IK fails on the way, or jumps (more than 0.25 rad in a joint between steps).
        InvalidPath
            The way is blocked (an edge collides).
        """
        start = self.check_start(start)
        # 1 mm: a metre of path is then 1,000 IK solves
        step = check_number(step, "step", minimum=1e-3)
        try:
            points = np.asarray(points, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ArgumentTypeError(f"points must be (P, 3) numbers, got {points!r}") from error
        if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
            raise ArgumentValueError(f"points must have shape (P >= 1, 3), got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise ArgumentValueError("points must be finite")
        pose = self.robot.forward_kinematics(start)
        corners = np.vstack([pose[:3, 3], points])
        targets = []
        for a, b in zip(corners[:-1], corners[1:], strict=True):
            count = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
            targets.extend(a + (b - a) * (k / count) for k in range(1, count + 1))
        travelled = np.cumsum(
            np.linalg.norm(np.diff(np.vstack([corners[:1], targets]), axis=0), axis=1)
        )
        total = float(travelled[-1])
        path = [start]
        for position, done in zip(targets, travelled, strict=True):
            target = pose.copy()
            target[:3, 3] = position
            where = f"Cartesian path of {total:.3f} m"
            try:
                q = solve_ik(self.robot, target, mode="pose", q0=path[-1], restarts=0).q
            except IKError as error:
                raise GoalUnreachable(f"{where} fails at {done:.3f} m: {error}") from error
            if np.max(np.abs(q - path[-1])) > 0.25:
                raise GoalUnreachable(f"{where} needs a joint jump at {done:.3f} m")
            if not self.checker.motion_valid(path[-1], q):
                why = self._why_invalid(q) if not self.checker.is_valid(q) else "on the way there"
                raise InvalidPath(f"{where} is blocked at {done:.3f} m: {why}")
            path.append(q)
        return np.array(path)
