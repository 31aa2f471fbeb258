import numpy as np
import pinocchio as pin
import pytest

from planners.motion.collision import CollisionChecker, bisection_order, edge_check_order
from planners.problems.scene import table
from robots.baxter import load_baxter


@pytest.fixture(scope="module")
def robot():
    return load_baxter("left").add_obstacles([table()])


def test_checker_agrees_with_pinocchio_pair_by_pair(robot):
    checker = CollisionChecker.for_robot(robot)
    rng = np.random.default_rng(3)
    configurations = rng.uniform(robot.lower, robot.upper, size=(300, 7))
    data, geometry_data = robot.create_data()
    expected = np.array(
        [
            pin.computeCollisions(robot.model, data, robot.collision_model, geometry_data, q, True)
            for q in configurations
        ]
    )
    assert 0.1 < expected.mean() < 0.9  # both outcomes are exercised
    single = np.array([checker.in_collision(q) for q in configurations])
    np.testing.assert_array_equal(single, expected)
    np.testing.assert_array_equal(checker.collisions(configurations), expected)


@pytest.mark.parametrize("clearance", [0.01, 0.05])
def test_clearance_agrees_with_pair_by_pair_security_margins(robot, clearance):
    checker = CollisionChecker.for_robot(robot, clearance=clearance)
    data, geometry_data = robot.create_data()
    table_id = robot.collision_model.getGeometryId("table")
    for index, pair in enumerate(robot.collision_model.collisionPairs):
        if table_id in (pair.first, pair.second):
            geometry_data.collisionRequests[index].security_margin = clearance
    rng = np.random.default_rng(5)
    configurations = rng.uniform(robot.lower, robot.upper, size=(200, 7))
    expected = np.array(
        [
            pin.computeCollisions(robot.model, data, robot.collision_model, geometry_data, q, True)
            for q in configurations
        ]
    )
    exact = CollisionChecker.for_robot(robot).collisions(configurations)
    assert expected.sum() > exact.sum()  # the margin makes a difference here
    np.testing.assert_array_equal(checker.collisions(configurations), expected)


def test_edge_check_order_starts_at_the_far_end():
    for count in (1, 2, 9, 50):
        order = edge_check_order(count)
        assert order[0] == count - 1
        assert sorted(order.tolist()) == list(range(count))


def test_stopped_batch_counts_only_the_configurations_checked(robot):
    checker = CollisionChecker.for_robot(robot)
    free = robot.neutral()
    blocked = free.copy()
    blocked[1] = 1.0  # shoulder pitched down into the table
    assert checker.in_collision(blocked)
    checker.reset_counters()
    flags = checker.collisions(np.vstack([free, blocked, free, free]), stop_at_first=True)
    assert flags.tolist() == [False, True, False, False]
    assert checker.states_in_edges == 2


def test_bisection_order_is_a_permutation_midpoint_first():
    for count in (1, 2, 7, 64, 101):
        order = bisection_order(count)
        assert sorted(order.tolist()) == list(range(count))
        assert order[0] == (count - 1) // 2


def test_edge_through_the_table_is_rejected(robot):
    checker = CollisionChecker.for_robot(robot)
    # Shoulder pitch sweeps the arm from pointing up, through the table, to hanging down.
    above = robot.neutral().copy()
    above[1] = -1.2
    below = above.copy()
    below[1] = 1.0
    below[3] = 0.0
    assert checker.is_valid(above)
    blocked = [q for q in checker.edge_configurations(above, below) if checker.in_collision(q)]
    assert blocked
    assert not checker.motion_valid(above, below)
    assert checker.motion_valid(above, above + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05]))


def test_edge_configurations_respect_the_resolution(robot):
    checker = CollisionChecker.for_robot(robot, resolution=0.05)
    q0 = robot.neutral()
    q1 = q0 + 0.3
    steps = checker.edge_configurations(q0, q1)
    gaps = np.linalg.norm(np.diff(np.vstack([q0, steps]), axis=0), axis=1)
    assert np.all(gaps <= 0.05 + 1e-12)
    np.testing.assert_allclose(steps[-1], q1)


def test_configurations_outside_limits_are_invalid(robot):
    checker = CollisionChecker.for_robot(robot)
    q = robot.neutral().copy()
    q[0] = robot.upper[0] + 0.01
    assert not checker.is_valid(q)


@pytest.mark.parametrize("resolution", [0.0, -1.0, float("nan")])
def test_bad_resolution_is_refused(robot, resolution):
    with pytest.raises(ValueError, match="resolution"):
        CollisionChecker.for_robot(robot, resolution=resolution)
