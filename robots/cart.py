"""The bin-picking workcell: a laundry cart full of garments beside Baxter, a drop-off zone.

A real sorting line's cart is a deep open box on a wheeled frame, at about the height of a
table. :class:`StandingCart` is that box (:class:`robots.scene.Cart`'s floor and four walls,
named ``cart_*``) on a solid stand from the floor up (``cart_stand``, the frame and wheels as
one box), so that its floor lies within Baxter's reach. :func:`cart_workcell` puts it at the
front right of Baxter (within the right arm's top-down reach down to its floor), moves the
table aside to the left of it (the sorting line) and marks a drop-off zone on the table top
(:class:`DropOff`, a thin mat) where picked items are released; the overhead RGB-D camera
looks straight down into the cart.

:func:`fill_cart` drops garments into the cart with the pile machinery of :mod:`robots.pile`
(each item folded, tilted, stacked above the ones below, then let fall and settle); the
cart's floor is the surface they are laid out on and their flat outlines lie within its
walls, less a margin, so that every item falls inside. :func:`items_inside` tells which
items are (still) in the cart.

The defaults were checked with the right arm's planner (``MotionPlanner.solve_ik``, top-down,
collision-free with the cart): the grasp frame reaches 2.4 cm above the floor (-0.37 m) at
the centre (0.6, -0.4) and 10 cm in from the walls at (0.5 | 0.7, -0.3 | -0.5). The floor and
walls are 2.5 cm thick: through a 12 mm floor a falling cloth vertex now and then tunnelled
(2 of 3 seeded carts of 5 items), never through 25 mm.

:func:`settle_cart` lets the fill fall. Its air drag holds the falling cloth to 0.41 m/s: at
the pile dataset's 1.2 m/s a garment landing on another pushed through the soft contact and
the two meshes ended up crossing (:mod:`robots.cloth_crossings`; in 10 of tuning carts 0-16
of 3 items and 9 of carts 0-9 of 5), interleaved, so that a grasp of either lifted both out
of the cart.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from robots.checks import ArgumentValueError, check_integer, check_number
from robots.obstacles import Obstacle
from robots.pile import ItemDrop, Pile, PileItem, PileSpec, add_pile, sample_pile_layout
from robots.scene import FLOOR_Z, Cart, OverheadCamera, Table, Workcell
from robots.simulation import Simulation

__all__ = [
    "CART_FALL_AIR_DRAG",
    "CART_FLOOR_GEOM",
    "CartFill",
    "DROP_OFF_RGBA",
    "DropOff",
    "StandingCart",
    "cart_arena_bytes",
    "cart_drop_bounds",
    "cart_interior",
    "cart_workcell",
    "fill_cart",
    "items_inside",
    "settle_cart",
]

#: The cart floor's geom: the surface items are laid out on (``add_pile(surface_geom=...)``).
CART_FLOOR_GEOM = "cart_floor"
DROP_OFF_RGBA = (0.85, 0.85, 0.75, 1.0)
#: Air drag of the cart's fall, 1/s: terminal speed g / 24 = 0.41 m/s (:func:`settle_cart`).
CART_FALL_AIR_DRAG = 24.0
#: MuJoCo arena of a filled cart: a base and a share per pair of garments, bytes
#: (:func:`cart_arena_bytes`).
_ARENA_BASE = 32 * 2**20
_ARENA_PER_PAIR = int(0.3 * 2**20)


@dataclass(frozen=True)
class StandingCart(Cart):
    """A laundry cart: :class:`robots.scene.Cart`'s open box on a stand of ``stand_height``.

    Attributes
    ----------
    center_xy, size, wall
        As :class:`robots.scene.Cart` (outer length, width, height of the box, m).
    stand_height : float
        Height of the box's underside above the floor it stands on, m (>= 0).
    """

    center_xy: tuple[float, float] = (0.6, -0.4)
    size: tuple[float, float, float] = (0.44, 0.4, 0.25)
    wall: float = 0.025
    stand_height: float = 0.529

    def __post_init__(self) -> None:
        check_number(self.stand_height, "stand_height", minimum=0.0)

    @property
    def box(self) -> Cart:
        """The open box alone (its parts are named ``cart_*``)."""
        return Cart(center_xy=self.center_xy, size=self.size, wall=self.wall)

    def parts(self, base_z: float, *, one_body: bool = True) -> list[Obstacle]:
        """The box's floor and walls on the stand, and the stand (``cart_stand``), on a
        surface at ``base_z`` (the floor), m."""
        parts = self.box.parts(base_z + self.stand_height, one_body=one_body)
        if self.stand_height <= 0.0:
            return parts
        # the frame under the box, a little inside its footprint
        sx, sy, _ = self.size
        stand = Obstacle(
            "cart_stand",
            "box",
            (sx - 2 * self.wall, sy - 2 * self.wall, self.stand_height),
            (*self.center_xy, base_z + self.stand_height / 2),
            body="cart" if one_body else None,
            rgba=(0.35, 0.35, 0.38, 1.0),
        )
        return [*parts, stand]

    @property
    def floor_z(self) -> float:
        """Height of the top of the box's floor (where items lie), m (standing on the floor)."""
        return FLOOR_Z + self.stand_height + self.wall

    @property
    def rim_z(self) -> float:
        """Height of the top of the walls, m."""
        return FLOOR_Z + self.stand_height + self.size[2]


