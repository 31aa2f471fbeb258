"""Block-diagonal sparse propagation matrices for batches of graphs, without padding.

Each graph's propagation matrix ``S`` (and its transpose, for the backward pass) is stored once
in CSR form. A batch's matrix is the block diagonal of its graphs' matrices; since every block
is already in CSR order, batching is a concatenation with offsets, with no sorting or
coalescing per batch.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch


@dataclass(frozen=True)
class CSRBlock:
    """One graph's (N, N) matrix in CSR form: row pointers (N + 1,), columns and values (E,)."""

    row_pointers: torch.Tensor
    columns: torch.Tensor
    values: torch.Tensor

    @property
    def num_rows(self) -> int:
        return len(self.row_pointers) - 1


def csr_block(
    rows: torch.Tensor, columns: torch.Tensor, values: torch.Tensor, size: int
) -> CSRBlock:
    """CSR form of the (size, size) matrix with entries ``values`` at ``(rows, columns)``."""
    order = torch.from_numpy(np.lexsort((columns.numpy(), rows.numpy())))
    counts = torch.bincount(rows, minlength=size)
    pointers = torch.cat([torch.zeros(1, dtype=torch.long), counts.cumsum(0)])
    return CSRBlock(pointers, columns[order].long(), values[order].to(torch.float32))


def propagation_blocks(
    edge_index: torch.Tensor, edge_weight: torch.Tensor, num_nodes: int
) -> tuple[CSRBlock, CSRBlock]:
    """``S`` with ``S[i, j] = w(j -> i)`` for the edges ``j -> i``, and ``S^T``, as CSR blocks."""
    source, target = edge_index
    return (
        csr_block(target, source, edge_weight, num_nodes),
        csr_block(source, target, edge_weight, num_nodes),
    )


def block_diagonal(blocks: Sequence[CSRBlock]) -> torch.Tensor:
    """Sparse CSR tensor of the block-diagonal matrix of ``blocks``."""
    node_offsets = np.cumsum([0] + [b.num_rows for b in blocks])
    edge_offsets = np.cumsum([0] + [len(b.columns) for b in blocks])
    pointers = torch.cat(
        [b.row_pointers[:-1] + int(e) for b, e in zip(blocks, edge_offsets, strict=False)]
        + [torch.tensor([int(edge_offsets[-1])])]
    )
    columns = torch.cat([b.columns + int(n) for b, n in zip(blocks, node_offsets, strict=False)])
    values = torch.cat([b.values for b in blocks])
    size = int(node_offsets[-1])
    return torch.sparse_csr_tensor(pointers, columns, values, (size, size), check_invariants=False)


class _SparseProduct(torch.autograd.Function):
    """``S @ x`` whose backward uses a stored ``S^T`` (no transpose per step)."""

    @staticmethod
    def forward(ctx, matrix: torch.Tensor, transpose: torch.Tensor, x: torch.Tensor):
        ctx.transpose = transpose
        return matrix @ x

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        return None, None, ctx.transpose @ grad


@dataclass(frozen=True)
class Propagation:
    """A batch's block-diagonal propagation matrix and its transpose (CSR)."""

    matrix: torch.Tensor
    transpose: torch.Tensor

    @classmethod
    def of_blocks(cls, pairs: Sequence[tuple[CSRBlock, CSRBlock]]) -> Propagation:
        return cls(block_diagonal([p[0] for p in pairs]), block_diagonal([p[1] for p in pairs]))

    def to(self, device: torch.device | str) -> Propagation:
        """The matrices on ``device``."""
        return Propagation(self.matrix.to(device), self.transpose.to(device))

    def __matmul__(self, x: torch.Tensor) -> torch.Tensor:
        return _SparseProduct.apply(self.matrix, self.transpose, x)

    def to_dense(self) -> torch.Tensor:
        return self.matrix.to_dense()
