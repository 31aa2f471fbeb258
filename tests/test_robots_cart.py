"""The bin-picking cart: garments dropped into it settle inside its walls."""

import mujoco
import numpy as np
import pytest

from robots.cart import (
    DropOff,
    StandingCart,
    cart_arena_bytes,
    cart_drop_bounds,
    cart_interior,
    cart_workcell,
    fill_cart,
    items_inside,
    settle_cart,
)
from robots.checks import ArgumentValueError
from robots.cloth_crossings import pile_crossings
from robots.pile import Pile
from robots.scene import FLOOR_Z, workcell_obstacles, workcell_spec


def test_the_cart_stands_beside_the_table_deeper_than_the_basket():
    from robots.scene import Basket

    cart = StandingCart()
    workcell = cart_workcell(cart)
    names = {o.name: o for o in workcell_obstacles(workcell)}
    assert {"cart_floor", "cart_wall_front", "cart_stand", "drop_off"} <= set(names)
    assert cart.size[2] > Basket().size[2]
    # the stand reaches from the floor to the box's underside
    stand = names["cart_stand"]
    assert np.isclose(stand.position[2] - stand.size[2] / 2, FLOOR_Z)
    assert np.isclose(
        stand.position[2] + stand.size[2] / 2, names["cart_floor"].position[2] - cart.wall / 2
    )
    low, high = cart_interior(cart)
    assert np.isclose(low[2], cart.floor_z) and np.isclose(high[2], cart.rim_z)
    assert workcell.table.y_range[0] > cart.center_xy[1] + cart.size[1] / 2
    assert DropOff().contains(
        np.array([[*DropOff().center_xy, 0.0], [0.0, 0.0, 0.0]])
    ).tolist() == [True, False]
    with pytest.raises(ArgumentValueError, match="no room"):
        cart_drop_bounds(cart, margin=0.3)


def test_a_cart_scene_settles_with_every_item_inside_the_cart():
    from graphcloth.datasets.pile_scenes import sample_pile_items

    workcell = cart_workcell()
    cart = workcell.cart
    spec = workcell_spec(workcell)
    rng = np.random.default_rng(5)
    categories = ["towel", "short-sleeve-top", "shorts", "long-sleeve-top", "shorts"]
    items = sample_pile_items(categories, rng, scale=0.3, edge_length=0.05)
    pile_spec, drops = fill_cart(spec, cart, items, rng)
    (low_x, low_y), (high_x, high_y) = cart_drop_bounds(cart)
    for drop in drops:
        assert low_x <= drop.position[0] <= high_x and low_y <= drop.position[1] <= high_y
    model = spec.compile()
    data = mujoco.MjData(model)
    pile = Pile(model, data, pile_spec)
    pile.start()
    # at the start the items are stacked above the floor, the top ones above the rim
    starts = pile.vertices()
    assert min(v[:, 2].min() for v in starts) > cart.floor_z
    settle_cart(pile, (model, data))
    settled = pile.vertices()
    assert items_inside(settled, cart).all()
    # no garment pushed through another in the fall (at the pile dataset's 1.2 m/s, items 2
    # and 3 of this cart cross, and 0 and 3)
    assert pile_crossings(settled, [c.garment.triangles for c in pile.clothes]) == {}
    with pytest.raises(ArgumentValueError, match="air_drag"):
        settle_cart(pile, (model, data), air_drag=0.0)
    low, high = cart_interior(cart)
    for vertices in settled:
        # every vertex within the walls, none through the floor, the pile below the rim
        assert np.all(vertices[:, :2] >= low[:2] - 1e-3) and np.all(
            vertices[:, :2] <= high[:2] + 1e-3
        )
        assert vertices[:, 2].min() > cart.floor_z - 1e-3 and vertices[:, 2].max() < cart.rim_z
    # a garment lifted out of the cart no longer counts as inside
    moved = [v + np.array([0.0, 0.6, 0.0]) if k == 0 else v for k, v in enumerate(settled)]
    assert items_inside(moved, cart).tolist() == [False, True, True, True, True]


def test_fill_cart_needs_a_cart_and_room_for_the_items():
    from graphcloth.datasets.pile_scenes import sample_pile_items
    from robots.scene import Workcell

    items = sample_pile_items(["towel"], 0, scale=0.3, edge_length=0.06)
    with pytest.raises(ArgumentValueError, match="no cart"):
        fill_cart(workcell_spec(Workcell()), StandingCart(), items, 0)
    big = sample_pile_items(["towel"], 0, scale=1.0, edge_length=0.06)
    with pytest.raises(ArgumentValueError, match="keeps the item within"):
        fill_cart(workcell_spec(cart_workcell()), StandingCart(), big, 0)


def test_a_full_cart_gets_the_arena_its_contacts_need():
    """24 garments stacked in the cart: MuJoCo's own arena estimate overflows at the first
    step (the contacts grow with the square of the count), the arena fill_cart gives runs."""
    from graphcloth.datasets.pile_scenes import sample_pile_items
    from graphcloth.pipeline.bin_scene import cart_categories
    from graphcloth.pipeline.workcell import pipeline_spec

    def first_step(own_estimate: bool) -> int:
        workcell = cart_workcell()
        spec = pipeline_spec(workcell)
        rng = np.random.default_rng([2000, 16])
        items = sample_pile_items(cart_categories(24), rng, scale=0.3, edge_length=0.05)
        fill_cart(spec, workcell.cart, items, rng, look_seed=int(rng.integers(2**31)))
        assert spec.memory == cart_arena_bytes(24)
        if own_estimate:
            spec.memory = -1
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        return data.ncon

    assert first_step(own_estimate=False) > 20_000
    with pytest.raises(mujoco.FatalError, match="out of memory"):
        first_step(own_estimate=True)
    assert cart_arena_bytes(24) > cart_arena_bytes(8) > 32 * 2**20
    with pytest.raises(ArgumentValueError):
        cart_arena_bytes(0)