@dataclass(frozen=True)
class DropOff:
    """Where picked items are released: a thin mat on the table top.

    Attributes
    ----------
    center_xy : tuple of float
        World (x, y) of its centre, m.
    size : tuple of float
        Length (x) and width (y), m.
    thickness : float
        m (> 0).
    """

    center_xy: tuple[float, float] = (0.62, 0.02)
    size: tuple[float, float] = (0.34, 0.3)
    thickness: float = 0.004

    def obstacle(self, table_top_z: float) -> Obstacle:
        """The mat, named ``drop_off``, lying on a table top at ``table_top_z``."""
        return Obstacle(
            "drop_off",
            "box",
            (*self.size, self.thickness),
            (*self.center_xy, table_top_z + self.thickness / 2),
            rgba=DROP_OFF_RGBA,
        )

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which world points (N, 3) lie over the mat's footprint, (N,) bool."""
        xy = np.asarray(points, dtype=float)[..., :2]
        half = np.asarray(self.size) / 2
        return np.all(np.abs(xy - np.asarray(self.center_xy)) <= half, axis=-1)


def cart_workcell(
    cart: StandingCart | None = None,
    *,
    drop_off: DropOff | None = None,
    image_size: tuple[int, int] = (320, 240),
    camera_height: float = 0.62,
    fovy_deg: float = 42.0,
) -> Workcell:
    """The bin-picking workcell: the cart at Baxter's front right, the table to its left.

    Parameters
    ----------
    cart : StandingCart, optional
        Default ``StandingCart()``.
    drop_off : DropOff, optional
        Default ``DropOff()``: on the table, beside the cart.
    image_size : (int, int)
        Overhead image (width, height), pixels.
    camera_height : float
        Camera height above the table top, m; it looks straight down at the cart's centre.
    fovy_deg : float
        Vertical field of view, degrees (narrower than the Kinect's, to frame the cart).

    Returns
    -------
    Workcell
        No basket; ``obstacles`` holds the drop-off mat.
    """
    cart = StandingCart() if cart is None else cart
    drop_off = DropOff() if drop_off is None else drop_off
    half_y = cart.size[1] / 2
    # the table starts 2 cm to the left of the cart (Workcell refuses an overlap)
    table = Table(x_range=(0.4, 1.2), y_range=(cart.center_xy[1] + half_y + 0.02, 0.8))
    width, height = image_size
    camera = OverheadCamera(
        center_xy=cart.center_xy,
        height_above_table=camera_height,
        width=width,
        height=height,
        fovy_deg=fovy_deg,
    )
    return Workcell(
        table=table,
        basket=None,
        cart=cart,
        camera=camera,
        obstacles=(drop_off.obstacle(table.top_z),),
    )


def cart_interior(cart: StandingCart) -> tuple[np.ndarray, np.ndarray]:
    """The box inside the cart's walls, from its floor to its rim: (low, high) corners (3,), m."""
    half = np.asarray(cart.size[:2]) / 2 - cart.wall
    center = np.asarray(cart.center_xy, dtype=float)
    return (
        np.array([*(center - half), cart.floor_z]),
        np.array([*(center + half), cart.rim_z]),
    )


def cart_drop_bounds(
    cart: StandingCart, *, margin: float = 0.015
) -> tuple[tuple[float, float], tuple[float, float]]:
    """World (x, y) low and high corners that the items' flat outlines are drawn within:
    the inside of the walls less ``margin`` (m, >= 0)."""
    check_number(margin, "margin", minimum=0.0)
    low, high = cart_interior(cart)
    if np.any(high[:2] - low[:2] <= 2 * margin):
        raise ArgumentValueError(f"a margin of {margin} m leaves no room inside the cart")
    return (
        (float(low[0] + margin), float(low[1] + margin)),
        (float(high[0] - margin), float(high[1] - margin)),
    )


@dataclass(frozen=True)
class CartFill:
    """How :func:`fill_cart` draws the drops (see :func:`robots.pile.sample_pile_layout`).

    Attributes
    ----------
    spread : float
        Standard deviation of the items' centres about the cart's centre, m.
    max_folds : int
    max_tilt_deg : float
    margin : float
        Flat outlines keep this far inside the walls, m.
    gap : float
        Vertical clearance between stacked items at the start, m.
    """

    spread: float = 0.04
    max_folds: int = 2
    max_tilt_deg: float = 25.0
    margin: float = 0.015
    gap: float = 0.01


