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
