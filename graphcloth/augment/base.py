"""Shared base for graph transforms: one code path for a ``Data`` and a ``Batch``.

Every transform works on the tensors of a whole batch at once. Nodes are told apart by
``batch`` (graph of each node) and ``ptr`` (first node of each graph); a lone ``Data`` is a
batch of one graph. As in PyG, calling a transform shallow-copies its input; changed attributes
are new tensors, so the caller's object is never modified.

A transform also takes ``where``, a (B,) bool mask of the graphs it acts on (the others pass
through unchanged, as :class:`~graphcloth.augment.compose.RandomChoice` needs). Whatever the
mask, the output's *set* of attributes is the same for every graph: an attribute a transform
drops is dropped for all graphs and one it writes is filled for the graphs it leaves alone, so
that any composition collates.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Iterable

import numpy as np
import torch
from torch_geometric.data import Batch, Data
from torch_geometric.transforms import BaseTransform

from graphcloth.augment.shallow import shallow_copy
from robots.checks import ArgumentTypeError, ArgumentValueError

#: Value of ``data.structure`` for a graph that keeps the garment's own edges.
OWN_EDGES = "none"


class BatchTransform(BaseTransform):
    """A transform applied to every graph of a ``Data`` or ``Batch`` at once.

    Subclasses implement ``_apply(data, where)``: ``data`` is a private shallow copy (replace
    its attributes, never write into its tensors) and ``where`` the (B,) bool mask of the
    graphs to transform, or None for all of them (the common case, kept cheap).
    """

    def __call__(self, data: Data) -> Data:
        """The transform of a shallow copy of ``data`` (as PyG's ``BaseTransform.__call__``;
        :func:`graphcloth.augment.shallow.shallow_copy`, a batch's slice tables its own)."""
        copied = shallow_copy(data)
        if Batch in type(copied).__mro__:
            return self._apply(copied, None)
        return self.forward(copied)

    def forward(self, data: Data) -> Data:
        # ``data`` is a shallow copy (made by __call__, or by PyG's BaseTransform.__call__).
        # A Batch first: it is a Data, and PyG's isinstance checks are some 0.2 us each.
        if isinstance(data, Batch):
            # A batch's empty graphs are refused by the transforms they would break
            # (diffusion).
            return self._apply(own_slices(data), None)
        if not isinstance(data, Data):
            raise ArgumentTypeError(
                f"expected a torch_geometric Data or Batch, got {type(data).__name__}"
            )
        require_nodes(data)
        return self._apply(data, None)

    @abstractmethod
    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        """Transform the graphs ``where`` (None: all) of ``data`` (a private shallow copy)."""


def attrs(data: Data) -> dict:
    """The attributes of ``data`` (a ``Data`` or a ``Batch``) as PyG stores them, to read.

    This is the store's own dict (PyG's ``data._store._mapping``, the dict that
    ``Data.to_dict`` copies): one lookup per key, where ``data.get(key)`` and ``data.key`` go
    through 6 and 12 interpreter-level calls. A transform reads it 5-10 times per call, so the
    copy ``to_dict`` makes would cost 5 % of a batched flip and 14 % of a perturbation;
    ``tests/test_augment_batches.py`` checks that it holds what ``to_dict`` returns. Never
    write into it: set attributes through ``data[key] = value``, which keeps PyG's caches
    right.
    """
    return data._store._mapping


def every_graph(data: Data, where: torch.Tensor | None) -> torch.Tensor:
    """``where`` as a (B,) bool mask (None: all graphs)."""
    if where is not None:
        return where
    num_graphs = attrs(data)["ptr"].shape[0] - 1 if isinstance(data, Batch) else 1
    return torch.ones(num_graphs, dtype=torch.bool, device=device_of(data))


def own_slices(data: Data) -> Data:
    """``data`` with its own copy of a batch's slice tables (a shallow copy shares them)."""
    if isinstance(data, Batch):
        tables = data._store.__dict__
        tables["_slice_dict"] = dict(tables["_slice_dict"])
        tables["_inc_dict"] = dict(tables["_inc_dict"])
    return data


def slice_tables(data: Batch) -> tuple[dict, dict]:
    """A batch's slice and increment tables (``batch._slice_dict``, ``batch._inc_dict``), to
    read and to write.

    PyG keeps them in the store's ``__dict__``; ``batch._slice_dict`` reaches them through
    ``Data.__getattr__``, about 1 us a read, and a transform reads them several times a call.
    ``tests/test_augment_batches.py`` checks that both give the same dicts.
    """
    tables = data._store.__dict__
    return tables["_slice_dict"], tables["_inc_dict"]


def device_of(data: Data) -> torch.device:
    """The device of the graph's tensors (its positions, else its edges)."""
    for key in ("pos", "x", "edge_index"):
        value = attrs(data).get(key)
        if isinstance(value, torch.Tensor):
            return value.device
    return torch.device("cpu")


def require_graphs(data: Data) -> int:
    """Number of graphs B of ``data`` (1 for a ``Data``), each checked to have nodes.

    Raises
    ------
    ValueError
        If a graph has no explicit node count or no nodes.
    """
    if isinstance(data, Batch):
        if bool((data.ptr[1:] == data.ptr[:-1]).any()):
            raise ArgumentValueError("a graph of the batch is empty (0 nodes)")
        return int(data.num_graphs)
    require_nodes(data)
    return 1


def require_nodes(data: Data) -> int:
    """Number of nodes of ``data``, read from ``num_nodes`` and never from ``edge_index``.

    Raises
    ------
    ValueError
        If the graph has no explicit node count or no nodes.
    """
    if "num_nodes" not in data and data.get("pos") is None and data.get("x") is None:
        raise ArgumentValueError("graph has no num_nodes, pos or x: its node count is unknown")
    num_nodes = int(data.num_nodes)
    if num_nodes == 0:
        raise ArgumentValueError("graph is empty (0 nodes)")
    return num_nodes


def node_graph(data: Data) -> tuple[torch.Tensor, torch.Tensor]:
    """``batch`` (N,): the graph of every node, and ``ptr`` (B + 1,): each graph's first node."""
    if isinstance(data, Batch):
        return attrs(data)["batch"], attrs(data)["ptr"]
    num_nodes = require_nodes(data)
    device = device_of(data)
    return (
        torch.zeros(num_nodes, dtype=torch.long, device=device),
        torch.tensor([0, num_nodes], dtype=torch.long, device=device),
    )


def graph_ids(data: Data) -> np.ndarray:
    """Id (B,) int64 of every graph, on the host: ``data.graph_id`` if set, else its index in
    the batch.

    The per-graph random draws depend on this id only (not on the batch), so a graph with a
    ``graph_id`` draws the same alone and in any batch; without one, a lone graph draws as the
    first graph of a batch.
    """
    ids = attrs(data).get("graph_id")
    num_graphs = attrs(data)["ptr"].shape[0] - 1 if isinstance(data, Batch) else 1
    if ids is None:
        return np.arange(num_graphs, dtype=np.int64)
    ids = (ids.cpu().numpy() if isinstance(ids, torch.Tensor) else np.asarray(ids)).reshape(-1)
    if len(ids) != num_graphs:
        raise ArgumentValueError(
            f"data.graph_id must hold one id per graph ({num_graphs}), got {len(ids)}"
        )
    if ids.min() < 0:
        raise ArgumentValueError("graph ids must be non-negative")
    return ids.astype(np.int64, copy=False)


def graph_values(data: Data, key: str) -> list:
    """A non-tensor graph-level attribute (a string, say) as a list of B values.

    Raises
    ------
    ArgumentValueError
        A batch's attribute holds other than one value per graph.
    """
    value = attrs(data).get(key)
    if isinstance(data, Batch):
        num_graphs = attrs(data)["ptr"].shape[0] - 1
        if value is None:
            return [None] * num_graphs
        values = list(value)
        if len(values) != num_graphs:
            raise ArgumentValueError(
                f"data.{key} has {len(values)} values for a batch of {num_graphs} graphs"
            )
        return values
    return [value]


def set_graph_values(data: Data, key: str, values: list) -> None:
    """Set a non-tensor graph-level attribute from a list of B values."""
    if isinstance(data, Batch):
        data[key] = list(values)
        data._slice_dict[key] = torch.arange(len(values) + 1)
        data._inc_dict[key] = None
    else:
        data[key] = values[0]


def require_positions(data: Data) -> torch.Tensor:
    """Node positions ``data.pos`` (N, 2) float32 or float64, in pixels, checked for shape,
    count and dtype."""
    stored = attrs(data)
    pos = stored.get("pos")
    if pos is None:
        raise ArgumentValueError("graph has no node positions (data.pos)")
    num_nodes = stored["batch"].shape[0] if isinstance(data, Batch) else require_nodes(data)
    if pos.dim() != 2 or pos.shape[1] != 2 or pos.shape[0] != num_nodes:
        raise ArgumentValueError(
            f"data.pos must have shape ({num_nodes}, 2), got {tuple(pos.shape)}"
        )
    if pos.dtype not in (torch.float32, torch.float64):
        raise ArgumentTypeError(f"data.pos must be float32 or float64, got {pos.dtype}")
    return pos


def require_image_sizes(data: Data) -> np.ndarray:
    """Image (width, height) of every graph, (B, 2) int64 on the host, in pixels, from
    ``data.image_size`` (the per-graph tables a transform builds are made on the host)."""
    stored = attrs(data)
    size = stored.get("image_size")
    if size is None:
        raise ArgumentValueError(
            "graph has no data.image_size: it needs the image's width and height"
        )
    size = size.cpu().numpy() if isinstance(size, torch.Tensor) else np.asarray(size)
    size = size.reshape(-1, 2)
    num_graphs = stored["ptr"].shape[0] - 1 if isinstance(data, Batch) else 1
    if size.shape[0] != num_graphs:
        raise ArgumentValueError(
            f"data.image_size must be ({num_graphs}, 2), got {tuple(size.shape)}"
        )
    if size.min() <= 0:
        raise ArgumentValueError(f"image sizes must be positive, got {size.tolist()}")
    return size.astype(np.int64, copy=False)


def host_ptr(data: Data) -> np.ndarray:
    """``ptr`` (B + 1,) int64 on the host: each graph's first node, then the node count."""
    if isinstance(data, Batch):
        return attrs(data)["ptr"].cpu().numpy()
    return np.array([0, require_nodes(data)], dtype=np.int64)


#: Dtypes as wide as a row of 2 or 4 float32s (or 1 or 2 int64s / float64s): see gather_rows.
_WIDE_DTYPES = {8: torch.int64, 16: torch.complex128}


def gather_rows(table: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """Rows ``table[index]`` of a 2-D ``table`` (R, C), as ``table.index_select(0, index)``.

    A row of 8 or 16 bytes is gathered as one element of a 1-D view of that width: the same
    bytes, in one pass, at the cost of a 1-D gather (a (R, 2) float32 gather along dim 0 runs
    an element-wise loop some 3x slower on the CPU).
    """
    if table.dtype == torch.float32 and table.shape[1] == 2 and table.is_contiguous():
        return torch.view_as_real(torch.view_as_complex(table).index_select(0, index))
    wide = _WIDE_DTYPES.get(table.shape[1] * table.element_size())
    if wide is None or not table.is_contiguous():
        return table.index_select(0, index)
    rows = table.view(wide).view(-1).index_select(0, index)
    return rows.view(table.dtype).view(-1, table.shape[1])


def node_rows(table: np.ndarray, data: Data, device: torch.device) -> torch.Tensor:
    """Every node's entry of a per-graph host ``table`` (B,) or (B, C): (N,) or (N, C), with
    the table's dtype, on ``device`` (a full operand, as the element-wise kernels vectorise; a
    broadcast (1, 2) row does not)."""
    rows = torch.from_numpy(np.ascontiguousarray(table)).to(device)
    if not isinstance(data, Batch):
        return rows.expand(require_nodes(data), *rows.shape[1:])
    batch = attrs(data)["batch"]
    if rows.dim() == 1:
        return rows.index_select(0, batch)
    return gather_rows(rows, batch)


def repeat_rows(table: torch.Tensor, counts: torch.Tensor, total: int) -> torch.Tensor:
    """Row r of a 2-D ``table`` (R, C) repeated ``counts[r]`` times, rows in order: (total, C),
    ``total`` being ``counts.sum()`` (rows of 8 or 16 bytes as in :func:`gather_rows`)."""
    wide = _WIDE_DTYPES.get(table.shape[1] * table.element_size())
    if wide is None or not table.is_contiguous():
        return torch.repeat_interleave(table, counts, dim=0, output_size=total)
    rows = torch.repeat_interleave(table.view(wide).view(-1), counts, output_size=total)
    return rows.view(table.dtype).view(-1, table.shape[1])


def require_structure_free(data: Data, where: torch.Tensor | None, transform: str) -> None:
    """Refuse graphs (among ``where``, None: all) whose edges were replaced by a structure
    augmentation."""
    structures = graph_values(data, "structure")
    if set(structures) <= {None, OWN_EDGES}:
        return
    chosen = [True] * len(structures) if where is None else where.tolist()
    for structure, act in zip(structures, chosen, strict=True):
        if act and structure not in (None, OWN_EDGES):
            raise ArgumentValueError(
                f"{transform} needs the garment's own edges, but this graph's edges come from "
                f"{structure!r}; apply it before the structure augmentation or on the other view"
            )


def set_edges(
    data: Data,
    edge_index: torch.Tensor,
    edge_counts: torch.Tensor,
    values: dict[str, torch.Tensor],
    *,
    drop: Iterable[str] = (),
) -> None:
    """Replace the edges of ``data`` and their per-edge ``values``; delete the keys ``drop``.

    ``edge_index`` (2, E) holds global node ids, graph by graph; ``edge_counts`` (B,) is the
    number of edges of each graph. Every other edge-level tensor is dropped: it described the
    old edges.
    """
    stale = [
        key
        for key in data.keys()
        if key not in values
        and key != "edge_index"
        and isinstance(data[key], torch.Tensor)
        and data.is_edge_attr(key)
    ]
    for key in (*stale, *drop):
        if key in data:
            del data[key]
            if isinstance(data, Batch):
                data._slice_dict.pop(key, None)
                data._inc_dict.pop(key, None)
    data.edge_index = edge_index
    if isinstance(data, Batch):
        slices = torch.zeros(len(edge_counts) + 1, dtype=torch.long)
        slices[1:] = torch.cumsum(edge_counts.cpu(), 0)
        data._slice_dict["edge_index"] = slices
        data._inc_dict["edge_index"] = data.ptr[:-1].cpu()
        for key in values:
            data._slice_dict.pop(key, None)
    set_edge_values(data, values)


def put(data: Data, values: dict[str, torch.Tensor]) -> None:
    """Set attributes of ``data`` to the tensors ``values``, as ``data[key] = value`` does.

    PyG's store setter (``BaseStorage.__setitem__``) forgets the key in the store's cached
    attribute kinds, then writes the store dict. This does the same two steps, but reads the
    cache from the store's ``__dict__``: a shallow copy (every transform's input) has no
    cache, and PyG's ``getattr`` of the missing cache goes through a raised and caught
    ``AttributeError``, 4-5 us per key, a tenth of a flip. ``tests/test_augment_batches.py``
    checks that both leave the same store.
    """
    store = data._store
    caches = store.__dict__.get("_cached_attr")
    mapping = store._mapping
    for key, value in values.items():
        if caches:
            for cache in caches.values():
                cache.discard(key)
        mapping[key] = value


def set_edge_values(data: Data, values: dict[str, torch.Tensor]) -> None:
    """Set edge-level tensors (E, ...) of ``data`` (new keys get edge slices in a batch)."""
    _set_level(data, values, "edge_index")


def set_node_values(data: Data, values: dict[str, torch.Tensor]) -> None:
    """Set node-level tensors (N, ...) of ``data`` (new keys get node slices in a batch)."""
    _set_level(data, values, None)


def _set_level(data: Data, values: dict[str, torch.Tensor], like: str | None) -> None:
    """Set ``values``; in a batch, a new key gets the slices of key ``like`` (None: the
    nodes', ``ptr``) and no increment."""
    put(data, values)
    if not isinstance(data, Batch):
        return
    slices, increments = slice_tables(data)
    for key in values:
        if key not in slices:
            ptr = attrs(data)["ptr"]
            slices[key] = ptr.cpu() if like is None else slices[like]
            increments[key] = torch.zeros(ptr.shape[0] - 1, dtype=torch.long)


def edge_lengths(pos: torch.Tensor, edge_index: torch.Tensor) -> torch.Tensor:
    """Euclidean length (pixels) of every edge as ``edge_attr``: float32 (E, 1)."""
    source, target = edge_index
    difference = (gather_rows(pos, source) - gather_rows(pos, target)).to(torch.float32)
    # (d * d) @ ones(2, 1) is d_x^2 + d_y^2 in one contiguous pass (a column-wise hypot walks
    # every other number, some 5x slower on the CPU); multiplying by 1 is exact, so a graph
    # gets the same lengths alone and in any batch.
    squared = difference.mul_(difference)
    return rounded_sqrt(squared @ torch.ones(2, 1, device=pos.device))


def rounded_sqrt(values: torch.Tensor) -> torch.Tensor:
    """Square roots of non-negative ``values`` (any shape); float32 ones correctly rounded on
    every device.

    torch 2.13's CPU float32 ``sqrt`` is off the correctly rounded result by one ulp for
    some 16 % of inputs (CUDA's and numpy's are correctly rounded). A float32 number's square
    root taken in float64 and rounded to float32 is the correctly rounded one (float64 has more
    than twice float32's precision, and a square root never lies on a float32 rounding tie), so
    float32 values go through float64: then the fused CPU kernels
    (:mod:`graphcloth.augment.fused`), which round the same way, give the same numbers. Other
    dtypes take their own ``sqrt`` (float64 has no wider type; the fused kernels leave
    float64 positions to the torch path).
    """
    if values.dtype == torch.float32:
        return values.to(torch.float64).sqrt_().to(torch.float32)
    return values.sqrt()
