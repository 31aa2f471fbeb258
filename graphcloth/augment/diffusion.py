"""Exact graph diffusion matrices (personalised PageRank, heat kernel) and their sparsification.

Plain numpy functions on a dense adjacency matrix, for users outside PyTorch Geometric. Both
diffusions use the symmetric form ``T = D^-1/2 A D^-1/2``: PPR is an exact (LAPACK) inverse, the
heat kernel an exact matrix exponential through the eigendecomposition of ``T`` (not a truncated
series).
Isolated nodes (degree 0) have a zero row and column in ``T`` (as in PyG's GCN normalisation);
they are set aside before the eigendecomposition so that no rounding noise links them to others.
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np
import torch


def adjacency_matrix(edge_index: np.ndarray, num_nodes: int) -> np.ndarray:
    """Dense symmetric 0/1 adjacency (num_nodes, num_nodes) from a (2, E) edge list.

    The node count is given explicitly so that isolated nodes are kept. Self loops are dropped.
    """
    if num_nodes <= 0:
        raise ValueError(f"graph is empty: num_nodes must be positive, got {num_nodes}")
    edge_index = np.asarray(edge_index, dtype=np.int64).reshape(2, -1)
    if edge_index.size and (edge_index.min() < 0 or edge_index.max() >= num_nodes):
        raise ValueError(f"edge_index refers to nodes outside 0..{num_nodes - 1}")
    adjacency = np.zeros((num_nodes, num_nodes), dtype=np.float64)
    adjacency[edge_index[0], edge_index[1]] = 1.0
    adjacency[edge_index[1], edge_index[0]] = 1.0
    np.fill_diagonal(adjacency, 0.0)
    return adjacency


def adjacency_of_graph(graph: nx.Graph) -> np.ndarray:
    """Dense 0/1 adjacency of a networkx graph, nodes in ``graph.nodes`` order."""
    if graph.number_of_nodes() == 0:
        raise ValueError("graph is empty (0 nodes)")
    adjacency = nx.to_numpy_array(graph, weight=None, dtype=np.float64)
    np.fill_diagonal(adjacency, 0.0)
    return adjacency


def _check_adjacency(adjacency: np.ndarray) -> np.ndarray:
    adjacency = np.asarray(adjacency, dtype=np.float64)
    if adjacency.ndim != 2 or adjacency.shape[0] != adjacency.shape[1]:
        raise ValueError(f"adjacency must be square (N, N), got shape {adjacency.shape}")
    if adjacency.shape[0] == 0:
        raise ValueError("graph is empty (0 nodes)")
    if np.abs(adjacency - adjacency.T).max() > 1e-12 * max(1.0, np.abs(adjacency).max()):
        raise ValueError("adjacency must be symmetric (an undirected graph)")
    return adjacency


def _symmetric_spectrum(adjacency: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenpairs of ``D^-1/2 A D^-1/2`` and the degree vector (all degrees > 0)."""
    degree = adjacency.sum(axis=1)
    inv_sqrt = 1.0 / np.sqrt(degree)
    transition = inv_sqrt[:, None] * adjacency * inv_sqrt[None, :]
    eigenvalues, eigenvectors = (t.numpy() for t in torch.linalg.eigh(torch.from_numpy(transition)))
    return eigenvalues, eigenvectors, degree


def _with_isolated(adjacency: np.ndarray, connected_part, isolated_value: float) -> np.ndarray:
    """Diffusion over the nodes with edges; an isolated node keeps ``isolated_value`` at home."""
    linked = adjacency.sum(axis=1) > 0
    result = np.zeros_like(adjacency)
    np.fill_diagonal(result, isolated_value)
    if linked.any():
        result[np.ix_(linked, linked)] = connected_part(adjacency[np.ix_(linked, linked)])
    return result


def _transition(adjacency: np.ndarray) -> np.ndarray:
    """``D^-1/2 A D^-1/2`` of one (N, N) or a stack (B, N, N) of adjacencies without isolated
    nodes."""
    inv_sqrt = 1.0 / np.sqrt(adjacency.sum(axis=-1))
    return inv_sqrt[..., :, None] * adjacency * inv_sqrt[..., None, :]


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
    return ppr_matrices([adjacency], alpha)[0]


