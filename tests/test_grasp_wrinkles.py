"""The wrinkle strategy: its model sequence, finding Gaussian ridges, and the (sigma, D) search."""

import numpy as np
import pytest

from graphcloth.grasp import GraspError, fit_wrinkle_model, grasp_wrinkles, wrinkle_feature
from graphcloth.grasp.synthetic import synthetic_ridge
from graphcloth.grasp.wrinkles import gaussian_profile, neighbourhood_similarity


def test_straight_curve_has_similarity_two_and_a_bump_dips_at_its_crest():
    assert np.allclose(neighbourhood_similarity(np.linspace(0, 3, 9), 0.1), 2.0)
    feature = wrinkle_feature(0.25, 0.1)
    assert feature.shape == (15,)
    assert np.argmin(feature) == 7  # the crest bends most: the middle of the 15 inner samples
    assert np.allclose(feature, feature[::-1])
    profile = gaussian_profile(0.25, 0.1)
    assert profile.shape == (17,) and np.argmax(profile) == 8


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("centred", [False, True])
def test_horizontal_window_finds_a_vertical_ridge_crest(seed, centred):
    ridge = synthetic_ridge((64, 64), angle_deg=90.0, width_px=3.0, noise=0.0005, rng=seed)
    area = np.ones((64, 64), bool)
    best = grasp_wrinkles(area, ridge.depth, centred=centred).best
    assert ridge.distance_to_crest(best.xy) <= 2.0


def test_oriented_windows_find_a_horizontal_ridge_that_horizontal_windows_miss():
    ridge = synthetic_ridge((64, 64), angle_deg=0.0, width_px=3.0, noise=0.0005, rng=3)
    area = np.ones((64, 64), bool)
    oriented = grasp_wrinkles(area, ridge.depth, orientations_deg=(0, 45, 90, 135), centred=True)
    assert ridge.distance_to_crest(oriented.best.xy) <= 2.0
    horizontal = grasp_wrinkles(area, ridge.depth, centred=True)
    assert ridge.distance_to_crest(horizontal.best.xy) > 2.0


def test_flat_area_has_no_wrinkle_window():
    area = np.ones((30, 30), bool)
    with pytest.raises(GraspError, match="relief"):
        grasp_wrinkles(area, np.full((30, 30), 1.0, np.float32))


def test_grid_search_prefers_the_width_it_was_shown():
    # Ridges of 2.5 px standard deviation: sigma / D = 2.5 matches, whatever D's aspect.
    ridges = [synthetic_ridge((40, 40), width_px=2.5, rng=seed) for seed in range(3)]
    areas = [np.ones((40, 40), bool)] * 3
    fit = fit_wrinkle_model(
        [r.depth for r in ridges], areas, sigmas=(0.1, 0.25, 0.5), steps=(0.1,), centred=True
    )
    assert (fit.sigma, fit.step) == (0.25, 0.1)
    assert fit.mean_similarity.shape == (3, 1) and fit.areas_used == 3
    with pytest.raises(GraspError, match="areas"):
        fit_wrinkle_model([ridges[0].depth], [])
