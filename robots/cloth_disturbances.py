"""Disturbances of a simulated garment: settling, random drags and crumpling drops.

Each pulls one vertex along waypoints with the garment's world-anchored drag constraint
(:meth:`robots.cloth_runtime.Cloth.pin_vertex`), lets go and lets the cloth settle; the random
choices come from ``rng`` (a seed or a ``numpy.random.Generator``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from robots.checks import (
    ArgumentValueError,
    as_generator,
    check_integer,
    check_number,
    check_vector,
)
from robots.cloth_model import ClothGarment
from robots.cloth_runtime import Cloth
from robots.simulation import Simulation, step_checked

#: Longest settling time accepted, simulated seconds (a minute is ten times any garment's need).
MAX_SETTLE_S = 60.0
#: Highest lift or drop accepted above the table top, m (Baxter's reach above the table).
MAX_LIFT_M = 1.0
#: Most drops of one crumple.
MAX_DROPS = 100
#: Slowest and fastest pulling point accepted, m/s: one simulation step per speed x timestep,
#: so that a 1 mm/s drag of 20 cm would take 100,000 steps.
MIN_SPEED, MAX_SPEED = 0.05, 5.0

__all__ = [
    "MAX_SETTLE_S",
    "Disturbance",
    "SimulationLike",
    "crumple",
    "drag",
    "model_and_data",
    "settle",
    "step_target",
]

#: What a disturbance steps: a :class:`robots.simulation.Simulation`, or a bare compiled model
#: and its data (a scene without a robot).
SimulationLike = Simulation | tuple[mujoco.MjModel, mujoco.MjData]


def model_and_data(target: SimulationLike) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The compiled model and data a :data:`SimulationLike` steps."""
    if isinstance(target, Simulation):
        return target.model, target.data
    model, data = target
    return model, data


def step_target(target: SimulationLike, n: int) -> None:
    """Advance ``n`` steps; raise :class:`robots.simulation.SimulationError` on divergence."""
    if isinstance(target, Simulation):
        target.step(n)
        return
    step_checked(*target, n)


def settle(
    target: SimulationLike,
    seconds: float,
    *,
    cloth: Cloth | None = None,
    rest_speed: float = 0.01,
) -> float:
    """Let the scene evolve with the current controls until the cloth rests.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
    seconds : float
        Longest simulated time, s, in [0, :data:`MAX_SETTLE_S`] (0: nothing happens).
    cloth : Cloth, optional
        If given, stop early once all its vertices move slower than ``rest_speed``.
    rest_speed : float
        m/s.

    Returns
    -------
    float
        Simulated seconds.

    Raises
    ------
    robots.simulation.SimulationError
        If the simulation diverges.
    robots.checks.ArgumentValueError, robots.checks.ArgumentTypeError
        ``seconds`` or ``rest_speed`` out of range.
    """
    seconds = check_number(seconds, "settle time", minimum=0.0, maximum=MAX_SETTLE_S)
    rest_speed = check_number(rest_speed, "rest_speed", minimum=0.0)
    model, data = model_and_data(target)
    chunk = max(1, int(round(0.05 / model.opt.timestep)))
    total = int(round(seconds / model.opt.timestep))
    done = 0
    while done < total:
        n = min(chunk, total - done)
        step_target(target, n)
        done += n
        if cloth is not None:
            cloth.check_finite()
            if np.max(np.linalg.norm(cloth.velocities(), axis=1)) < rest_speed:
                break
    return done * model.opt.timestep


@dataclass(frozen=True)
class Disturbance:
    """One random drag or drop: which vertex moved, from where to where (world, m)."""

    vertex: int
    start: np.ndarray
    end: np.ndarray


def _move_anchor(target: SimulationLike, cloth: Cloth, vertex: int, waypoints: np.ndarray,
                 speed: float) -> None:  # fmt: skip
    """Pull one vertex through waypoints (world, m) at ``speed`` (m/s) by the drag constraint."""
    model, _ = model_and_data(target)
    dt = model.opt.timestep
    cloth.pin_vertex(vertex, waypoints[0])
    try:
        for start, end in zip(waypoints[:-1], waypoints[1:], strict=True):
            steps = max(1, int(np.ceil(np.linalg.norm(end - start) / (speed * dt))))
            for k in range(1, steps + 1):
                cloth.move_pin(start + (end - start) * k / steps)
                step_target(target, 1)
    finally:
        cloth.unpin()
    cloth.check_finite()


def _sample_end(rng: np.random.Generator, start: np.ndarray, distance: tuple[float, float],
                bounds: tuple[np.ndarray, np.ndarray]) -> np.ndarray:  # fmt: skip
    for _ in range(100):
        angle = rng.uniform(0.0, 2.0 * np.pi)
        length = rng.uniform(*distance)
        end = start[:2] + length * np.array([np.cos(angle), np.sin(angle)])
        if np.all(end >= bounds[0]) and np.all(end <= bounds[1]):
            return end
    raise ArgumentValueError(
        "no displacement of the requested distance keeps the vertex on the table"
    )


def _check_range(name: str, values: tuple[float, float]) -> tuple[float, float]:
    low, high = check_vector(values, name, length=2)
    if low < 0.0 or high < low:
        raise ArgumentValueError(f"{name} must be a range 0 <= low <= high, got {values}")
    return float(low), float(high)


