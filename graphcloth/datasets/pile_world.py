"""The MuJoCo world a pile falls in: the workcell, the items dropped over its table, Baxter's
arms parked out of the camera's view; built from a
:class:`~graphcloth.datasets.pile_scenes.PileConfig` and a seed, then settled."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from robots.checks import ArgumentValueError

if TYPE_CHECKING:
    from graphcloth.datasets.pile_scenes import PileConfig


def _pile_world(config: PileConfig, workcell=None):
    from graphcloth.pipeline.workcell import pipeline_spec
    from robots.scene import OverheadCamera, Workcell

    if workcell is None:
        width, height = config.image_size
        camera = OverheadCamera(
            center_xy=config.camera_center,
            height_above_table=config.camera_height,
            width=width,
            height=height,
        )
        workcell = Workcell(camera=camera)
    return workcell, pipeline_spec(workcell)


def _table_bounds(workcell, *, margin: float) -> tuple[tuple[float, float], tuple[float, float]]:
    table = workcell.table
    low = (table.x_range[0] + margin, table.y_range[0] + margin)
    high = (table.x_range[1] - margin, table.y_range[1] - margin)
    return low, high


def _parked(simulation) -> None:
    from robots.baxter import ARMS, PARKED_POSE, arm_joint_names

    names = [name for arm in ARMS for name in arm_joint_names(arm)]
    q = np.concatenate([PARKED_POSE[arm] for arm in ARMS])
    positions = simulation.joint_positions()
    for name, value in zip(names, q, strict=True):
        positions[simulation.joint_names.index(name)] = value
    simulation.set_joint_positions(positions)


@dataclass(eq=False)
class PileWorld:
    """A pile scene built and compiled, its items in their start state, not yet settled.

    Attributes
    ----------
    workcell : robots.scene.Workcell
    simulation : robots.simulation.Simulation
        Baxter's arms parked out of the camera's view.
    pile : robots.pile.Pile
    items : list of robots.pile.PileItem
    """

    workcell: object
    simulation: object
    pile: object
    items: list


def build_pile_world(config: PileConfig, seed: int, index: int, *, workcell=None) -> PileWorld:
    """Draw scene ``index`` of the dataset seeded ``seed``, and build it ready to fall.

    Parameters
    ----------
    config : PileConfig
    seed, index : int
        Non-negative; the scene depends on nothing else.
    workcell : robots.scene.Workcell, optional
        The workcell the pile falls in (its table bounds the drops); default the standard
        workcell with ``config``'s overhead camera (the storage task passes its own, with a
        basket per arm).

    Returns
    -------
    PileWorld
    """
    import mujoco

    from robots.pile import Pile, add_pile, sample_pile_layout
    from robots.simulation import Simulation

    if seed < 0 or index < 0:
        raise ArgumentValueError(f"seed and index must be >= 0, got {seed}, {index}")
    workcell, spec = _pile_world(config, workcell)
    rng = np.random.default_rng([seed, index])
    from graphcloth.datasets.pile_scenes import sample_pile_items

    items = sample_pile_items(
        config.items,
        rng,
        scale=config.scale,
        edge_length=config.edge_length,
        close_colour_share=config.close_colour_share,
    )
    if config.fit_narrow_items:
        items = [item.meshable() for item in items]
    drops = sample_pile_layout(
        items,
        rng,
        center=config.center,
        spread=config.spread,
        max_folds=config.max_folds,
        max_tilt=np.radians(config.max_tilt_deg),
        bounds=_table_bounds(workcell, margin=0.02),
        avoid=workcell.footprints_on_table(margin=0.02),
    )
    pile_spec = add_pile(spec, items, drops, look_seed=int(rng.integers(2**31)))
    model = spec.compile()
    joint_names = [
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        for j in range(model.njnt)
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
    ]
    simulation = Simulation(model, joint_names)
    _parked(simulation)
    pile = Pile(model, simulation.data, pile_spec)
    pile.start()
    return PileWorld(workcell=workcell, simulation=simulation, pile=pile, items=items)


def settle_pile_world(world: PileWorld, config: PileConfig) -> float:
    """Let the pile fall and come to rest as ``config`` says; returns the simulated seconds."""
    return world.pile.settle(
        world.simulation,
        config.settle_s,
        timestep=config.timestep,
        iterations=config.solver_iterations,
        air_drag=config.air_drag,
    )
