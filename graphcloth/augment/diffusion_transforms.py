"""PPR and heat-kernel diffusion as PyG transforms: exact per graph, sparsified, weighted edges."""

from __future__ import annotations

import copy
from abc import abstractmethod
from collections.abc import Sequence

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import GraphTransform, require_nodes
from graphcloth.augment.diffusion import (
    adjacency_stack,
    heat_stack,
    ppr_stack,
    stack_edges,
    top_k_mask,
)


def _check_sparsification(top_k: int | None, eps: float | None) -> None:
    if (top_k is None) == (eps is None):
        raise ValueError("give exactly one of top_k (entries kept per node) or eps (threshold)")
    if top_k is not None and top_k < 1:
        raise ValueError(f"top_k must be >= 1, got {top_k}")
    if eps is not None and not eps > 0.0:
        raise ValueError(f"eps must be positive, got {eps}")


class _DiffusionTransform(GraphTransform):
    """Replaces a graph's edges by its sparsified diffusion matrix.

    The output's ``edge_index`` holds the kept entries (self loops included) as edges
    ``j -> i`` for ``S[i, j]`` and ``edge_weight`` holds the diffusion coefficients (no longer
    lengths); ``edge_path`` is removed because it described the old edges, and
    ``data.structure`` names the diffusion so that later transforms can refuse the graph.
    The diffusion uses the unweighted adjacency, so it does not depend on node positions and
    can be computed once per graph and cached.
    """

    name = "diffusion"

    def __init__(self, *, top_k: int | None, eps: float | None) -> None:
        _check_sparsification(top_k, eps)
        self.top_k = top_k
        self.eps = eps

    @abstractmethod
    def stack(self, adjacencies: np.ndarray) -> np.ndarray:
        """Dense diffusion matrices (B, N, N) of a stack of dense adjacencies (B, N, N)."""

    def _transform_graph(self, data: Data) -> Data:
        return self.diffuse_many([data])[0]

    def diffuse_many(self, graphs: Sequence[Data]) -> list[Data]:
        """Diffuse many graphs at once: graphs of equal size are diffused and sparsified as one
        stack (batched LAPACK, vectorised top-k and edge lists).

        Gives the same graphs as calling the transform on each; the inputs are not modified.
        """
        counts = [require_nodes(data) for data in graphs]
        by_size: dict[int, list[int]] = {}
        for index, count in enumerate(counts):
            by_size.setdefault(count, []).append(index)
        results: list[Data | None] = [None] * len(graphs)
        for count, members in by_size.items():
            adjacencies = adjacency_stack([graphs[i].edge_index.numpy() for i in members], count)
            dense = self.stack(adjacencies)
            if self.top_k is not None:
                kept = top_k_mask(dense, self.top_k)
            else:
                kept = dense >= self.eps
            for index, (edge_index, edge_weight) in zip(
                members, stack_edges(dense, kept), strict=True
            ):
                out = copy.copy(graphs[index])
                out.edge_index = torch.from_numpy(edge_index)
                out.edge_weight = torch.from_numpy(edge_weight)
                if "edge_path" in out:
                    del out.edge_path
                out.num_nodes = count
                out.structure = self.name
                results[index] = out
        return results

    def _sparsification_repr(self) -> str:
        return f"top_k={self.top_k}" if self.top_k is not None else f"eps={self.eps}"


class PPRDiffusion(_DiffusionTransform):
    """Personalised PageRank diffusion ``S = a (I - (1 - a) D^-1/2 A D^-1/2)^-1``, exact.

    Parameters
    ----------
    alpha : float
        Teleport probability in (0, 1]. Default 0.2 (MVGRL).
    top_k : int or None
        Keep the ``top_k`` largest entries per node (row of ``S``). Default 16.
    eps : float or None
        Instead of ``top_k``: keep entries >= ``eps``. Give exactly one of the two.
    """

    name = "ppr"

    def __init__(self, alpha: float = 0.2, *, top_k: int | None = 16, eps: float | None = None):
        if not 0.0 < alpha <= 1.0:
            raise ValueError(f"alpha must be in (0, 1], got {alpha}")
        super().__init__(top_k=None if eps is not None else top_k, eps=eps)
        self.alpha = alpha

    def stack(self, adjacencies: np.ndarray) -> np.ndarray:
        return ppr_stack(adjacencies, self.alpha)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(alpha={self.alpha}, {self._sparsification_repr()})"


class HeatDiffusion(_DiffusionTransform):
    """Heat-kernel diffusion ``S = exp(t (A D^-1 - I))``, an exact matrix exponential.

    Parameters
    ----------
    t : float
        Diffusion time, > 0. Default 5 (MVGRL).
    top_k : int or None
        Keep the ``top_k`` largest entries per node. Default 16.
    eps : float or None
        Instead of ``top_k``: keep entries >= ``eps``. Give exactly one of the two.
    """

    name = "heat"

    def __init__(self, t: float = 5.0, *, top_k: int | None = 16, eps: float | None = None):
        if not t > 0.0:
            raise ValueError(f"diffusion time t must be positive, got {t}")
        super().__init__(top_k=None if eps is not None else top_k, eps=eps)
        self.t = t

    def stack(self, adjacencies: np.ndarray) -> np.ndarray:
        return heat_stack(adjacencies, self.t)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(t={self.t}, {self._sparsification_repr()})"