def ppr_matrices(adjacencies: Sequence[np.ndarray], alpha: float = 0.2) -> list[np.ndarray]:
    """:func:`ppr_matrix` of many graphs; graphs of equal size are inverted as one stack."""
    if not 0.0 < alpha <= 1.0:
        raise ValueError(f"alpha must be in (0, 1], got {alpha}")
    checked = [_check_adjacency(a) for a in adjacencies]
    results: list[np.ndarray | None] = [None] * len(checked)
    by_size: dict[int, list[int]] = {}
    for index, adjacency in enumerate(checked):
        if np.all(adjacency.sum(axis=1) > 0):
            by_size.setdefault(adjacency.shape[0], []).append(index)
        else:
            results[index] = _with_isolated(
                adjacency, lambda linked: ppr_matrices([linked], alpha)[0], alpha
            )
    for size, members in by_size.items():
        stack = np.stack([checked[i] for i in members])
        system = np.eye(size) - (1.0 - alpha) * _transition(stack)
        # torch's LAPACK call follows torch.set_num_threads, numpy's BLAS pool does not.
        inverses = alpha * torch.linalg.inv(torch.from_numpy(system)).numpy()
        for slot, index in enumerate(members):
            # The exact inverse is symmetric; averaging removes rounding asymmetry.
            results[index] = 0.5 * (inverses[slot] + inverses[slot].T)
    return results


def heat_matrix(adjacency: np.ndarray, t: float = 5.0) -> np.ndarray:
    """Heat-kernel diffusion ``S = exp(t (A D^-1 - I))``, an exact matrix exponential.

    ``A D^-1`` is similar to ``D^-1/2 A D^-1/2``, so
    ``S = D^1/2 U exp(t (L - 1)) U^T D^-1/2`` with the symmetric eigenpairs ``(L, U)``.

    Parameters
    ----------
    adjacency : ndarray, shape (N, N)
        Symmetric adjacency without self loops.
    t : float
        Diffusion time, > 0 (MVGRL uses 5).

    Returns
    -------
    ndarray, shape (N, N)
        Column-stochastic diffusion matrix (each column of a non-isolated node sums to 1).
    """
    if not t > 0.0:
        raise ValueError(f"diffusion time t must be positive, got {t}")
    adjacency = _check_adjacency(adjacency)

    def connected_part(linked: np.ndarray) -> np.ndarray:
        eigenvalues, eigenvectors, degree = _symmetric_spectrum(linked)
        sqrt_degree = np.sqrt(degree)
        vectors = torch.from_numpy(eigenvectors)
        kernel = ((vectors * torch.from_numpy(np.exp(t * (eigenvalues - 1.0)))) @ vectors.T).numpy()
        return sqrt_degree[:, None] * kernel / sqrt_degree[None, :]

    return _with_isolated(adjacency, connected_part, float(np.exp(-t)))


def top_k_sparsify(matrix: np.ndarray, k: int) -> np.ndarray:
    """Keep the ``k`` largest entries of each row (ties broken by column order), zero the rest."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if k < 1:
        raise ValueError(f"top-k sparsification needs k >= 1, got {k}")
    if k >= matrix.shape[1]:
        return matrix.copy()
    keep = np.argpartition(-matrix, k - 1, axis=1, kind="introselect")[:, :k]
    sparse = np.zeros_like(matrix)
    rows = np.arange(matrix.shape[0])[:, None]
    sparse[rows, keep] = matrix[rows, keep]
    return sparse


def threshold_sparsify(matrix: np.ndarray, eps: float) -> np.ndarray:
    """Zero every entry below ``eps`` (entries >= eps are kept)."""
    if not eps > 0.0:
        raise ValueError(f"threshold eps must be positive, got {eps}")
    matrix = np.asarray(matrix, dtype=np.float64)
    return np.where(matrix >= eps, matrix, 0.0)


def top_k_edges(matrix: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Weighted edges of the ``k`` largest entries of each row, as :func:`sparse_edges` of
    :func:`top_k_sparsify` gives them, without building the sparsified dense matrix."""
    if k < 1:
        raise ValueError(f"top-k sparsification needs k >= 1, got {k}")
    size = matrix.shape[1]
    if k >= size:
        return sparse_edges(matrix)
    columns = np.argpartition(-matrix, k - 1, axis=1)[:, :k].ravel()
    rows = np.repeat(np.arange(matrix.shape[0]), k)
    weights = matrix[rows, columns]
    keep = weights != 0
    rows, columns, weights = rows[keep], columns[keep], weights[keep]
    order = np.lexsort((rows, columns))
    edge_index = np.stack([columns[order], rows[order]]).astype(np.int64)
    return edge_index, weights[order].astype(np.float32)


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
    target, source = np.nonzero(matrix)
    order = np.lexsort((target, source))
    edge_index = np.stack([source[order], target[order]]).astype(np.int64)
    return edge_index, matrix[target[order], source[order]].astype(np.float32)
