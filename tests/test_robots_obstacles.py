"""Scene obstacles: one description, JSON round trips, the same object for coal and MuJoCo."""

import mujoco
import numpy as np
import pytest

from robots.baxter import load_baxter
from robots.kinematics import solve_ik
from robots.mujoco_baxter import baxter_spec
from robots.obstacles import DEFAULT_RGBA, WORLD_BODY, Obstacle, add_obstacles_to_spec


def test_json_round_trip_keeps_body_and_colour_and_omits_defaults():
    plain = Obstacle("box", "box", (0.1, 0.2, 0.3), (0.7, 0.0, 0.1), (0.0, 0.0, 0.5))
    assert set(plain.to_dict()) == {"name", "shape", "size", "position", "rpy"}
    assert Obstacle.from_dict(plain.to_dict()) == plain
    grouped = Obstacle("leg", "box", (0.05, 0.05, 0.7), (1.0, 0.5, -0.5), body="table",
                       rgba=(0.6, 0.45, 0.3, 1.0))  # fmt: skip
    data = grouped.to_dict()
    assert data["body"] == "table" and data["rgba"] == [0.6, 0.45, 0.3, 1.0]
    assert Obstacle.from_dict(data) == grouped
    assert plain.rgba == DEFAULT_RGBA


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (("b", "cone", (0.1,), (0, 0, 0)), "shape must be one of"),
        (("b", "sphere", (0.1, 0.2), (0, 0, 0)), "needs 1 positive"),
        (("b", "box", (0.1, 0.0, 0.1), (0, 0, 0)), "needs 3 positive"),
        (("b", "plane", (1.0, float("inf")), (0, 0, 0)), "finite"),
        (("b", "box", (0.1, 0.1, 0.1), (0, 0)), "3 values"),
        (("b", "box", (0.1, 0.1, 0.1), (0, 0, float("nan"))), "must be finite"),
    ],
)
def test_bad_obstacles_are_refused(fields, message):
    with pytest.raises(ValueError, match=message):
        Obstacle(*fields)
    with pytest.raises(ValueError, match="rgba"):
        Obstacle("b", "sphere", (0.1,), (0, 0, 0), rgba=(1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="lacks the fields"):
        Obstacle.from_dict({"name": "b", "shape": "box"})


def test_a_plane_is_a_half_space_for_planning():
    left = load_baxter("left")
    low = solve_ik(left, np.array([0.7, 0.25, -0.25]), mode="top_down", rng=0).q
    above = left.add_obstacles([Obstacle("ground", "plane", (2.0, 2.0), (0.0, 0.0, -0.2))])
    below = left.add_obstacles([Obstacle("ground", "plane", (2.0, 2.0), (0.0, 0.0, -0.6))])
    assert above.in_collision(low)
    assert not below.in_collision(low)
    # turned -90 degrees about x its normal is +y: solid where y < -0.9, clear of the left arm;
    # turned +90 degrees the normal is -y and the solid side holds the whole robot
    for roll, colliding in ((-np.pi / 2, False), (np.pi / 2, True)):
        wall = Obstacle("wall", "plane", (2.0, 2.0), (0.0, -0.9, 0.0), (roll, 0.0, 0.0))
        assert left.add_obstacles([wall]).in_collision(left.neutral()) == colliding


def test_mujoco_geoms_follow_bodies_and_refuse_repeated_names(tmp_path):
    obstacles = [
        Obstacle("floor", "plane", (3.0, 3.0), (0.0, 0.0, -0.9), body=WORLD_BODY),
        Obstacle("shelf_top", "box", (0.4, 0.3, 0.02), (1.0, 0.6, 0.2), body="shelf"),
        Obstacle("shelf_post", "cylinder", (0.02, 0.5), (1.0, 0.6, -0.05), body="shelf"),
        Obstacle("ball", "sphere", (0.05,), (0.8, -0.5, 0.0), rgba=(1.0, 0.0, 0.0, 1.0)),
    ]
    spec = add_obstacles_to_spec(baxter_spec(cache=tmp_path), obstacles)
    model = spec.compile()
    body_of = {o.name: model.body(model.geom(o.name).bodyid[0]).name for o in obstacles}
    assert body_of == {"floor": "world", "shelf_top": "shelf", "shelf_post": "shelf",
                       "ball": "ball"}  # fmt: skip
    np.testing.assert_allclose(model.geom_size[model.geom("shelf_post").id][:2], [0.02, 0.25])
    np.testing.assert_allclose(model.geom_rgba[model.geom("ball").id], [1.0, 0.0, 0.0, 1.0])
    assert model.geom_type[model.geom("floor").id] == mujoco.mjtGeom.mjGEOM_PLANE
    with pytest.raises(ValueError, match="already has a geom named 'ball'"):
        add_obstacles_to_spec(spec, obstacles[3:])
    with pytest.raises(ValueError, match="already has a body named 'shelf'"):
        add_obstacles_to_spec(spec, [Obstacle("other", "sphere", (0.1,), (2, 0, 0), body="shelf")])


def test_a_basket_interior_holds_sunk_cloth_and_not_cloth_beside_it():
    from robots.scene import Basket

    basket = Basket(center_xy=(0.6, -0.5), size=(0.3, 0.2, 0.12))
    low, high = basket.interior(-0.2)

    def inside(point):
        return bool(np.all((np.asarray(point) >= low) & (np.asarray(point) <= high)))

    assert inside([0.6, -0.5, -0.206])  # pressed 6 mm into the floor, as seen in storage
    assert inside([0.74, -0.41, -0.2 + 0.12 + 0.04])  # hanging just over the rim
    assert not inside([0.76, -0.5, -0.19])  # beyond the +x wall (half length 0.15)
    assert not inside([0.6, -0.39, -0.19])  # beyond the +y wall (half width 0.1)
    assert not inside([0.6, -0.5, -0.25])  # under the table, not in the basket


def _lowered_into_a_basket(hard_contact: bool) -> tuple[float, float]:
    """A 24 cm square of the quick 8 cm cloth mesh hangs from its pinned corner over a basket
    on the table; the pin goes down at 0.2 m/s (the storage carry's speed) to 2 cm over the
    floor, pressing the hanging cloth onto it, waits 0.5 s and lets go: how far under the
    floor's top (m) the cloth went while pressed, and where its lowest vertex rests after."""
    from robots.cloth import Cloth, Fabric, add_garment
    from robots.scene import Basket, Table
    from robots.simulation import step_checked

    table = Table()
    basket = Basket(center_xy=(0.7, -0.6), hard_contact=hard_contact)
    spec = mujoco.MjSpec()
    spec.option.timestep = 0.002
    add_obstacles_to_spec(spec, [table.top(), *basket.parts(table.top_z)])
    side = 0.24
    square = np.array([[0.0, -side / 2], [side, -side / 2], [side, side / 2], [0.0, side / 2]])
    garment = add_garment(spec, square, position=(0.7, -0.25), grasp_bodies={},
                          robot_contact=False, fabric=Fabric(edge_length=0.08))  # fmt: skip
    model = spec.compile()
    data = mujoco.MjData(model)
    cloth = Cloth(model, data, garment)
    floor_top = table.top_z + basket.wall
    flat = cloth.vertices()
    # hanging straight down over the basket's centre, its edge x = 0 at the top
    top_z = floor_top + side + 0.03
    hanging = np.column_stack(
        [np.full(len(flat), 0.7), flat[:, 1] + 0.25 - 0.6, top_z - (flat[:, 0] - 0.7)]
    )
    for body, point in zip(cloth.body_ids, hanging, strict=True):
        first = model.jnt_qposadr[model.body_jntadr[body]]
        data.qpos[first : first + 3] = point - model.body_pos[body]
    mujoco.mj_forward(model, data)
    corner = int(np.argmin(hanging[:, 1] - hanging[:, 2]))
    anchor = cloth.vertices()[corner].copy()
    cloth.pin_vertex(corner, anchor)
    deepest = np.inf
    for z in np.arange(anchor[2], floor_top + 0.02, -0.004):  # 0.2 m/s in 20 ms steps
        cloth.move_pin(np.array([anchor[0], anchor[1], z]))
        step_checked(model, data, 10)
        deepest = min(deepest, float(cloth.vertices()[:, 2].min()))
    step_checked(model, data, 250)
    deepest = min(deepest, float(cloth.vertices()[:, 2].min()))
    cloth.unpin()
    step_checked(model, data, 500)
    return deepest - floor_top, float(cloth.vertices()[:, 2].min()) - floor_top


def test_cloth_pressed_onto_a_hard_basket_floor_stays_on_it_and_goes_through_a_soft_one():
    radius = 0.003  # Fabric's
    deepest, rest = _lowered_into_a_basket(hard_contact=True)
    assert deepest > -0.001 and rest == pytest.approx(radius, abs=0.001)
    # MuJoCo's default soft contact yields to the pressed cloth: through the 1 cm floor, held
    # under it by the floor plate and the table slab (the storage baskets' artefact)
    deepest, rest = _lowered_into_a_basket(hard_contact=False)
    assert deepest < -0.02 and rest < -0.005


def test_the_storage_baskets_meet_cloth_with_hard_contacts_kept_through_json():
    from graphcloth.pipeline.workcell import storage_workcell
    from robots.obstacles import HARD_SOLIMP, HARD_SOLREF
    from robots.scene import workcell_obstacles

    spec = add_obstacles_to_spec(mujoco.MjSpec(), workcell_obstacles(storage_workcell()))
    for name in ("basket_floor", "basket_wall_back", "basket_left_floor", "basket_left_wall_front"):
        geom = spec.geom(name)
        assert geom.priority == 1
        assert list(geom.solref) == pytest.approx(HARD_SOLREF)
        assert list(geom.solimp) == pytest.approx(HARD_SOLIMP)
    assert spec.geom("table_top").priority == 0  # the table keeps MuJoCo's contacts
    floor = next(o for o in workcell_obstacles(storage_workcell()) if o.name == "basket_floor")
    assert Obstacle.from_dict(floor.to_dict()) == floor and floor.hard_contact
    with pytest.raises(ValueError, match="hard_contact"):
        Obstacle("box", "box", (0.1, 0.1, 0.1), (0.0, 0.0, 0.0), hard_contact=1)
