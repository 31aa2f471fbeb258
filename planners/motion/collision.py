"""Fast exact collision checking of configurations and straight joint-space edges.

Exactness: every answer comes from coal's narrow phase on the model's own collision geometry
(the URDF's primitives and meshes, scene obstacles). Speed comes from a broad phase that skips
the narrow phase for pairs whose axis-aligned boxes are apart, and from the order in which an
edge's configurations are visited (far end first, then coarse to fine), so that a blocked
edge is usually rejected after its first few configurations.

The broad phase is coal's naive manager (every pair of boxes compared): with the 40-50
geometries of a Baxter scene it costs less than maintaining a tree, and less per configuration
than Pinocchio's batched ``computeCollisionsInParallel`` on its dynamic AABB-tree pool (the
figures are in the README's measured section). The dynamic AABB-tree *array* manager is not
used: it misses collisions the others find.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from robots.checks import ArgumentValueError, check_number

#: Default largest joint-space step (Euclidean norm over the arm joints, radians) between two
#: configurations checked along an edge. At Baxter's reach (about 1.2 m from the shoulder) it
#: moves the gripper by at most about 2.4 cm.
DEFAULT_RESOLUTION = 0.02

#: Default clearance the planner keeps from scene obstacles, metres. Paths shortened against
#: obstacles otherwise graze them between the configurations checked along an edge (the
#: README's measured section has the suite's counts with and without it).
DEFAULT_CLEARANCE = 0.002


@functools.lru_cache(maxsize=1024)
def bisection_order(count: int) -> np.ndarray:
    """Indices ``0 .. count-1`` ordered coarse to fine (midpoint first, then quarter points...).

    Cached per ``count`` (edges of a query share a few lengths; the ordering is pure Python).

    Parameters
    ----------
    count : int
        Number of configurations along an edge.

    Returns
    -------
    np.ndarray of int, shape (count,)
        A permutation of ``range(count)``, read-only.
    """
    if count < 0:
        raise ArgumentValueError(f"count must be >= 0, got {count}")
    order: list[int] = []
    intervals = deque([(0, count - 1)])
    while intervals:
        low, high = intervals.popleft()
        if low > high:
            continue
        middle = (low + high) // 2
        order.append(middle)
        intervals.append((low, middle - 1))
        intervals.append((middle + 1, high))
    result = np.asarray(order, dtype=np.int64)
    result.setflags(write=False)
    return result


@functools.lru_cache(maxsize=1024)
def edge_check_order(count: int) -> np.ndarray:
    """Order in which the ``count`` configurations of an edge (``q1`` last) are checked.

    The far end first: RRT-Connect extends its start tree towards a sampled configuration
    without checking it alone, and a sample in collision is then rejected by one check
    instead of tens. The others follow coarse to fine (:func:`bisection_order`).

    Returns
    -------
    np.ndarray of int, shape (count,)
        A permutation of ``range(count)``, read-only.
    """
    if count < 1:
        raise ArgumentValueError(f"an edge has at least one configuration, got {count}")
    order = np.concatenate([[count - 1], bisection_order(count - 1)]).astype(np.int64)
    order.setflags(write=False)
    return order


def _pairs_with(collision_model: pin.GeometryModel, names: Sequence[str]) -> list[int]:
    """Indices of the collision pairs that involve a geometry of one of ``names``."""
    unknown = [name for name in names if not collision_model.existGeometryName(name)]
    if unknown:
        raise ArgumentValueError(f"the collision model has no geometries named {unknown}")
    ids = {collision_model.getGeometryId(name) for name in names}
    return [
        index
        for index, pair in enumerate(collision_model.collisionPairs)
        if pair.first in ids or pair.second in ids
    ]


class CollisionChecker:
    """Validity of configurations and straight edges for a Pinocchio model and its collision pairs.

    Parameters
    ----------
    model : pin.Model
        Kinematic model; configurations are vectors of shape (model.nq,).
    collision_model : pin.GeometryModel
        Collision geometry with the pairs to check (self and scene).
    lower, upper : np.ndarray, shape (nq,)
        Joint position limits; configurations outside them are invalid.
    resolution : float
        Largest joint-space step (Euclidean norm, radians) between configurations checked along
        an edge, in [1e-3, inf).
    clearance : float
        Metres: a pair of the robot and a geometry named in ``obstacle_names`` counts as in
        collision when closer than this (coal's security margin). Keeps planned motions away
        from obstacles by what execution may deviate from them; 0 checks exact contact.
    obstacle_names : sequence of str
        Scene obstacles that ``clearance`` applies to.

    Notes
    -----
    The checker owns its work buffers (kinematics data and one broad-phase manager), so one
    checker must not be used from two threads at once; make one per thread. Counters of the
    checks made are kept in :attr:`state_checks`, :attr:`motion_checks` and
    :attr:`states_in_edges` for planner statistics.
    """

    def __init__(
        self,
        model: pin.Model,
        collision_model: pin.GeometryModel,
        lower: np.ndarray,
        upper: np.ndarray,
        *,
        resolution: float = DEFAULT_RESOLUTION,
        clearance: float = 0.0,
        obstacle_names: Sequence[str] = (),
    ) -> None:
        # 1e-3 rad: an edge across the arm's whole joint space (about 13 rad) is then at most
        # 13,000 configurations; finer ones make an edge check run for seconds.
        resolution = check_number(resolution, "resolution", minimum=1e-3)
        clearance = check_number(clearance, "clearance", minimum=0.0)
        if len(collision_model.collisionPairs) == 0:
            raise ArgumentValueError("the collision model has no collision pairs to check")
        self.model = model
        self.collision_model = collision_model
        self.lower = np.asarray(lower, dtype=np.float64).copy()
        self.upper = np.asarray(upper, dtype=np.float64).copy()
        if self.lower.shape != (model.nq,) or self.upper.shape != (model.nq,):
            raise ArgumentValueError(f"lower and upper must have shape ({model.nq},)")
        self.resolution = float(resolution)
        self.clearance = float(clearance)
        self._data = model.createData()
        self._geometry_data = pin.GeometryData(collision_model)
        for index in _pairs_with(collision_model, obstacle_names):
            self._geometry_data.collisionRequests[index].security_margin = self.clearance
        self._manager = pin.BroadPhaseManager_NaiveCollisionManager(
            model, collision_model, self._geometry_data
        )
        self.state_checks = 0
        self.motion_checks = 0
        self.states_in_edges = 0

    @classmethod
    def for_robot(
        cls, robot, *, resolution: float = DEFAULT_RESOLUTION, clearance: float = 0.0
    ) -> CollisionChecker:
        """Checker for a :class:`robots.baxter.BaxterModel` (its model, pairs, limits and
        obstacles, which ``clearance`` applies to)."""
        return cls(
            robot.model,
            robot.collision_model,
            robot.lower,
            robot.upper,
            resolution=resolution,
            clearance=clearance,
            obstacle_names=robot.obstacle_names,
        )

    @property
    def nq(self) -> int:
        """Length of a configuration vector."""
        return self.model.nq

    def reset_counters(self) -> None:
        """Set the check counters back to zero."""
        self.state_checks = 0
        self.motion_checks = 0
        self.states_in_edges = 0

    def within_limits(self, q: np.ndarray) -> bool:
        """Whether ``q`` lies within the joint position limits."""
        # ndarray methods: this runs twice per edge check, np.all's wrapper costs more.
        return bool((q >= self.lower).all() and (q <= self.upper).all())

    def in_collision(self, q: np.ndarray) -> bool:
        """Whether any checked pair is in contact at ``q`` (limits not considered)."""
        self.state_checks += 1
        return bool(pin.computeCollisions(self.model, self._data, self._manager, q, True))

    def is_valid(self, q: np.ndarray) -> bool:
        """Whether ``q`` is within the joint limits and collision-free.

        Parameters
        ----------
        q : np.ndarray, shape (nq,)
            Configuration, radians.
        """
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (self.nq,):
            raise ArgumentValueError(f"configuration must have shape ({self.nq},), got {q.shape}")
        return self.within_limits(q) and not self.in_collision(q)

    def collisions(self, configurations: np.ndarray, *, stop_at_first: bool = False) -> np.ndarray:
        """Collision flags of many configurations, checked in the order given.

        Parameters
        ----------
        configurations : np.ndarray, shape (N, nq)
        stop_at_first : bool
            Stop at the first colliding configuration; later flags are then False, but
            ``any()`` of the result is still exact.

        Returns
        -------
        np.ndarray of bool, shape (N,)
            True where the configuration collides.
        """
        configurations = np.ascontiguousarray(configurations, dtype=np.float64)
        if configurations.ndim != 2 or configurations.shape[1] != self.nq:
            raise ArgumentValueError(
                f"configurations must have shape (N, {self.nq}), got {configurations.shape}"
            )
        flags = np.zeros(len(configurations), dtype=bool)
        model, data, manager = self.model, self._data, self._manager
        checked = 0
        for index, q in enumerate(configurations):
            checked += 1
            if pin.computeCollisions(model, data, manager, q, True):
                flags[index] = True
                if stop_at_first:
                    break
        self.states_in_edges += checked
        return flags

    def edge_configurations(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """Configurations checked on the edge ``q0 -> q1``, excluding ``q0``, including ``q1``.

        Returns
        -------
        np.ndarray, shape (K, nq)
            ``K = ceil(|q1 - q0| / resolution)`` (at least 1) evenly spaced configurations.
        """
        q0 = np.asarray(q0, dtype=np.float64)
        q1 = np.asarray(q1, dtype=np.float64)
        steps = max(1, math.ceil(float(np.linalg.norm(q1 - q0)) / self.resolution))
        fractions = np.arange(1, steps + 1, dtype=np.float64) / steps
        return q0 + fractions[:, None] * (q1 - q0)

    def motion_valid(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        """Whether the straight edge ``q0 -> q1`` is collision-free at the checker's resolution.

        ``q0`` is assumed valid (it is the edge's known end, as in OMPL's motion validators);
        ``q1`` and every configuration between are checked. Both ends must be within limits,
        and the limits are convex, so the whole edge is.
        """
        self.motion_checks += 1
        if not (self.within_limits(q0) and self.within_limits(q1)):
            return False
        configurations = self.edge_configurations(q0, q1)
        ordered = configurations[edge_check_order(len(configurations))]
        return not bool(self.collisions(ordered, stop_at_first=True).any())

    def path_valid(self, path: np.ndarray) -> bool:
        """Whether every configuration and every edge of a piecewise-linear path is valid.

        Parameters
        ----------
        path : np.ndarray, shape (K, nq)
            Waypoints, radians.
        """
        path = np.asarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[1] != self.nq or len(path) == 0:
            raise ArgumentValueError(f"path must have shape (K >= 1, {self.nq}), got {path.shape}")
        if not self.is_valid(path[0]):
            return False
        return all(self.motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True))
