"""Sparse GCN stack with per-layer sum readout, as in MVGRL's graph-level encoder."""

from __future__ import annotations

import torch
from torch import nn

from graphcloth.learn.sparse import Propagation
from robots.checks import ArgumentValueError


class GCNStack(nn.Module):
    """``num_layers`` GCN layers ``h <- PReLU(S (h W) + b)`` on one propagation matrix ``S``.

    Parameters
    ----------
    in_features, hidden : int
        Input and hidden widths.
    num_layers : int
        Number of layers (>= 1).

    ``forward`` returns the last layer's node representations (N, hidden) and the graph
    representation (B, num_layers * hidden): the sum readout of every layer, concatenated.
    Only real nodes are summed (graphs are batched sparsely, without padding).
    """

    def __init__(self, in_features: int, hidden: int, num_layers: int) -> None:
        super().__init__()
        if num_layers < 1:
            raise ArgumentValueError(f"num_layers must be >= 1, got {num_layers}")
        widths = [in_features] + [hidden] * num_layers
        self.linears = nn.ModuleList(
            nn.Linear(widths[i], widths[i + 1], bias=False) for i in range(num_layers)
        )
        self.biases = nn.ParameterList(nn.Parameter(torch.zeros(hidden)) for _ in range(num_layers))
        self.activations = nn.ModuleList(nn.PReLU() for _ in range(num_layers))
        for linear in self.linears:
            nn.init.xavier_uniform_(linear.weight)

    def forward(
        self,
        x: torch.Tensor,
        propagation: Propagation,
        batch: torch.Tensor,
        num_graphs: int,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        readouts = []
        h = x
        for linear, bias, activation in zip(
            self.linears, self.biases, self.activations, strict=True
        ):
            h = activation(propagation @ linear(h) + bias)
            pooled = torch.zeros(num_graphs, h.shape[1], dtype=h.dtype, device=h.device)
            readouts.append(pooled.index_add_(0, batch, h))
        return h, torch.cat(readouts, dim=1)


class ProjectionMLP(nn.Module):
    """Three PReLU layers plus a linear shortcut (MVGRL's node and graph projection heads)."""

    def __init__(self, in_features: int, out_features: int) -> None:
        super().__init__()
        self.layers = nn.Sequential(
            nn.Linear(in_features, out_features),
            nn.PReLU(),
            nn.Linear(out_features, out_features),
            nn.PReLU(),
            nn.Linear(out_features, out_features),
            nn.PReLU(),
        )
        self.shortcut = nn.Linear(in_features, out_features)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.layers(x) + self.shortcut(x)