def cart_arena_bytes(items: int) -> int:
    """The MuJoCo arena (``MjSpec.memory``) a cart of ``items`` garments is given, bytes.

    The stacked garments' contacts grow with the square of their count, MuJoCo's own estimate
    of the arena with the model's size: at the first step of tuning cart 2000 (no fall yet) the
    arena in use was 8.0, 19.7, 36.7 and 57.3 MiB for 8, 12, 16 and 20 garments (about
    0.145 MiB x items^2), and a cart of 24 stopped there (32 580 contacts, MuJoCo's 76 MiB
    arena overflowed). 32 MiB and 0.3 MiB x items^2: twice the measured growth, for the contacts
    the fall adds (the arena's size changes no result, only what fits).

    Parameters
    ----------
    items : int
        Garments in the cart (>= 1).

    Returns
    -------
    int
        Bytes.
    """
    check_integer(items, "items", minimum=1)
    return _ARENA_BASE + _ARENA_PER_PAIR * items * items


def fill_cart(
    spec: mujoco.MjSpec,
    cart: StandingCart,
    items: Sequence[PileItem],
    rng: int | np.random.Generator,
    *,
    fill: CartFill | None = None,
    look_seed: int = 0,
) -> tuple[PileSpec, list[ItemDrop]]:
    """Add garments to a spec with a cart (:func:`cart_workcell`), dropped into the cart.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Built from a workcell with ``cart`` (before ``compile``).
    cart : StandingCart
        The spec's cart.
    items : sequence of PileItem
        Each flat outline must fit inside the walls (at some yaw).
    rng : int or numpy.random.Generator
        Draws the drops (position, yaw, folds, tilt).
    fill : CartFill, optional
    look_seed : int
        Seeds the fabrics' speckles.

    Returns
    -------
    PileSpec, list of ItemDrop
        Then compile, build a :class:`robots.pile.Pile`, ``start()`` and ``settle(...)``. The
        spec's arena is raised to :func:`cart_arena_bytes` where it was smaller (a spec left
        to MuJoCo's estimate is given it).

    Raises
    ------
    ArgumentValueError
        An item that fits inside the cart in none of 100 draws, or the spec has no cart.
    """
    fill = CartFill() if fill is None else fill
    if spec.geom(CART_FLOOR_GEOM) is None:
        raise ArgumentValueError("the spec has no cart (build it from cart_workcell())")
    drops = sample_pile_layout(
        items,
        rng,
        center=cart.center_xy,
        spread=fill.spread,
        max_folds=fill.max_folds,
        max_tilt=np.radians(fill.max_tilt_deg),
        bounds=cart_drop_bounds(cart, margin=fill.margin),
    )
    pile = add_pile(
        spec, items, drops, gap=fill.gap, look_seed=look_seed, surface_geom=CART_FLOOR_GEOM
    )
    spec.memory = max(int(spec.memory), cart_arena_bytes(len(items)))
    return pile, drops


def settle_cart(
    pile: Pile,
    target: Simulation | tuple[mujoco.MjModel, mujoco.MjData],
    *,
    seconds: float = 4.0,
    air_drag: float = CART_FALL_AIR_DRAG,
) -> float:
    """Let a filled cart's garments (:func:`fill_cart`, after ``Pile.start()``) fall and
    settle: :meth:`robots.pile.Pile.settle` at the pile dataset's 4 ms step and 30 solver
    iterations, until every vertex is slower than 5 cm/s.

    Why the drag: a garment landing on another at the pile dataset's terminal speed (air drag
    8 / s, 1.2 m/s) pushed through the soft cloth contact, and the two meshes then crossed
    (:func:`robots.cloth_crossings.pile_crossings`): in 10 of tuning carts 0-16 of 3 items
    and 9 of carts 0-9 of 5; a half time step did not help (5 of carts 0-7 of 3 items,
    against 4 at 4 ms). Interleaved, a grasp of either lifted both. At 16 / s (0.61 m/s) none
    of carts 0-16 of 3 items crossed and 2 of carts 10-19 of 5 did (one pair, 2 edges each);
    at 24 / s (0.41 m/s) none of carts 0-19 of 3 items and 1 of carts 10-19 of 5
    (``benchmarks/bench_bin_fall.py``).

    Parameters
    ----------
    pile : robots.pile.Pile
    target : Simulation or (MjModel, MjData)
        The simulation the pile lives in.
    seconds : float
        Longest fall, simulated s (> 0).
    air_drag : float
        Drag rate on every vertex while falling, 1/s (> 0; terminal speed g / air_drag).

    Returns
    -------
    float
        Simulated seconds of the fall.
    """
    check_number(air_drag, "air_drag", minimum=0.0, low_open=True)
    return pile.settle(target, seconds, timestep=0.004, iterations=30, air_drag=air_drag)


def items_inside(
    vertices: Sequence[np.ndarray], cart: StandingCart, *, share: float = 0.8
) -> np.ndarray:
    """Which items lie in the cart: at least ``share`` of their vertices inside its walls,
    below the rim plus 5 cm (an item hanging over the rim is still in), (K,) bool."""
    check_number(share, "share", minimum=0.0, maximum=1.0, low_open=True)
    low, high = cart_interior(cart)
    high = high + np.array([0.0, 0.0, 0.05])
    inside = [np.mean(np.all((v >= low - 1e-3) & (v <= high), axis=1)) for v in vertices]
    return np.asarray(inside) >= share
