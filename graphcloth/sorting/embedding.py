"""A fifth feature beyond the study: MVGRL embeddings of the silhouettes' contour graphs.

Each silhouette's outer contour becomes a contour graph
(:func:`graphcloth.graphs.contour_graph`), MVGRL is trained on them without labels
(self-supervised; every captured silhouette, test items included, as a transductive
encoder would be), and f5 is the Euclidean distance between two silhouettes' embeddings.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def contour_embeddings(
    masks: Sequence[np.ndarray],
    *,
    n_nodes: int = 32,
    epochs: int = 20,
    hidden: int = 64,
    rng: int,
) -> np.ndarray:
    """MVGRL graph embeddings of the silhouettes' contour graphs.

    Parameters
    ----------
    masks : sequence of np.ndarray of bool, shape (H, W), length N >= 2
    n_nodes : int
        Contour graph nodes.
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
        If fewer than 2 masks are given, or a mask's contour has fewer than `n_nodes` pixels.
    """
    from graphcloth.graphs import contour_graph
    from graphcloth.graphs.pyg import to_pyg
    from graphcloth.learn.mvgrl_training import (
        MVGRLConfig,
        embed_graphs,
        graph_views,
        train_mvgrl,
    )

    if len(masks) < 2:
        raise ValueError(f"need at least 2 silhouettes to train on, got {len(masks)}")
    graphs = [to_pyg(contour_graph(np.asarray(m), n_nodes=n_nodes)) for m in masks]
    config = MVGRLConfig(hidden=hidden, epochs=epochs)
    views = graph_views(graphs, config, progress=False)
    trained = train_mvgrl(views, config, rng=rng, progress=False)
    return embed_graphs(trained.model, views).astype(np.float32)


def embedding_distances(queries: np.ndarray, database: np.ndarray) -> np.ndarray:
    """Euclidean distances (Nq, Nd) between embedding rows."""
    from scipy.spatial.distance import cdist

    return cdist(np.asarray(queries, np.float64), np.asarray(database, np.float64))
