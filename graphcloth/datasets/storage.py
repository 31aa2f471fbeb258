"""Graph lists packed into plain tensors, so that caches load with torch weights_only."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from torch_geometric.data import Data

from robots.checks import ArgumentValueError


def _offsets(counts: Sequence[int]) -> torch.Tensor:
    return torch.from_numpy(np.concatenate([[0], np.cumsum(counts)]).astype(np.int64))


def pack_graphs(graphs: Sequence[Data]) -> dict[str, object]:
    """Concatenate garment graphs (the :mod:`graphcloth.graphs.pyg` fields) into flat tensors.

    A flipped graph's paths (a ``path_mirror`` flag set) are stored drawn, as pixels of its
    image: the packed form has no mirror flags, so :func:`unpack_graphs` gives every graph
    with paths all-False flags, as :func:`graphcloth.graphs.to_pyg` does. The packed form has
    no unread points either: a straight path (size ``<= 0``,
    :mod:`graphcloth.augment.edges`) is stored with size 0 and no points
    (:func:`graphcloth.augment.edges.compact_paths`).
    """
    if len(graphs) == 0:
        raise ArgumentValueError("no graphs to pack")
    flipped = [g.get("path_mirror") is not None and bool(g.path_mirror.any()) for g in graphs]
    if any(flipped):
        # Imported here, as graphs.pyg does: the augmentation layer loads numba.
        from graphcloth.augment.edges import draw_paths

        graphs = [draw_paths(g) if f else g for g, f in zip(graphs, flipped, strict=True)]
    has_paths = [g.get("path_points") is not None for g in graphs]
    no_paths = (torch.zeros((0, 2), dtype=torch.long), torch.zeros(0, dtype=torch.long))
    paths = [_compact(g) if has else no_paths for g, has in zip(graphs, has_paths, strict=True)]
    sizes = [path_sizes for _, path_sizes in paths]
    return {
        "pos": torch.cat([g.pos for g in graphs]),
        "x": torch.cat([g.x for g in graphs]),
        "node_kind": torch.cat([g.node_kind for g in graphs]),
        "node_ptr": _offsets([int(g.num_nodes) for g in graphs]),
        "edge_index": torch.cat([g.edge_index for g in graphs], dim=1),
        "edge_attr": torch.cat([g.edge_attr for g in graphs]),
        "edge_ptr": _offsets([g.edge_index.shape[1] for g in graphs]),
        "image_size": torch.cat([g.image_size.reshape(1, 2) for g in graphs]),
        "graph_kind": [str(g.graph_kind) for g in graphs],
        "category": [g.category for g in graphs],
        "has_paths": torch.tensor(has_paths),
        "path_points": torch.cat([points for points, _ in paths]),
        "path_ptr": _offsets(torch.cat(sizes).tolist()),
        "path_graph_ptr": _offsets([len(s) for s in sizes]),
    }


def _compact(graph: Data) -> tuple[torch.Tensor, torch.Tensor]:
    """The edge paths ``(points, sizes)`` of ``graph`` without unread points."""
    # Imported here, as graphs.pyg does: the augmentation layer loads numba.
    from graphcloth.augment.edges import compact_paths

    return compact_paths(graph.path_points, graph.path_sizes)


def unpack_graphs(packed: dict[str, object]) -> list[Data]:
    """Inverse of :func:`pack_graphs`."""
    node_ptr, edge_ptr = packed["node_ptr"].tolist(), packed["edge_ptr"].tolist()
    path_ptr, path_graph_ptr = packed["path_ptr"], packed["path_graph_ptr"].tolist()
    points = packed["path_points"]
    graphs = []
    for i in range(len(node_ptr) - 1):
        n0, n1, e0, e1 = node_ptr[i], node_ptr[i + 1], edge_ptr[i], edge_ptr[i + 1]
        data = Data(
            x=packed["x"][n0:n1].clone(),
            edge_index=packed["edge_index"][:, e0:e1].clone(),
            pos=packed["pos"][n0:n1].clone(),
            edge_attr=packed["edge_attr"][e0:e1].clone(),
            node_kind=packed["node_kind"][n0:n1].clone(),
            image_size=packed["image_size"][i : i + 1].clone(),
            graph_kind=packed["graph_kind"][i],
            category=packed["category"][i],
            num_nodes=n1 - n0,
        )
        if bool(packed["has_paths"][i]):
            first, last = path_graph_ptr[i], path_graph_ptr[i + 1]
            data.path_points = points[int(path_ptr[first]) : int(path_ptr[last])].clone()
            data.path_sizes = path_ptr[first + 1 : last + 1] - path_ptr[first:last]
            data.path_mirror = torch.zeros(1, 2, dtype=torch.bool)
        graphs.append(data)
    return graphs
