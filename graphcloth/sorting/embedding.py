"""A fifth feature beyond the study: MVGRL embeddings of the silhouettes' contour graphs.

Each silhouette's largest connected part (a hanging item can show a detached piece where
a fold hides what joins it), scaled to a fixed size, becomes a contour graph
(:func:`graphcloth.graphs.contour_graph`) of ``min(n_nodes, its outer contour's pixels)``
nodes, MVGRL is trained on them without labels
(self-supervised; every captured silhouette, test items included, as a transductive
encoder would be), and f5 is the Euclidean distance between two silhouettes' embeddings.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robots.checks import ArgumentValueError


def _largest_part(mask: np.ndarray, side: int) -> np.ndarray:
    """The largest 8-connected part of a bool mask, cropped and scaled to `side` px (longer)."""
    import cv2

    if mask.ndim != 2 or not mask.any():
        raise ArgumentValueError(f"each mask must be a non-empty 2-D bool array, got {mask.shape}")
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    x, y, w, h = (int(v) for v in stats[k, :4])
    crop = (labels[y : y + h, x : x + w] == k).astype(np.uint8)
    scale = side / max(w, h)
    size = (max(int(round(w * scale)), 1), max(int(round(h * scale)), 1))
    scaled = cv2.resize(crop, size, interpolation=cv2.INTER_NEAREST)
    # nearest-neighbour scaling can cut a thin strip off (a sleeve one pixel wide): keep the
    # largest part of the scaled mask too
    _, labels, stats, _ = cv2.connectedComponentsWithStats(scaled, connectivity=8)
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return np.pad(labels == k, 4)


def contour_embeddings(
    masks: Sequence[np.ndarray],
    *,
    n_nodes: int = 32,
    side: int = 96,
    epochs: int = 20,
    hidden: int = 64,
    rng: int,
) -> np.ndarray:
    """MVGRL graph embeddings of the silhouettes' contour graphs.

    Parameters
    ----------
    masks : sequence of np.ndarray of bool, shape (H, W), length N >= 2
    n_nodes : int
        Most contour graph nodes (a small silhouette gets one per contour pixel).
    side : int
        The part is cropped and scaled (nearest) to this longer side, pixels, first: the
        graph describes shape, the area feature size.
    epochs, hidden : int
        MVGRL training epochs and embedding width.
    rng : int
        Seed of the weights, the batch order and the augmentations.

    Returns
    -------
    np.ndarray of float32, shape (N, hidden)

    Raises
    ------
    ValueError
        If fewer than 2 masks are given, or a mask is empty.
    """
    from graphcloth.graphs import contour_graph
    from graphcloth.graphs.contour import outer_contour
    from graphcloth.graphs.pyg import to_pyg
    from graphcloth.learn.mvgrl_training import (
        MVGRLConfig,
        embed_graphs,
        graph_views,
        train_mvgrl,
    )

    if len(masks) < 2:
        raise ArgumentValueError(f"need at least 2 silhouettes to train on, got {len(masks)}")
    graphs = []
    for mask in masks:
        part = _largest_part(np.asarray(mask), side)
        nodes = min(n_nodes, len(outer_contour(part)))
        graphs.append(to_pyg(contour_graph(part, n_nodes=nodes)))
    config = MVGRLConfig(hidden=hidden, epochs=epochs)
    views = graph_views(graphs, config, progress=False)
    trained = train_mvgrl(views, config, rng=rng, progress=False)
    return embed_graphs(trained.model, views).astype(np.float32)


def embedding_distances(queries: np.ndarray, database: np.ndarray) -> np.ndarray:
    """Euclidean distances (Nq, Nd) between embedding rows."""
    from scipy.spatial.distance import cdist

    return cdist(np.asarray(queries, np.float64), np.asarray(database, np.float64))
