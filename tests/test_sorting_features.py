import numpy as np
import pytest
from scipy.spatial.distance import directed_hausdorff

from graphcloth.sorting.features import (
    COMBINATIONS,
    combined_distance,
    describe_silhouette,
    feature_scale,
    nearest_neighbour,
    pairwise_features,
)


def _ellipse(h: int, w: int, a: float, b: float, shift=(0, 0)) -> np.ndarray:
    r, c = np.mgrid[:h, :w]
    return ((r - h / 2 - shift[0]) / a) ** 2 + ((c - w / 2 - shift[1]) / b) ** 2 <= 1.0


def _shapes(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    return [_ellipse(64, 64, *rng.uniform(6, 28, size=2)) for _ in range(n)]


def test_features_are_zero_between_identical_silhouettes_and_ignore_position():
    mask = _ellipse(64, 64, 20, 9)
    moved = _ellipse(64, 64, 20, 9, shift=(5, -7))
    f = pairwise_features([describe_silhouette(mask)], [describe_silhouette(moved)])
    assert f.shape == (1, 1, 4)
    np.testing.assert_allclose(f, 0.0, atol=1e-9)


def test_hausdorff_matches_scipy_on_centred_edges():
    a = describe_silhouette(_ellipse(64, 64, 20, 9))
    b = describe_silhouette(_ellipse(64, 64, 8, 25))
    f = pairwise_features([a], [b])[0, 0]
    expected = max(
        directed_hausdorff(a.binary_edges, b.binary_edges)[0],
        directed_hausdorff(b.binary_edges, a.binary_edges)[0],
    )
    assert f[2] == pytest.approx(expected)
    assert f[0] == pytest.approx(abs(a.area - b.area))
    # eccentricity ignores orientation: sqrt(1 - (b/a)^2) of each ellipse's axes
    assert a.eccentricity == pytest.approx(np.sqrt(1 - (9 / 20) ** 2), abs=0.02)
    assert b.eccentricity == pytest.approx(np.sqrt(1 - (8 / 25) ** 2), abs=0.02)


def test_one_nn_finds_a_planted_duplicate_for_every_combination():
    rng = np.random.default_rng(3)
    database = _shapes(rng, 12)
    labels = [f"class{i % 3}" for i in range(12)]
    descriptors = [describe_silhouette(m) for m in database]
    query = describe_silhouette(np.roll(database[7], (3, 2), axis=(0, 1)))
    db_features = pairwise_features(descriptors, descriptors)
    scale = feature_scale(db_features)
    features = pairwise_features([query], descriptors)
    for name, weights in COMBINATIONS.items():
        result = nearest_neighbour(combined_distance(features, scale, weights), labels)
        assert result.neighbour[0] == 7, name
        assert result.predicted[0] == labels[7]


def test_leave_one_out_and_items_over_views():
    distance = np.array([[0.0, 5.0, 1.0], [3.0, 0.0, 4.0], [0.5, 9.0, 0.0], [6.0, 2.0, 8.0]])
    labels = ["a", "b", "a"]
    loo = nearest_neighbour(distance[:3], labels, exclude=np.eye(3, dtype=bool))
    assert list(loo.neighbour) == [2, 0, 0]
    items = nearest_neighbour(distance, labels, groups=["x", "y", "x", "y"])
    assert list(items.neighbour) == [0, 1]  # item x's closest is 0.0 at entry 0
    assert items.accuracy(["a", "b"]) == 1.0


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="empty"):
        describe_silhouette(np.zeros((8, 8), bool))
    with pytest.raises(ValueError, match="bool"):
        describe_silhouette(np.ones((8, 8)))
    with pytest.raises(ValueError, match="weights"):
        combined_distance(np.zeros((1, 1, 4)), np.ones(4), (0, 0, 0, 0))
    with pytest.raises(ValueError, match="no database entry"):
        nearest_neighbour(np.zeros((1, 1)), ["a"], exclude=np.ones((1, 1), bool))
    same = describe_silhouette(_ellipse(32, 32, 8, 8))
    with pytest.raises(ValueError, match="zero"):
        feature_scale(pairwise_features([same, same], [same, same]))
