"""A fold without the robot: how far a folded flap comes back after it is let go.

Run: ``PYTHONPATH=. python benchmarks/flap_release.py [--suite] [PROBE_JSON ...]``, e.g.
``... '{}' '{"damping": 0.02}' '{"bending_scale": 0.01}' '{"band": [0.03, 0.02]}'``.

A rectangle of the fold workcell's cloth (28 x 16 cm, 4 cm mesh, 4 ms Newton steps, no robot
contact) lies on the table; the vertex at the middle of its far edge is pinned (the world
anchored ``connect`` of :meth:`robots.cloth_runtime.Cloth.pin_vertex`) and carried at 0.2 m/s
along a half circle about the rectangle's middle line onto the near edge, 1.2 cm above the
table (the fold's release height), held there 0.2 s and let go. One JSON line per probe: where
the vertex was let go (``at_release_cm``, along the fold, 0 = the near edge), how far it moved
within 0.2 s and 3 s of the release (cm), where it ended (``end_cm``: positive = back towards
the crease) and the fastest vertex at the end (m/s). ``--suite``: each probe on six flaps
(22, 26 and 30 cm long; the mesh's lattice rows across the fold or along it), one line with
the mean and largest come-back, how many came back more than 3 cm and the mean crease height
at the end: one flap is one chaotic sample.

PROBE_JSON keys: ``damping`` (flex Rayleigh damping, s), ``bending_scale`` (bending rigidity
times K, stretch unchanged: thickness x sqrt(K), Young's modulus / sqrt(K)), ``edge_length``
(m), ``firm`` (the cloth's contacts at ``solimp`` (0.998, 0.999), flex priority 1),
``friction`` (:attr:`robots.cloth.Fabric.friction`), ``table_friction`` (the table top's
friction, given priority over the cloth's: the cloth then meets the table at it and itself at
``friction``), ``radius`` (the cloth's collision radius, m), ``margin`` (flex contact margin,
m), ``selfcollide`` (MuJoCo's flex self-collision mode: none, narrow, bvh, sap, auto),
``solref`` (the flex contacts'), ``arc_scale`` (the half circle's radius over the vertex's
distance from the middle line: below 1 the carry does not stretch the flap over its crease),
``length`` (m), ``rows_along`` (the lattice rows along the fold line), ``band`` ([half width,
edge length], m: a strip along the fold line meshed finer, :class:`robots.cloth_mesh.FineBand`).
``stretch_pct``: the edges' strain at the release (largest, mean along x); ``crease_cm``: the
cloth's highest point above the table at the release and at the end.
"""

from __future__ import annotations

import json
import sys
import time

import mujoco
import numpy as np

from graphcloth.pipeline.scene import FOLD_SOLVER
from robots.cloth import Cloth, Fabric, add_garment
from robots.cloth_mesh import FineBand
from robots.scene import workcell_spec

LENGTH, WIDTH, CENTRE_X = 0.28, 0.16, 0.68
RELEASE_HEIGHT, SPEED, FOLLOW_S = 0.012, 0.2, 3.0
SELF_COLLIDE = {"none": 0, "narrow": 1, "bvh": 2, "sap": 3, "auto": 4}
#: The suite's flaps: length (m) and whether the lattice rows run along the fold line.
SUITE = tuple({"length": n, "rows_along": a} for n in (0.22, 0.26, 0.30) for a in (False, True))