def drag(
    target: SimulationLike,
    cloth: Cloth,
    rng: int | np.random.Generator,
    *,
    distance: tuple[float, float] = (0.05, 0.2),
    lift: float = 0.05,
    speed: float = 0.3,
    margin: float = 0.05,
    settle_s: float = 1.0,
) -> Disturbance:
    """Pick a random vertex, lift it a little, drag it a random distance, let go and settle.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
    cloth : Cloth
    rng : int or numpy.random.Generator
        Seed or generator of the random choices (SPEC 7).
    distance : (float, float)
        Range of the horizontal displacement, m.
    lift : float
        Height the vertex is raised while dragged, m, in [0, :data:`MAX_LIFT_M`].
    speed : float
        Speed of the pulling point, m/s, in [:data:`MIN_SPEED`, :data:`MAX_SPEED`].
    margin : float
        The vertex ends at least this far inside the table edges, m.
    settle_s : float
        Longest settling time after the drag, s, in [0, :data:`MAX_SETTLE_S`].

    Returns
    -------
    Disturbance

    Raises
    ------
    robots.checks.ArgumentValueError, robots.checks.ArgumentTypeError
        A parameter out of range, a bad seed, or no displacement in ``distance`` that keeps
        the vertex on the table.
    """
    distance = _check_range("drag distance", distance)
    lift = check_number(lift, "lift", minimum=0.0, maximum=MAX_LIFT_M)
    speed = check_number(speed, "speed", minimum=MIN_SPEED, maximum=MAX_SPEED)
    margin = check_number(margin, "margin", minimum=0.0)
    settle_s = check_number(settle_s, "settle_s", minimum=0.0, maximum=MAX_SETTLE_S)
    rng = as_generator(rng, name="drag")
    garment = cloth.garment
    bounds = _table_bounds(garment, margin)
    vertex = int(rng.integers(cloth.vertex_count))
    start = cloth.vertices()[vertex]
    end_xy = _sample_end(rng, start, distance, bounds)
    rest_z = garment.table_z + garment.fabric.radius
    waypoints = np.array(
        [
            start,
            [start[0], start[1], rest_z + lift],
            [end_xy[0], end_xy[1], rest_z + lift],
            [end_xy[0], end_xy[1], rest_z],
        ]
    )
    _move_anchor(target, cloth, vertex, waypoints, speed)
    settle(target, settle_s, cloth=cloth)
    return Disturbance(vertex, start, cloth.vertices()[vertex])


def _table_bounds(garment: ClothGarment, margin: float) -> tuple[np.ndarray, np.ndarray]:
    low = np.array([garment.table_x[0], garment.table_y[0]]) + margin
    high = np.array([garment.table_x[1], garment.table_y[1]]) - margin
    if np.any(low >= high):
        raise ArgumentValueError(f"a margin of {margin} m leaves no room on the table")
    return low, high


def crumple(
    target: SimulationLike,
    cloth: Cloth,
    rng: int | np.random.Generator,
    *,
    drops: int = 1,
    height: tuple[float, float] = (0.15, 0.3),
    distance: tuple[float, float] = (0.0, 0.15),
    speed: float = 0.5,
    margin: float = 0.3,
    settle_s: float = 1.5,
) -> list[Disturbance]:
    """Crumple a garment by random drops: lift a random vertex, move it, let the cloth fall.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
    cloth : Cloth
    rng : int or numpy.random.Generator
        Seed or generator of the random choices (SPEC 7).
    drops : int
        Number of lift-and-drop repetitions, in [1, :data:`MAX_DROPS`].
    height : (float, float)
        Range of the lift above the table top, m.
    distance : (float, float)
        Range of the horizontal move while lifted, m.
    speed : float
        Speed of the lifting point, m/s, in [:data:`MIN_SPEED`, :data:`MAX_SPEED`].
    margin : float
        The drop point stays this far inside the table edges, m (about half the garment's
        size keeps it on the table).
    settle_s : float
        Longest settling time after each drop, s, in [0, :data:`MAX_SETTLE_S`].

    Returns
    -------
    list of Disturbance

    Raises
    ------
    robots.checks.ArgumentValueError, robots.checks.ArgumentTypeError
        A parameter out of range, a bad seed, or no move in ``distance`` that keeps the drop
        point on the table.
    """
    drops = check_integer(drops, "drops", minimum=1, maximum=MAX_DROPS)
    height = _check_range("drop height", height)
    if height[1] > MAX_LIFT_M:
        raise ArgumentValueError(f"drop height must be at most {MAX_LIFT_M} m, got {height}")
    distance = _check_range("drop distance", distance)
    speed = check_number(speed, "speed", minimum=MIN_SPEED, maximum=MAX_SPEED)
    margin = check_number(margin, "margin", minimum=0.0)
    settle_s = check_number(settle_s, "settle_s", minimum=0.0, maximum=MAX_SETTLE_S)
    rng = as_generator(rng, name="crumple")
    garment = cloth.garment
    bounds = _table_bounds(garment, margin)
    disturbances = []
    for _ in range(drops):
        vertex = int(rng.integers(cloth.vertex_count))
        start = cloth.vertices()[vertex]
        lift = garment.table_z + rng.uniform(*height)
        center = np.clip(start[:2], bounds[0], bounds[1])
        end_xy = _sample_end(rng, center, distance, bounds)
        waypoints = np.array([start, [center[0], center[1], lift], [end_xy[0], end_xy[1], lift]])
        _move_anchor(target, cloth, vertex, waypoints, speed)
        settle(target, settle_s, cloth=cloth)
        disturbances.append(Disturbance(vertex, start, cloth.vertices()[vertex]))
    return disturbances
