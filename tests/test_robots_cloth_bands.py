"""Strips of a garment mesh meshed finer (robots.cloth_mesh.FineBand): where, how fine, bad
input."""

import numpy as np
import pytest

from robots.cloth_mesh import FineBand, OutlineError, triangulate_outline
from robots.geometry import signed_area

#: A 0.4 x 0.3 m rectangle and a strip 3 cm either side of its middle line across x = 0.
RECTANGLE = np.array([[-0.2, -0.15], [0.2, -0.15], [0.2, 0.15], [-0.2, 0.15]])
MIDDLE = FineBand(start=(0.0, -0.2), end=(0.0, 0.2), half_width=0.03, edge_length=0.02)


def _edges(mesh, where):
    """Lengths of the edges of the triangles whose centroid satisfies ``where``."""
    triangles = mesh.triangles[where(mesh.vertices[mesh.triangles].mean(axis=1))]
    corners = mesh.vertices[triangles]
    return np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).ravel()


def test_a_fine_band_meshes_its_strip_finer_and_leaves_the_rest():
    coarse, _ = triangulate_outline(RECTANGLE, 0.04)
    fine, _ = triangulate_outline(RECTANGLE, 0.04, fine_bands=[MIDDLE])
    assert fine.vertex_areas().sum() == pytest.approx(abs(signed_area(RECTANGLE)), rel=1e-6)
    assert np.all(fine.triangle_areas > 0)
    inside = _edges(fine, lambda c: np.abs(c[:, 0]) < 0.02)
    far = _edges(fine, lambda c: np.abs(c[:, 0]) > 0.12)
    assert np.median(inside) == pytest.approx(0.02, rel=0.15)
    assert inside.max() < 0.031
    # away from the strip the mesh is the plain one's
    plain = np.median(_edges(coarse, lambda c: c[:, 0] < 9))
    assert np.median(far) == pytest.approx(plain, rel=0.1)
    # the outline splits where it crosses the strip: its points there are 2 cm apart
    ring = fine.vertices[fine.boundary]
    on_edge = ring[np.abs(ring[:, 1]) > 0.149]
    near = np.sort(on_edge[np.abs(on_edge[:, 0]) <= 0.03][:, 0])
    assert np.diff(near).max() <= 0.02 + 1e-9
    # inside the strip (|x| <= 3 cm) (4 cm / 2 cm)^2 times the plain vertices; beyond it the same
    coarse_in = np.abs(coarse.vertices[:, 0]) <= 0.03
    fine_in = np.abs(fine.vertices[:, 0]) <= 0.03
    assert fine_in.sum() == pytest.approx(4.0 * coarse_in.sum(), rel=0.15)
    beyond = [np.sort(m.vertices[np.abs(m.vertices[:, 0]) > 0.05], axis=0) for m in (coarse, fine)]
    np.testing.assert_allclose(beyond[1], beyond[0], atol=1e-12)


def test_a_band_is_a_segment_and_keypoints_stay_vertices():
    short = FineBand(start=(0.0, 0.05), end=(0.0, 0.15), half_width=0.03, edge_length=0.02)
    mesh, keep = triangulate_outline(RECTANGLE, 0.04, keep_points=[(0.2, 0.0)], fine_bands=[short])
    np.testing.assert_allclose(mesh.vertices[keep[0]], (0.2, 0.0), atol=1e-9)
    fine_part = _edges(mesh, lambda c: (np.abs(c[:, 0]) < 0.02) & (c[:, 1] > 0.07))
    beyond = _edges(mesh, lambda c: (np.abs(c[:, 0]) < 0.02) & (c[:, 1] < -0.06))
    assert np.median(fine_part) < 0.025 < 0.035 < np.median(beyond)
    assert short.distance(np.array([[0.0, 0.0], [0.04, 0.1]])) == pytest.approx([0.05, 0.04])


@pytest.mark.parametrize(
    ("band", "message"),
    [
        (FineBand((0.0, -0.2), (0.0, 0.2), 0.03, 0.04), "must be below"),
        ("strip", "must be FineBand"),
    ],
)
def test_bands_the_mesh_cannot_use_are_rejected(band, message):
    with pytest.raises(OutlineError, match=message):
        triangulate_outline(RECTANGLE, 0.04, fine_bands=[band])


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"half_width": 0.0}, "half_width must be positive"),
        ({"edge_length": -0.01}, "edge_length must be positive"),
        ({"edge_length": True}, "edge_length must be a number"),
        ({"end": (np.nan, 0.0)}, "finite"),
    ],
)
def test_bad_bands_are_rejected(fields, message):
    values = {"start": (0.0, 0.0), "end": (0.0, 0.1), "half_width": 0.03, "edge_length": 0.02}
    with pytest.raises(OutlineError, match=message):
        FineBand(**{**values, **fields})
