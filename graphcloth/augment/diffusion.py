"""Exact graph diffusion matrices (personalised PageRank, heat kernel) and their sparsification.

Plain numpy functions on dense adjacency matrices, for users outside PyTorch Geometric, over
torch functions (``*_dense``) that the transforms call on stacks (B, N, N) of equal-sized graphs
on any device. PPR uses the symmetric form ``T = D^-1/2 A D^-1/2`` and is an exact (LAPACK
Cholesky) inverse; the heat kernel is an exact matrix exponential (scaling and squaring with a
Pade approximant, ``torch.linalg.matrix_exp``), not a truncated series. A stack is diffused in
one batched call, which is where the per-graph cost goes for the small graphs of garments.
Isolated nodes (degree 0) have a zero row and column in ``T`` and in ``A D^-1`` (as in PyG's GCN
normalisation); both methods keep their off-diagonal entries exactly 0.
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np
import torch

from robots.checks import ArgumentValueError


def adjacency_matrix(edge_index: np.ndarray, num_nodes: int) -> np.ndarray:
    """Dense symmetric 0/1 adjacency (num_nodes, num_nodes) from a (2, E) edge list.

    The node count is given explicitly so that isolated nodes are kept. Self loops are dropped.
    """
    return adjacency_stack([edge_index], num_nodes)[0]


def adjacency_stack(edge_indices: Sequence[np.ndarray], num_nodes: int) -> np.ndarray:
    """Dense symmetric 0/1 adjacencies (B, num_nodes, num_nodes) of B graphs of equal size.

    Parameters
    ----------
    edge_indices : sequence of B arrays int, shape (2, E_b)
        Edge lists; self loops are dropped and every edge is made symmetric.
    num_nodes : int
        Node count of every graph (isolated nodes are kept).
    """
    if num_nodes <= 0:
        raise ArgumentValueError(f"graph is empty: num_nodes must be positive, got {num_nodes}")
    edges = [np.asarray(e, dtype=np.int64).reshape(2, -1) for e in edge_indices]
    graph_of_edge = np.repeat(np.arange(len(edges)), [e.shape[1] for e in edges])
    joined = np.concatenate(edges, axis=1) if edges else np.zeros((2, 0), dtype=np.int64)
    if joined.size and (joined.min() < 0 or joined.max() >= num_nodes):
        raise ArgumentValueError(f"edge_index refers to nodes outside 0..{num_nodes - 1}")
    adjacency = np.zeros((len(edges), num_nodes, num_nodes), dtype=np.float64)
    adjacency[graph_of_edge, joined[0], joined[1]] = 1.0
    adjacency[graph_of_edge, joined[1], joined[0]] = 1.0
    diagonal = np.arange(num_nodes)
    adjacency[:, diagonal, diagonal] = 0.0
    return adjacency


def adjacency_of_graph(graph: nx.Graph) -> np.ndarray:
    """Dense 0/1 adjacency of a networkx graph, nodes in ``graph.nodes`` order."""
    if graph.number_of_nodes() == 0:
        raise ArgumentValueError("graph is empty (0 nodes)")
    adjacency = nx.to_numpy_array(graph, weight=None, dtype=np.float64)
    np.fill_diagonal(adjacency, 0.0)
    return adjacency


def _check_stack(adjacencies: np.ndarray) -> np.ndarray:
    adjacencies = np.asarray(adjacencies, dtype=np.float64)
    if adjacencies.ndim != 3 or adjacencies.shape[1] != adjacencies.shape[2]:
        raise ArgumentValueError(
            f"adjacency must be square (N, N) (or a stack (B, N, N)), got shape "
            f"{adjacencies.shape[1:] if adjacencies.ndim == 3 else adjacencies.shape}"
        )
    if adjacencies.shape[1] == 0:
        raise ArgumentValueError("graph is empty (0 nodes)")
    transposed = adjacencies.transpose(0, 2, 1)
    # Exact symmetry is the common case (0/1 adjacencies) and the cheap test.
    if not np.array_equal(adjacencies, transposed):
        scale = max(1.0, float(np.abs(adjacencies).max()))
        if np.abs(adjacencies - transposed).max() > 1e-12 * scale:
            raise ArgumentValueError("adjacency must be symmetric (an undirected graph)")
    return adjacencies


def _as_stack(adjacency: np.ndarray) -> np.ndarray:
    adjacency = np.asarray(adjacency, dtype=np.float64)
    if adjacency.ndim != 2:
        raise ArgumentValueError(f"adjacency must be square (N, N), got shape {adjacency.shape}")
    return adjacency[None]


def _transition(adjacencies: torch.Tensor) -> torch.Tensor:
    """``D^-1/2 A D^-1/2`` of a stack (B, N, N); rows and columns of isolated nodes are 0."""
    degree = adjacencies.sum(dim=-1)
    inv_sqrt = torch.where(degree > 0, degree.clamp(min=1e-300).rsqrt(), 0.0)
    return inv_sqrt[..., :, None] * adjacencies * inv_sqrt[..., None, :]


def ppr_matrix(adjacency: np.ndarray, alpha: float = 0.2) -> np.ndarray:
    """Personalised PageRank diffusion ``S = a (I - (1 - a) D^-1/2 A D^-1/2)^-1``.

    Parameters
    ----------
    adjacency : ndarray, shape (N, N)
        Symmetric 0/1 (or non-negative weighted) adjacency without self loops.
    alpha : float
        Teleport probability ``a`` in (0, 1]; MVGRL uses 0.2.

    Returns
    -------
    ndarray, shape (N, N)
        The symmetric diffusion matrix (an isolated node keeps ``a`` on its diagonal).
    """
    return ppr_stack(_as_stack(adjacency), alpha)[0]


def ppr_stack(adjacencies: np.ndarray, alpha: float = 0.2) -> np.ndarray:
    """:func:`ppr_matrix` of a stack (B, N, N) of adjacencies, as one batched LAPACK call."""
    return ppr_dense(torch.from_numpy(_check_stack(adjacencies)), alpha).numpy()


def ppr_dense(adjacencies: torch.Tensor, alpha: float = 0.2) -> torch.Tensor:
    """:func:`ppr_matrix` of a float64 stack (B, N, N) on any device (no input checks).

    ``I - (1 - a) T`` is symmetric positive definite (the eigenvalues of ``T`` lie in
    [-1, 1]), so its inverse comes from a Cholesky factorisation, which is exactly symmetric
    and half the work of an LU inverse. An isolated node's row of the system is a unit row, so
    its diffusion is exactly ``a`` at home and 0 elsewhere.
    """
    if not 0.0 < alpha <= 1.0:
        raise ArgumentValueError(f"alpha must be in (0, 1], got {alpha}")
    size = adjacencies.shape[-1]
    system = _transition(adjacencies) * (alpha - 1.0)
    system.diagonal(dim1=-2, dim2=-1).add_(1.0)
    factor = torch.linalg.cholesky(system)
    return torch.cholesky_inverse(factor).mul_(alpha).reshape(-1, size, size)


def heat_matrix(adjacency: np.ndarray, t: float = 5.0) -> np.ndarray:
    """Heat-kernel diffusion ``S = exp(t (A D^-1 - I))``, an exact matrix exponential.

    Parameters
    ----------
    adjacency : ndarray, shape (N, N)
        Symmetric adjacency without self loops.
    t : float
        Diffusion time, > 0 (MVGRL uses 5).

    Returns
    -------
    ndarray, shape (N, N)
        Column-stochastic diffusion matrix (each column of a non-isolated node sums to 1;
        an isolated node keeps ``exp(-t)`` at home).
    """
    return heat_stack(_as_stack(adjacency), t)[0]


def heat_stack(adjacencies: np.ndarray, t: float = 5.0) -> np.ndarray:
    """:func:`heat_matrix` of a stack (B, N, N) of adjacencies, as one batched call."""
    return heat_dense(torch.from_numpy(_check_stack(adjacencies)), t).numpy()


def heat_dense(adjacencies: torch.Tensor, t: float = 5.0) -> torch.Tensor:
    """:func:`heat_matrix` of a float64 stack (B, N, N) on any device (no input checks).

    The column of an isolated node in ``A D^-1`` is 0, so its row and column of the exponent
    are ``-t`` on the diagonal only and stay exactly so in the exponential.
    """
    if not t > 0.0:
        raise ArgumentValueError(f"diffusion time t must be positive, got {t}")
    degree = adjacencies.sum(dim=-2)
    inverse = torch.where(degree > 0, 1.0 / degree.clamp(min=1e-300), 0.0)
    exponent = adjacencies * (t * inverse)[..., None, :]
    exponent.diagonal(dim1=-2, dim2=-1).sub_(t)
    return torch.linalg.matrix_exp(exponent)


def top_k_mask(matrices: np.ndarray, k: int) -> np.ndarray:
    """Boolean mask of the ``k`` largest entries of each row of (N, N) or (B, N, N) matrices.

    Among tied entries at the k-th place, which ones are kept is unspecified (but the same for
    equal inputs).
    """
    if k < 1:
        raise ArgumentValueError(f"top-k sparsification needs k >= 1, got {k}")
    matrices = np.asarray(matrices, dtype=np.float64)
    if k >= matrices.shape[-1]:
        return np.ones(matrices.shape, dtype=bool)
    keep = torch.topk(torch.from_numpy(matrices), k, dim=-1, sorted=False).indices
    mask = torch.zeros(matrices.shape, dtype=torch.bool)
    return mask.scatter_(-1, keep, True).numpy()


def top_k_sparsify(matrix: np.ndarray, k: int) -> np.ndarray:
    """Keep the ``k`` largest entries of each row (as :func:`top_k_mask`), zero the rest."""
    matrix = np.asarray(matrix, dtype=np.float64)
    return np.where(top_k_mask(matrix, k), matrix, 0.0)


def threshold_sparsify(matrix: np.ndarray, eps: float) -> np.ndarray:
    """Zero every entry below ``eps`` (entries >= eps are kept)."""
    if not eps > 0.0:
        raise ArgumentValueError(f"threshold eps must be positive, got {eps}")
    matrix = np.asarray(matrix, dtype=np.float64)
    return np.where(matrix >= eps, matrix, 0.0)


def top_k_edges(matrix: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Weighted edges of the ``k`` largest entries of each row, as :func:`sparse_edges` of
    :func:`top_k_sparsify` gives them, without building the sparsified dense matrix."""
    matrix = np.asarray(matrix, dtype=np.float64)
    return stack_edges(matrix[None], top_k_mask(matrix[None], k))[0]


