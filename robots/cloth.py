"""Garments as MuJoCo cloth, in one import: building, the runtime handle, disturbances.

The work is done in four modules, one job each:

- :mod:`robots.cloth_materials`: :class:`Fabric` (a garment's mesh and material) and
  :class:`ClothSolver` (the scene's time step and solver);
- :mod:`robots.cloth_model`: the cloth model and :func:`add_garment`, which adds a garment
  to a scene spec (:class:`ClothGarment`);
- :mod:`robots.cloth_runtime`: :class:`Cloth`, the handle on a compiled garment (vertices,
  grasp, release, masks);
- :mod:`robots.cloth_disturbances`: :func:`settle`, :func:`drag`, :func:`crumple`.

The wait until cloth has stopped moving (a garment's, a pile's) is :mod:`robots.rest`.

Segmentation renders that cloth masks are read from come from
:func:`robots.rendering.render_objects`.
"""

from robots.cloth_disturbances import (
    Disturbance,
    SimulationLike,
    crumple,
    drag,
    settle,
)
from robots.cloth_model import (
    GRASP_BODIES,
    ROBOTLESS_CONAFFINITY,
    ROBOTLESS_CONTYPE,
    TABLE_TOP_GEOM,
    ClothGarment,
    ClothSolver,
    Fabric,
    add_garment,
)
from robots.cloth_runtime import Cloth
from robots.rendering import render_objects

__all__ = [
    "GRASP_BODIES",
    "ROBOTLESS_CONAFFINITY",
    "ROBOTLESS_CONTYPE",
    "TABLE_TOP_GEOM",
    "Cloth",
    "ClothGarment",
    "ClothSolver",
    "Disturbance",
    "Fabric",
    "SimulationLike",
    "add_garment",
    "crumple",
    "drag",
    "render_objects",
    "settle",
]
