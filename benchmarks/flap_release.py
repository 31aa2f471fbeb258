"""A fold without the robot: how far a folded flap comes back after it is let go.

Run: ``PYTHONPATH=. python benchmarks/flap_release.py [PROBE_JSON ...]``, e.g.
``... '{}' '{"damping": 0.02}' '{"bending_scale": 0.01}' '{"firm": true}'``.

A 28 x 16 cm rectangle of the fold workcell's cloth (4 cm mesh, 4 ms Newton steps, no robot
contact) lies on the table; the vertex at the middle of its far edge is pinned (the world
anchored ``connect`` of :meth:`robots.cloth_runtime.Cloth.pin_vertex`) and carried at 0.2 m/s
along a half circle about the rectangle's middle line onto the near edge, 1.2 cm above the
table (the fold's release height), held there 0.2 s and let go. One JSON line per probe: where
the vertex was let go (``at_release_cm``, along the fold, 0 = the near edge), how far it moved
within 0.2 s and 3 s of the release (cm), where it ended (``end_cm``: positive = back towards
the crease) and the fastest vertex at the end (m/s).

PROBE_JSON keys: ``damping`` (flex Rayleigh damping, s), ``bending_scale`` (bending rigidity
times K, stretch unchanged: thickness x sqrt(K), Young's modulus / sqrt(K)), ``edge_length``
(m), ``firm`` (the cloth's contacts at ``solimp`` (0.998, 0.999), flex priority 1),
``friction`` (:attr:`robots.cloth.Fabric.friction`), ``arc_scale`` (the half circle's radius
over the vertex's distance from the middle line: below 1 the carry does not stretch the flap
over its crease). ``stretch_pct``: the edges' strain at the release (largest, mean along x);
``crease_cm``: the cloth's highest point above the table at the release and at the end.
"""

from __future__ import annotations

import json
import sys
import time

import mujoco
import numpy as np

from graphcloth.pipeline.scene import FOLD_SOLVER
from robots.cloth import Cloth, Fabric, add_garment
from robots.scene import workcell_spec

LENGTH, WIDTH, CENTRE_X = 0.28, 0.16, 0.68
RELEASE_HEIGHT, SPEED, FOLLOW_S = 0.012, 0.2, 3.0


def flap(
    damping: float = 0.002, bending_scale: float = 1.0, edge_length: float = 0.04, firm=False,
    friction: float = Fabric().friction, arc_scale: float = 1.0,
) -> dict:  # fmt: skip
    """Fold the rectangle once and follow the let-go vertex (see the module's docstring)."""
    spec = workcell_spec()
    half = np.array([LENGTH / 2, WIDTH / 2])
    outline = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
    root, base = bending_scale**0.5, Fabric()
    fabric = Fabric(
        edge_length=edge_length,
        damping=damping,
        thickness=base.thickness * root,
        young=base.young / root,
        friction=friction,
    )
    garment = add_garment(
        spec, outline, position=(CENTRE_X, 0.0), fabric=fabric, robot_contact=False,
        solver=FOLD_SOLVER,
    )  # fmt: skip
    model = spec.compile()
    data = mujoco.MjData(model)
    if firm:
        model.flex_solimp[:] = (0.998, 0.999, 0.001, 0.5, 2.0)
        model.flex_priority[:] = 1
    cloth = Cloth(model, data, garment)
    dt = model.opt.timestep
    mujoco.mj_step(model, data, int(1.0 / dt))  # settle the 5 mm spawn drop
    rest = cloth.vertices()
    low = rest[:, 2].min()
    far = np.flatnonzero(rest[:, 0] > CENTRE_X + half[0] - 1e-6)
    vertex = far[np.argmin(np.abs(rest[far, 1]))]
    start = rest[vertex].copy()
    cloth.pin_vertex(vertex, start)
    # the arc's radius: arc_scale x the vertex's distance from the middle line
    radius = arc_scale * half[0]
    steps = int(np.pi * radius / SPEED / dt)
    for k in range(1, steps + 1):
        angle = np.pi * k / steps
        height = RELEASE_HEIGHT + (radius - RELEASE_HEIGHT) * np.sin(angle)
        x = CENTRE_X + (half[0] - radius) + radius * np.cos(angle)
        cloth.move_pin(np.array([x, start[1], low + height]))
        mujoco.mj_step(model, data)
    mujoco.mj_step(model, data, int(0.2 / dt))
    released = cloth.vertices()[vertex].copy()
    stretch = _stretch(model, garment, cloth.vertices(), rest)
    crease_at_release = float(cloth.vertices()[:, 2].max() - low)
    cloth.unpin()
    mujoco.mj_step(model, data, int(0.2 / dt))
    early = cloth.vertices()[vertex].copy()
    mujoco.mj_step(model, data, int((FOLLOW_S - 0.2) / dt))
    end = cloth.vertices()[vertex]
    crease_at_end = float(cloth.vertices()[:, 2].max() - low)
    near_edge = CENTRE_X - half[0]
    return {
        "at_release_cm": round(100 * (released[0] - near_edge), 2),
        "stretch_pct": stretch,
        "crease_cm": [round(100 * crease_at_release, 2), round(100 * crease_at_end, 2)],
        "move_0_2s_cm": round(100 * float(np.linalg.norm(early[:2] - released[:2])), 2),
        "move_cm": round(100 * float(np.linalg.norm(end[:2] - released[:2])), 2),
        "end_cm": round(100 * (end[0] - near_edge), 2),
        "fastest_end_m_s": round(float(np.abs(cloth.velocities()).max()), 4),
    }


def _stretch(model, garment, now: np.ndarray, rest: np.ndarray) -> dict:
    """The flex edges' strain at the release against the flat rest, percent: the largest,
    and the mean over the edges along the fold (x)."""
    flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, garment.name)
    first, count = model.flex_edgeadr[flex], model.flex_edgenum[flex]
    edges = model.flex_edge[first : first + count]
    base = model.flex_vertadr[flex]
    a, b = edges[:, 0] - base, edges[:, 1] - base
    length = np.linalg.norm(now[a] - now[b], axis=1)
    flat = np.linalg.norm(rest[a] - rest[b], axis=1)
    strain = length / flat - 1.0
    along = np.abs(rest[a, 0] - rest[b, 0]) > 0.5 * flat
    return {
        "max": round(100 * float(strain.max()), 2),
        "mean_along": round(100 * float(strain[along].mean()), 2),
    }


def main(argv: list[str]) -> None:
    for text in argv or ["{}"]:
        probe = json.loads(text)
        began = time.process_time()
        row = flap(**probe)
        print(json.dumps({"probe": probe, **row, "cpu_s": round(time.process_time() - began, 1)}))


if __name__ == "__main__":
    main(sys.argv[1:])
