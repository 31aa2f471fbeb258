"""The problem suite's scene objects, made from the one workcell description in ``robots``.

The stored problem sets name their obstacles explicitly (:class:`robots.obstacles.Obstacle`,
JSON-ready); these helpers build the suite's table and basket from
:class:`robots.scene.Table` and :class:`robots.scene.Basket`, so that a problem's scene and a
workcell's are the same kind of object, planned against and simulated alike.
"""

from __future__ import annotations

from dataclasses import replace

from robots.obstacles import DEFAULT_RGBA, Obstacle
from robots.scene import Basket, Table

__all__ = ["SUITE_TABLE", "TABLE_TOP_Z", "Obstacle", "basket", "table"]

#: The suite's table: the workcell's top (x 0.45-1.45 m, y -0.8-0.8 m) as one 5 cm slab
#: without legs; the problems only ever reach down to its top.
SUITE_TABLE = Table(thickness=0.05)
#: Top of the work table, metres (world z).
TABLE_TOP_Z = SUITE_TABLE.top_z


def table() -> Obstacle:
    """The work table in front of Baxter, as obstacle ``"table"`` (default colour)."""
    return replace(SUITE_TABLE.top(name="table", body=None), rgba=DEFAULT_RGBA)


def basket(
    centre_xy: tuple[float, float], *, inner: float = 0.3, height: float = 0.15
) -> list[Obstacle]:
    """An open basket standing on the table: a floor and four walls (1 cm thick).

    The suite's basket set uses ``inner=0.3, height=0.15`` (outer 0.32 m), larger than the
    workcell's default :class:`robots.scene.Basket` (outer 0.30 x 0.30 x 0.12 m); the stored
    problems were generated with it.

    Parameters
    ----------
    centre_xy : tuple of float
        Centre of the basket on the table, metres.
    inner : float
        Inner side length, metres.
    height : float
        Wall height above the table, metres.
    """
    wall = 0.01
    outer = inner + 2 * wall
    box = Basket(center_xy=tuple(centre_xy), size=(outer, outer, height), wall=wall)
    # the stored problems name no colours: the suite's objects keep the default one
    return [replace(part, rgba=DEFAULT_RGBA) for part in box.parts(TABLE_TOP_Z, one_body=False)]