def sparse_edges(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weighted edges of a diffusion matrix in PyG's message direction.

    Entry ``S[i, j]`` is what node ``i`` receives from node ``j``, so it becomes the edge
    ``j -> i``: ``edge_index[0] = j`` (source), ``edge_index[1] = i`` (target), sorted by
    (source, target).

    Returns
    -------
    edge_index : ndarray int64, shape (2, E)
    edge_weight : ndarray float32, shape (E,)
    """
    matrix = np.asarray(matrix, dtype=np.float64)
    return stack_edges(matrix[None], np.ones(matrix[None].shape, dtype=bool))[0]


def stack_edges(matrices: np.ndarray, kept: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`sparse_edges` of each matrix of a stack (B, N, N), restricted to ``kept``.

    Parameters
    ----------
    matrices : ndarray, shape (B, N, N)
    kept : ndarray bool, shape (B, N, N)
        Entries to turn into edges; zero entries are never edges.

    Returns
    -------
    list of B (edge_index (2, E_b) int64, edge_weight (E_b,) float32), sorted by
    (source, target).
    """
    if matrices.shape != kept.shape or matrices.ndim != 3:
        raise ArgumentValueError(
            f"matrices and kept must be equal-shaped (B, N, N) stacks, got "
            f"{matrices.shape} and {kept.shape}"
        )
    kept = kept & (matrices != 0)
    # Entry (b, target i, source j) is edge j -> i; scanning the transposed mask in C order
    # gives every graph's edges already sorted by (source, target).
    graph, source, target = np.nonzero(kept.transpose(0, 2, 1))
    weights = matrices[graph, target, source].astype(np.float32)
    edge_index = np.stack([source, target]).astype(np.int64)
    bounds = np.cumsum(kept.sum(axis=(1, 2)))[:-1]
    return list(zip(np.split(edge_index, bounds, axis=1), np.split(weights, bounds), strict=True))
