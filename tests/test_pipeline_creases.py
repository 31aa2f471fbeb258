"""The fold scene's mesh finer along the creases of the category's folds
(SceneConfig.crease_edge_length, graphcloth.pipeline.creases)."""

import numpy as np
import pytest

from graphcloth.garments import sample_shape
from graphcloth.pipeline.creases import CREASE_FOLDS, crease_bands
from graphcloth.pipeline.scene import SceneConfig, make_scene


def test_each_fold_gets_a_strip_along_its_perpendicular_bisector():
    keypoints = sample_shape("short-sleeve-top", rng=0).keypoints
    bands = crease_bands("short-sleeve-top", keypoints, half_width=0.03, edge_length=0.02)
    assert len(bands) == len(CREASE_FOLDS["short-sleeve-top"]) == 4
    sleeve = bands[0]
    pick = keypoints["sleeve_end_left"]
    place = (keypoints["armpit_left"] + keypoints["armpit_right"]) / 2
    start, end = np.array(sleeve.start), np.array(sleeve.end)
    np.testing.assert_allclose((start + end) / 2, (pick + place) / 2, atol=1e-12)
    assert np.dot(end - start, place - pick) == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(end - start) == pytest.approx(np.linalg.norm(place - pick))
    # pick and place are mirror images across the crease: equally far from it
    far = sleeve.distance(np.array([pick, place]))
    assert far[0] == pytest.approx(far[1])
    assert crease_bands("trousers", keypoints, half_width=0.03, edge_length=0.02) == []
    without = {k: v for k, v in keypoints.items() if k != "armpit_left"}
    with pytest.raises(ValueError, match="lack"):
        crease_bands("long-sleeve-top", without, half_width=0.03, edge_length=0.02)


def test_the_scene_meshes_the_creases_finer(cache):
    def mesh(**options):
        with make_scene("long-sleeve-top", seed=0, cache=cache, **options) as scene:
            garment = scene.garment
            corners = garment.rest_vertices[garment.triangles][:, :, :2]
            edges = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).max(axis=1)
            u, v = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
            areas = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
            return garment.vertex_count, edges, areas

    plain, plain_edges, plain_areas = mesh()
    count, edges, areas = mesh(crease_edge_length=0.02, crease_half_width=0.03)
    # the strips' area holds (plain edge / 2 cm)^2 times the plain mesh's vertex density
    strips = areas[edges < 0.026].sum()
    density = plain / plain_areas.sum()
    added = strips * density * ((np.median(plain_edges) / 0.02) ** 2 - 1.0)
    assert count == pytest.approx(plain + added, rel=0.15)
    assert np.median(plain_edges) > 0.035
    # the strips hold triangles of about 2 cm, the rest keeps 4 cm ones
    assert np.sum(edges < 0.026) > 0.3 * len(edges)
    assert np.median(edges[edges > 0.03]) > 0.035


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"crease_edge_length": 0.04}, "crease_edge_length"),
        ({"crease_edge_length": 0.0}, "crease_edge_length"),
        ({"crease_half_width": 0.0}, "crease_half_width"),
    ],
)
def test_bad_crease_settings_are_rejected(fields, message):
    with pytest.raises(ValueError, match=message):
        SceneConfig("short-sleeve-top", **fields)
