"""``fold_skeleton``'s inner spacing is a share of the garment's area in pixels, whatever the
mask's encoding (bool, or uint8 0/1 or 0/255)."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from graphcloth.garments import sample_garment
from graphcloth.masks import MaskError
from graphcloth.planning import fold_skeleton


def _same(a: nx.Graph, b: nx.Graph) -> bool:
    return list(a.nodes(data="pos")) == list(b.nodes(data="pos")) and sorted(a.edges) == sorted(
        b.edges
    )


def test_a_0_255_mask_gives_the_bool_masks_skeleton() -> None:
    mask = sample_garment("trousers", rng=3, image_size=(160, 160)).mask
    expected = fold_skeleton(mask)
    assert any(kind == "inner" for _, kind in expected.nodes(data="kind"))
    assert _same(fold_skeleton(mask.astype(np.uint8) * 255), expected)
    assert _same(fold_skeleton(mask.astype(np.uint8)), expected)
    # The spacing does scale with the area: a tenth of it gives more inner nodes.
    denser = fold_skeleton(mask, inner_spacing=0.025)
    assert denser.number_of_nodes() > expected.number_of_nodes()


def test_a_mask_of_other_values_is_refused() -> None:
    with pytest.raises(MaskError, match="0/1 or 0/255"):
        fold_skeleton(np.full((20, 20), 7, np.uint8))