def flap(
    damping: float = 0.002, bending_scale: float = 1.0, edge_length: float = 0.04, firm=False,
    friction: float = Fabric().friction, arc_scale: float = 1.0, table_friction=None,
    radius: float = Fabric().radius, margin=None, selfcollide=None, solref=None,
    length: float = LENGTH, rows_along: bool = False, band=None,
) -> dict:  # fmt: skip
    """Fold the rectangle once and follow the let-go vertex (see the module's docstring)."""
    spec = workcell_spec()
    half = np.array([length / 2, WIDTH / 2])
    # rows along the fold: the outline turned a quarter (its x is the world's y)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * (half[::-1] if rows_along else half)
    root, base = bending_scale**0.5, Fabric()
    fabric = Fabric(
        edge_length=edge_length,
        damping=damping,
        thickness=base.thickness * root,
        young=base.young / root,
        friction=friction,
        radius=radius,
    )
    # the fold line, x = 0 of the world, in the outline's frame
    line = ((-1.0, 0.0), (1.0, 0.0)) if rows_along else ((0.0, -1.0), (0.0, 1.0))
    bands = [] if band is None else [FineBand(*line, half_width=band[0], edge_length=band[1])]
    garment = add_garment(
        spec, corners, position=(CENTRE_X, 0.0), yaw=-np.pi / 2 if rows_along else 0.0,
        fabric=fabric, robot_contact=False, solver=FOLD_SOLVER, fine_bands=bands,
    )  # fmt: skip
    cloth_flex = spec.flex(garment.name)
    if margin is not None:
        cloth_flex.margin = margin
    if selfcollide is not None:
        cloth_flex.selfcollide = SELF_COLLIDE[selfcollide]
    if solref is not None:
        cloth_flex.solref = solref
    if table_friction is not None:
        top = spec.geom("table_top")
        top.friction = [table_friction, *top.friction[1:]]
        top.priority = 1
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
    far = np.flatnonzero(rest[:, 0] > rest[:, 0].max() - 1e-6)
    vertex = far[np.argmin(np.abs(rest[far, 1]))]
    start = rest[vertex].copy()
    cloth.pin_vertex(vertex, start)
    # the arc's radius: arc_scale x the vertex's distance from the middle line
    reach = start[0] - CENTRE_X
    radius_arc = arc_scale * reach
    steps = int(np.pi * radius_arc / SPEED / dt)
    for k in range(1, steps + 1):
        angle = np.pi * k / steps
        height = RELEASE_HEIGHT + (radius_arc - RELEASE_HEIGHT) * np.sin(angle)
        x = CENTRE_X + (reach - radius_arc) + radius_arc * np.cos(angle)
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
    near_edge = rest[:, 0].min()
    return {
        "at_release_cm": round(100 * (released[0] - near_edge), 2),
        "stretch_pct": stretch,
        "crease_cm": [round(100 * crease_at_release, 2), round(100 * crease_at_end, 2)],
        "move_0_2s_cm": round(100 * float(np.linalg.norm(early[:2] - released[:2])), 2),
        "move_cm": round(100 * float(np.linalg.norm(end[:2] - released[:2])), 2),
        "end_cm": round(100 * (end[0] - near_edge), 2),
        "fastest_end_m_s": round(float(np.abs(cloth.velocities()).max()), 4),
        "vertices": garment.vertex_count,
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


def suite(probe: dict) -> dict:
    """The probe on each of :data:`SUITE`'s flaps: the come-back's mean and largest (cm), how
    many came back more than 3 cm, the mean crease height at the end (cm)."""
    rows = [flap(**{**shape, **probe}) for shape in SUITE]
    moves = [row["move_cm"] for row in rows]
    return {
        "move_mean_cm": round(float(np.mean(moves)), 2),
        "move_max_cm": max(moves),
        "over_3cm": sum(move > 3.0 for move in moves),
        "crease_end_mean_cm": round(float(np.mean([row["crease_cm"][1] for row in rows])), 2),
        "moves_cm": moves,
    }


def main(argv: list[str]) -> None:
    run = suite if "--suite" in argv else lambda probe: flap(**probe)
    for text in [a for a in argv if a != "--suite"] or ["{}"]:
        probe = json.loads(text)
        began = time.process_time()
        row = run(probe)
        print(json.dumps({"probe": probe, **row, "cpu_s": round(time.process_time() - began, 1)}))


if __name__ == "__main__":
    main(sys.argv[1:])
