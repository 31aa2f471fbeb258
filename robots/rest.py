"""One rest test for simulated cloth: wait until a source of vertices has stopped moving.

A garment (:meth:`robots.cloth_runtime.Cloth.vertices`), a pile or a cart of garments
(:meth:`robots.pile.Pile.all_vertices`) all serve: the wait needs only a callable returning
the (V, 3) world positions to watch. The fold workcell waits with it after each release
(:meth:`graphcloth.pipeline.scene.GarmentScene.settle`), bin picking before every picture of
the cart (:meth:`graphcloth.pipeline.bin_scene.BinScene.come_to_rest`), storage before every
picture of the pile (:meth:`graphcloth.pipeline.store_scene.StoreScene.come_to_rest`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from robots.checks import ArgumentValueError, check_number
from robots.cloth_disturbances import MAX_SETTLE_S, SimulationLike, model_and_data, step_target
from robots.simulation import SimulationError

__all__ = ["REST_TESTS", "Rest", "VertexSource", "come_to_rest"]

#: What can end a wait (:attr:`Rest.test`).
REST_TESTS = ("speed", "window", "cap")
#: How often the wait looks at the cloth, simulated s.
_LOOK_S = 0.05

#: What a wait watches: world positions of the vertices, m, shape (V, 3), read afresh per call.
VertexSource = Callable[[], np.ndarray]


@dataclass(frozen=True)
class Rest:
    """How a :func:`come_to_rest` wait ended.

    Attributes
    ----------
    seconds : float
        Simulated seconds waited.
    speed : float
        The fastest vertex's mean speed over the last whole window, m/s (its move over the
        window / the window); NaN if no whole window ran.
    test : str
        What ended the wait (:data:`REST_TESTS`): ``"speed"`` (every vertex slower than the
        instant speed), ``"window"`` (every vertex moved less than the rest speed over the
        window) or ``"cap"`` (the cap; the cloth was still moving, or not measured).
    """

    seconds: float
    speed: float
    test: str

    @property
    def at_rest(self) -> bool:
        """Whether the cloth came to rest before the cap."""
        return self.test != "cap"

    def note(self) -> str:
        """The wait in words, e.g. for a step's or a pick's record."""
        state = f"at rest ({self.test} test)" if self.at_rest else "still moving at the cap"
        return f"{state} after {self.seconds:.2f} s, fastest vertex {1000 * self.speed:.1f} mm/s"

    def to_json(self) -> dict[str, Any]:
        """``{"seconds", "speed", "test", "at_rest"}`` (speed NaN where not measured)."""
        return {
            "seconds": self.seconds,
            "speed": self.speed,
            "test": self.test,
            "at_rest": self.at_rest,
        }


def _finite(positions: np.ndarray) -> np.ndarray:
    if not np.all(np.isfinite(positions)):
        bad = int(np.sum(~np.all(np.isfinite(positions), axis=-1)))
        raise SimulationError(f"{bad} cloth vertices became non-finite while waiting for rest")
    return positions


def come_to_rest(
    target: SimulationLike,
    vertices: VertexSource,
    cap_s: float,
    *,
    window_s: float = 0.25,
    rest_speed: float = 0.004,
    instant_speed: float | None = None,
    velocities: VertexSource | None = None,
) -> Rest:
    """Let the scene evolve with the current controls until the watched cloth has stopped.

    Every 0.05 s the wait compares each vertex with where it was ``window_s`` before (a
    sliding window); it ends once every vertex moved less than ``rest_speed * window_s`` over
    that window, once every vertex is slower than ``instant_speed`` at that instant (if
    given), or at ``cap_s``.

    Why a window: a vertex in contact with the table or another layer can jitter on the spot
    faster than an instant test allows long after the cloth stopped (fold steps waited their
    whole cap for one); what the next view, the fingers and the placement error see is where
    the cloth has gone, its move over a window.

    Parameters
    ----------
    target : Simulation or (MjModel, MjData)
        Stepped at its own time step, with its current controls and applied forces.
    vertices : callable
        Returns the watched vertices' world positions, m, shape (V, 3).
    cap_s : float
        Longest wait, simulated s, in [0, :data:`robots.cloth_disturbances.MAX_SETTLE_S`]
        (0: nothing happens).
    window_s : float
        Window of the move test, s, in [0.05, 5] (rounded to a multiple of 0.05 s).
    rest_speed : float
        Mean speed over a window below which a vertex rests, m/s (> 0).
    instant_speed : float, optional
        Also rest once every vertex is slower than this at an instant, m/s (>= 0); needs
        ``velocities``.
    velocities : callable, optional
        Returns the watched vertices' velocities, m/s, shape (V, 3).

    Returns
    -------
    Rest
        Also when the cap ends the wait (``test`` ``"cap"``).

    Raises
    ------
    robots.simulation.SimulationError
        If the simulation diverges or a vertex becomes non-finite.
    robots.checks.ArgumentValueError, robots.checks.ArgumentTypeError
        A parameter out of range, or ``instant_speed`` without ``velocities``.
    """
    cap_s = check_number(cap_s, "rest cap", minimum=0.0, maximum=MAX_SETTLE_S)
    window_s = check_number(window_s, "rest window", minimum=_LOOK_S, maximum=5.0)
    rest_speed = check_number(rest_speed, "rest speed", minimum=0.0, low_open=True)
    if instant_speed is not None:
        instant_speed = check_number(instant_speed, "instant rest speed", minimum=0.0)
        if velocities is None:
            raise ArgumentValueError(
                f"an instant rest speed ({instant_speed} m/s) needs the vertices' velocities"
            )
    model, _ = model_and_data(target)
    dt = model.opt.timestep
    chunk = max(1, int(round(_LOOK_S / dt)))
    chunks = max(1, int(round(window_s / (chunk * dt))))
    total = int(round(cap_s / dt))
    # (step, positions) at the last chunks + 1 looks: the oldest is one window back
    seen: deque[tuple[int, np.ndarray]] = deque([(0, _finite(vertices()))], maxlen=chunks + 1)
    done, speed = 0, float("nan")
    while done < total:
        n = min(chunk, total - done)
        step_target(target, n)
        done += n
        seen.append((done, _finite(vertices())))
        if len(seen) == chunks + 1:
            (first, before), (_, after) = seen[0], seen[-1]
            speed = float(np.linalg.norm(after - before, axis=1).max()) / ((done - first) * dt)
            if speed < rest_speed:
                return Rest(done * dt, speed, "window")
        if instant_speed is not None:
            if np.max(np.linalg.norm(velocities(), axis=1)) < instant_speed:
                return Rest(done * dt, speed, "speed")
    return Rest(done * dt, speed, "cap")
