"""Regular colour edges (stripes, checks) found whatever their density; dense joins through them."""

import numpy as np
import pytest

from graphcloth.segment.periodicity import periodic_edges
from robots.checks import ArgumentValueError


def _stripes(width: int = 15, size: tuple[int, int] = (40, 120)) -> tuple[np.ndarray, np.ndarray]:
    """Vertical stripes ``width`` px wide of two colours; their 2-px colour edges."""
    cols = np.arange(size[1])
    stripe = (cols // width) % 2 == 1
    rgb = np.where(stripe[None, :, None], (200, 60, 60), (60, 60, 200)).astype(np.uint8)
    rgb = np.ascontiguousarray(np.broadcast_to(rgb, (*size, 3)))
    edges = np.zeros(size, dtype=bool)
    for x in np.flatnonzero(np.diff(stripe)):
        edges[:, x : x + 2] = True
    return rgb, edges


def test_stripes_are_periodic_along_their_rows_and_a_few_edges_are_not():
    _, edges = _stripes()
    found = periodic_edges(edges)
    assert found[:, 24:96].min() == 1.0  # rows across the stripes, away from the image's ends
    assert periodic_edges(edges.T)[24:96].min() == 1.0  # turned: along the columns
    one = np.zeros((40, 120), bool)
    one[:, 60:62] = True  # a plain item's outline
    assert periodic_edges(one).max() == 0.0
    bunched = np.zeros((40, 120), bool)
    for x in (56, 61, 66):  # a seam's three edges close together
        bunched[:, x : x + 2] = True
    assert periodic_edges(bunched).max() == 0.0
    irregular = np.zeros((40, 120), bool)
    for x in (20, 28, 50, 53, 90):  # edges spread out, at gaps of very different lengths
        irregular[:, x : x + 2] = True
    assert periodic_edges(irregular).max() == 0.0
    assert periodic_edges(irregular, max_gap_cv=9.0).max() == 1.0  # the gaps' test acts


def test_bad_input_is_refused():
    _, edges = _stripes()
    with pytest.raises(ArgumentValueError):
        periodic_edges(edges[0])
    with pytest.raises(ArgumentValueError):
        periodic_edges(edges, least=1)
    with pytest.raises(ArgumentValueError):
        periodic_edges(edges, spread=1.5)


def test_the_periodic_gate_joins_wide_stripes_and_not_two_plain_items():
    from graphcloth.segment.methods import SegmenterConfig, vote_areas
    from graphcloth.segment.regions import edge_density

    # left: stripes 15 px wide (too sparse for the 0.4 edge density); right, beyond a gap: two
    # plain items side by side. Features drawn apart, so only mixtures join (a 31-px window
    # sees both stripe colours); the plain items' mixtures differ
    rgb, _ = _stripes(size=(40, 200))
    rgb[:, 130:165] = (60, 160, 60)
    rgb[:, 165:] = (160, 160, 60)
    on_cloth = np.ones((40, 200), dtype=bool)
    on_cloth[:, 120:130] = False
    depth = np.where(on_cloth, 0.93, 0.95)
    features = np.random.default_rng(3).normal(size=(16, 3, 13)).astype(np.float32)
    config = SegmenterConfig(
        fragment_delta_e=10.0, margin_px=0, fragment_areas=True, cloth_from_depth=True,
        fragment_join=0.999, fragment_fill_px=1, fragment_texture_delta_e=6.0,
        fragment_texture_radius_px=15, min_area=0.0,
    )  # fmt: skip
    density = edge_density(rgb, on_cloth, delta_e=10.0)
    assert density[:, 20:100].mean() < 0.4

    def areas(**change):
        chosen = SegmenterConfig(**{**config.__dict__, **change})
        found, _ = vote_areas(np.ones((40, 200), int), rgb, depth, on_cloth, chosen,
                              features=features)  # fmt: skip
        return found

    def count(found, columns):
        return len(set(found[:, columns].ravel()) - {0})

    plain = areas()
    gated = areas(fragment_texture_periodic=True)
    assert count(plain, slice(20, 100)) >= 4  # every stripe its own area
    assert count(gated, slice(20, 100)) == 1  # the stripes joined
    assert count(gated, slice(132, 200)) == 2  # the two plain items kept apart
    with pytest.raises(TypeError, match="fragment_texture_periodic"):
        SegmenterConfig(fragment_texture_periodic=1)
