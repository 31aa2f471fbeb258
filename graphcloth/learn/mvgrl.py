"""MVGRL for graph-level representations (Hassani & Khasahmadi, 2020), sparsely batched."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from graphcloth.learn.gcn import GCNStack, ProjectionMLP
from graphcloth.learn.losses import symmetric_local_global_jsd
from graphcloth.learn.views import PairBatch


@dataclass(frozen=True)
class ViewOutputs:
    """Projected node (N, H) and graph (B, H) representations of both views."""

    nodes_a: torch.Tensor
    graphs_a: torch.Tensor
    nodes_b: torch.Tensor
    graphs_b: torch.Tensor


class MVGRL(nn.Module):
    """Two GCN stacks (view a: adjacency, view b: structure-augmented) with shared projections.

    The node projection is applied to each view's last-layer node representations, the graph
    projection to the concatenated per-layer sum readouts. The graph embedding is the sum of
    both views' projected graph representations.

    Parameters
    ----------
    in_features : int
        Node feature width (2 for normalised positions).
    hidden : int
        Width of every GCN layer and of the projections.
    num_layers : int
        GCN layers per view.

    Inputs are :class:`~graphcloth.learn.views.PairBatch` batches of view pairs.
    """

    def __init__(self, in_features: int, hidden: int = 64, num_layers: int = 3) -> None:
        super().__init__()
        self.encoder_a = GCNStack(in_features, hidden, num_layers)
        self.encoder_b = GCNStack(in_features, hidden, num_layers)
        self.node_projection = ProjectionMLP(hidden, hidden)
        self.graph_projection = ProjectionMLP(num_layers * hidden, hidden)

    def forward(self, pairs: PairBatch) -> ViewOutputs:
        num_graphs = int(pairs.num_graphs)
        nodes_a, graphs_a = self.encoder_a(pairs.x_a, pairs.propagation_a, pairs.batch, num_graphs)
        nodes_b, graphs_b = self.encoder_b(pairs.x_b, pairs.propagation_b, pairs.batch, num_graphs)
        return ViewOutputs(
            nodes_a=self.node_projection(nodes_a),
            graphs_a=self.graph_projection(graphs_a),
            nodes_b=self.node_projection(nodes_b),
            graphs_b=self.graph_projection(graphs_b),
        )

    def loss(self, pairs: PairBatch) -> torch.Tensor:
        """Symmetric local-global JSD loss of a batch of view pairs."""
        out = self(pairs)
        return symmetric_local_global_jsd(
            out.nodes_a, out.graphs_a, out.nodes_b, out.graphs_b, pairs.batch
        )

    @torch.no_grad()
    def embed(self, pairs: PairBatch) -> torch.Tensor:
        """Graph embeddings (B, hidden): sum of both views' projected graph representations."""
        out = self(pairs)
        return out.graphs_a + out.graphs_b
