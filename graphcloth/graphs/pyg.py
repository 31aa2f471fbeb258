"""Lossless conversion between garment graphs and PyTorch Geometric ``Data``.

``Data`` fields:

- ``pos`` float32 ``(N, 2)``: node positions (x, y) in pixels;
- ``x`` float32 ``(N, 2)``: positions divided by the image width and height;
- ``edge_index`` long ``(2, 2E)``: both directions, sorted; ``edge_attr`` float32 ``(2E, 1)``:
  edge lengths in pixels, as :class:`torch_geometric.transforms.Distance` stores distances
  (without its normalisation). There is no ``edge_weight``: in PyG that name is a propagation
  weight (a GCN's ``A`` entries), which a length is not; views that propagate set their own.
  PyG transforms that read ``edge_attr`` as weights (``GDC``) weight by length: delete
  ``edge_attr`` first for the unweighted graph;
- ``node_kind`` long ``(N,)``: :class:`~planners.task.schema.NodeKind` codes;
- ``image_size`` long ``(1, 2)``: ``[[W, H]]``; ``graph_kind`` and ``category``: strings;
- ``path_points`` int64 ``(P, 2)`` and ``path_sizes`` int64 ``(E,)`` (skeleton graphs only): the
  pixel paths (x, y) of the undirected edges ``(u, v)``, ``u < v``, in the order those pairs
  appear in ``edge_index``, joined one after the other, and the number of points of each.
  Plain tensors that PyG concatenates without an increment, so a ``Batch`` joins and splits
  them as they are (and a transform maps them with a few tensor operations). A path of size
  ``s <= 0`` is a straight one stored by its ends, its ``-s`` points left in ``path_points``
  unread (a node perturbation leaves moved edges so, negating their sizes; see
  :mod:`graphcloth.augment.edges`); :func:`from_pyg` draws it;
- ``path_mirror`` bool ``(1, 2)`` (skeleton graphs only), all False: which axes of the stored
  path points are mirrored in the image (a flip toggles them instead of moving the points,
  :mod:`graphcloth.augment.edges`). Written here too, so that a graph as converted and a
  flipped one have the same attributes and collate into one ``Batch``.

Positions and lengths are multiples of 1/256 px, so float32 holds them exactly and
``from_pyg(to_pyg(g))`` equals ``g``.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.graphs.attributes import GraphError, node_positions
from planners.task.checks import check_graph as check_planner_graph
from planners.task.plan import PlanError
from planners.task.schema import (
    CATEGORY,
    IMAGE_SIZE,
    KIND,
    LENGTH,
    PATH,
    POS,
    GraphKind,
    NodeKind,
)
from robots.checks import ArgumentTypeError

__all__ = ["from_pyg", "to_pyg"]

_KINDS = list(NodeKind)


def to_pyg(graph: nx.Graph) -> Data:
    """Convert a garment graph to a PyTorch Geometric ``Data`` (fields in the module docstring).

    Raises
    ------
    TypeError
        ``graph`` is not a networkx graph.
    GraphError
        ``graph`` lacks what the conversion reads: nodes ``0..N-1`` with a finite ``pos`` and
        a known ``kind``, ``image_size``, ``kind``, edge ``length`` (and ``path`` on skeletons).
        (:func:`graphcloth.graphs.check_graph` checks the whole schema; it costs about as much
        as the conversion, so training data is not checked twice.)
    """
    if isinstance(graph, nx.Graph) and graph.number_of_nodes() == 0:
        raise GraphError("cannot convert an empty graph")
    try:
        check_planner_graph(graph, "graph")
        return _to_pyg(graph)
    except PlanError as error:
        raise GraphError(str(error)) from error
    except (KeyError, ValueError) as error:
        raise GraphError(f"graph lacks or has a bad attribute: {error!r}") from error


def _to_pyg(graph: nx.Graph) -> Data:
    n_nodes = graph.number_of_nodes()
    width, height = graph.graph[IMAGE_SIZE]
    pos = node_positions(graph)
    pairs = sorted((min(u, v), max(u, v)) for u, v in graph.edges)
    directed = sorted(pairs + [(v, u) for u, v in pairs])
    edge_index = torch.tensor(directed, dtype=torch.long).reshape(-1, 2).t().contiguous()
    lengths = [graph.edges[u, v][LENGTH] for u, v in directed]
    data = Data(
        pos=torch.tensor(pos, dtype=torch.float32),
        x=torch.tensor(pos / np.array([width, height], np.float64), dtype=torch.float32),
        edge_index=edge_index,
        edge_attr=torch.tensor(lengths, dtype=torch.float32).reshape(-1, 1),
        node_kind=torch.tensor(
            [NodeKind(graph.nodes[n][KIND]).code for n in range(n_nodes)], dtype=torch.long
        ),
        image_size=torch.tensor([[width, height]], dtype=torch.long),
        graph_kind=graph.graph[KIND],
        category=graph.graph.get(CATEGORY),
        num_nodes=n_nodes,
    )
    if graph.graph[KIND] == GraphKind.SKELETON:
        undirected = [(u, v) for u, v in directed if u < v]
        paths = [
            np.asarray(graph.edges[u, v][PATH], np.int64).reshape(-1, 2) for u, v in undirected
        ]
        joined = np.concatenate(paths) if paths else np.zeros((0, 2), np.int64)
        data.path_points = torch.from_numpy(joined)
        data.path_sizes = torch.tensor([len(path) for path in paths], dtype=torch.long)
        data.path_mirror = torch.zeros(1, 2, dtype=torch.bool)
    return data


def from_pyg(data: Data) -> nx.Graph:
    """Convert a ``Data`` made by :func:`to_pyg` (or following its fields) back to a graph.

    Raises
    ------
    TypeError
        ``data`` is not a ``Data`` or lacks one of the fields :func:`to_pyg` writes.
    """
    missing = [
        field
        for field in ("pos", "edge_index", "node_kind", "image_size", "graph_kind")
        if getattr(data, field, None) is None
    ]
    if not isinstance(data, Data) or missing:
        raise ArgumentTypeError(
            f"data must be a torch_geometric Data with the fields of to_pyg; missing {missing}"
        )
    width, height = (int(v) for v in data.image_size.reshape(-1)[:2])
    graph = nx.Graph(
        **{
            KIND: data.graph_kind,
            IMAGE_SIZE: (width, height),
            CATEGORY: getattr(data, "category", None),
        }
    )
    pos = data.pos.double().numpy()
    kinds = data.node_kind.tolist()
    for n in range(int(data.num_nodes)):
        graph.add_node(
            n, **{POS: (float(pos[n, 0]), float(pos[n, 1])), KIND: _KINDS[kinds[n]].value}
        )
    source, target = data.edge_index.tolist()
    lengths = _edge_lengths(data)
    paths = iter(_paths(data))
    for u, v, length in zip(source, target, lengths, strict=True):
        if u >= v:
            continue
        attributes = {LENGTH: float(length)}
        if data.graph_kind == GraphKind.SKELETON:
            attributes[PATH] = np.asarray(next(paths)).tolist()
        graph.add_edge(u, v, **attributes)
    return graph


def _paths(data: Data) -> list[np.ndarray]:
    """The edge paths of ``data`` split into one (K, 2) array per undirected edge (none if the
    graph has no ``path_points``)."""
    points, sizes = data.get("path_points"), data.get("path_sizes")
    if points is None:
        return []
    if sizes is None or int(sizes.abs().sum()) != len(points):
        raise GraphError("path_sizes must give the number of points of every path in path_points")
    mirror = data.get("path_mirror")
    if bool((sizes <= 0).any()) or (mirror is not None and bool(mirror.any())):
        # Straight paths stored by their ends (a node perturbation's), drawn from the nodes,
        # and points stored mirrored (a flip's flags), read in the image.
        # Imported here: the augmentation layer defines them, and importing it loads numba.
        from graphcloth.augment.edges import drawn_paths

        points, sizes = drawn_paths(data)
    return np.split(points.numpy(), np.cumsum(sizes.numpy())[:-1])


def _edge_lengths(data: Data) -> list[float]:
    """Edge lengths (pixels) from ``edge_attr`` ``(2E, 1)``, one per ``edge_index`` column."""
    edge_attr = data.get("edge_attr")
    n_edges = data.edge_index.shape[1]
    if edge_attr is None or tuple(edge_attr.shape) != (n_edges, 1):
        shape = None if edge_attr is None else tuple(edge_attr.shape)
        raise GraphError(
            f"edge_attr must hold the edge lengths with shape ({n_edges}, 1), got {shape}"
        )
    return edge_attr[:, 0].double().tolist()
