"""Edge pixel paths as flat tensors: straight paths, gathering paths, and a batch's path slices.

A skeleton graph's edge paths (see :mod:`graphcloth.graphs.pyg`) are two plain tensors:
``path_points`` int64 (P, 2), the pixels (x, y) of every path one after the other, and
``path_sizes`` int64 (E_u,), the number of points of each path (negated for a straight one,
below), one path per undirected edge
``(u, v)``, ``u < v``, in edge order. Both concatenate along dim 0 without an increment, so PyG
collates and separates them as they are; in a ``Batch`` the slice tables tell each graph's
points and paths apart. A transform thus maps, gathers or replaces the points of all graphs
with a few tensor operations, without a list per edge or per graph.

A path of size ``s <= 0`` is a *straight* path stored by its two ends, its edge's nodes: the
pixels of :func:`straight_paths` from ``pos[u]`` to ``pos[v]`` as the nodes are now, drawn when
read (:func:`drawn_paths`, :func:`draw_paths`); its ``-s`` points stay in ``path_points``,
unread. Path k's points thus begin after the ``|s|`` points of every path before it, whether
those are read or not. A node perturbation makes the paths of the edges whose ends it moved
straight by negating their sizes (:func:`straighten_paths`): the points are neither copied nor
compacted, so the work of a moved path is one number, not the 40-odd pixels a skeleton path
has (and a batch's point slices stay as they are); a flip or any later move of its nodes
carries the path along with no work at all. A size of 0 (no points kept) is straight too: what
:func:`compact_paths` and :func:`gather_paths` give a straight path.

A flip does not move the stored pixels either: ``path_mirror`` bool (1, 2) per graph ((B, 2)
in a ``Batch``) says which axes of the graph's stored points are mirrored in its image, so that
the pixel (x, y) stored is read as ``(W - 1 - x, y)`` where axis 0 is set and ``(x, H - 1 - y)``
where axis 1 is (``image_size`` (W, H)). A flip toggles its axis' flag of the graphs it flips,
B numbers instead of the 40-odd pixels per node a skeleton's paths have; a flip of a graph
with paths always writes the flags (all False where nothing flipped), and
:func:`graphcloth.graphs.to_pyg` writes them all False, so that the outputs of any calls and
the graphs as converted collate together. Straight paths are drawn between the nodes as they
are now (already flipped), so the flags apply to stored points only. Read the pixels of every
path through :func:`draw_paths` (``data.path_points.split(data.path_sizes.abs().tolist())``
gives a straight path's unread points, and a flipped graph's points unmirrored);
:func:`graphcloth.graphs.pyg.from_pyg` draws them.
"""

from __future__ import annotations

import copy

import numpy as np
import torch
from torch_geometric.data import Batch, Data

from graphcloth.augment.base import attrs, own_slices, put, slice_tables
from robots.checks import ArgumentValueError

#: Name of the joined path points (P, 2) and of the points per path (E_u,).
PATH_POINTS = "path_points"
PATH_SIZES = "path_sizes"
#: Name of the per-graph (B, 2) bool flags of mirrored axes of the stored path points.
PATH_MIRROR = "path_mirror"


def has_paths(data: Data) -> bool:
    """Whether ``data`` carries edge paths."""
    return attrs(data).get(PATH_POINTS) is not None


def straight_paths(starts: torch.Tensor, ends: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Integer pixel paths along straight segments, all at once, on the inputs' device.

    Parameters
    ----------
    starts, ends : Tensor, shape (M, 2)
        Segment end points (x, y) in pixels.

    Returns
    -------
    points : Tensor int64, shape (P, 2)
        The paths one after the other. Each runs from the rounded start to the rounded end with
        ``ceil(max |d|) + 1`` evenly spaced samples (at least 2), rounded to pixels (half to
        even), consecutive repeats removed.
    sizes : Tensor int64, shape (M,)
        The number of points of each path.
    """
    starts = starts.reshape(-1, 2).to(torch.float64).contiguous()
    ends = ends.reshape(-1, 2).to(starts).contiguous()
    device = starts.device
    if len(starts) == 0:
        empty = torch.zeros(0, dtype=torch.long, device=device)
        return empty.reshape(0, 2), empty
    delta = ends - starts
    steps = (delta.abs().amax(dim=1).ceil().long() + 1).clamp(min=2)
    total = int(steps.sum())
    segment = torch.repeat_interleave(
        torch.arange(len(starts), device=device), steps, output_size=total
    )
    first = torch.cumsum(steps, 0) - steps
    index = torch.arange(total, device=device) - first.index_select(0, segment)
    fraction = index.to(torch.float64) / (steps.index_select(0, segment) - 1)
    # Points as complex numbers x + iy: every per-point operation is on one contiguous 1-D
    # tensor (a (P, 2) one walks pairs, several times slower on the CPU). The real fraction
    # times a complex step has an exactly zero cross term, so each coordinate is
    # start + fraction * step, as computed coordinate by coordinate.
    along = torch.view_as_complex(delta).index_select(0, segment) * fraction
    points = torch.round(
        torch.view_as_real(torch.view_as_complex(starts).index_select(0, segment) + along)
    )
    joined = torch.view_as_complex(points)
    last = first + steps - 1
    joined[last] = torch.view_as_complex(torch.round(ends))
    # Rounded coordinates are whole numbers, so comparing them as floats is exact.
    keep = torch.ones(total, dtype=torch.bool, device=device)
    keep[1:] = joined[1:] != joined[:-1]
    keep[first] = True
    sizes = torch.zeros(len(starts), dtype=torch.long, device=device)
    sizes.index_add_(0, segment, keep.long())
    return torch.view_as_real(joined[keep]).long(), sizes


def straight_path(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Integer pixel path (K, 2) in (x, y) along the straight segment from ``start`` to ``end``
    (one segment of :func:`straight_paths`)."""
    segment = torch.as_tensor(np.asarray([start, end], dtype=np.float64))
    points, _ = straight_paths(segment[:1], segment[1:])
    return points.numpy()


def segment_rows(sizes: torch.Tensor, chosen: torch.Tensor) -> torch.Tensor:
    """Row indices of the segments ``chosen`` (M,) of rows split into segments of ``sizes``
    (S,) (repeats allowed), joined in that order: (sum of the chosen sizes,)."""
    starts = torch.cumsum(sizes, 0) - sizes
    return _rows(starts.index_select(0, chosen), sizes.index_select(0, chosen))


def _rows(starts: torch.Tensor, sizes: torch.Tensor) -> torch.Tensor:
    """Row indices (sum of ``sizes``,) of the runs of ``sizes`` (M,) rows from ``starts`` (M,),
    joined in that order."""
    total = int(sizes.sum())
    out_starts = torch.cumsum(sizes, 0) - sizes
    shift = torch.repeat_interleave(starts - out_starts, sizes, output_size=total)
    return shift + torch.arange(total, device=sizes.device)


def point_starts(sizes: torch.Tensor) -> torch.Tensor:
    """First point (E_u,) of every path of ``sizes`` (E_u,) in its points: after the ``|s|``
    points of every path before it, straight (``s <= 0``) or not."""
    stored = sizes.abs()
    return torch.cumsum(stored, 0) - stored


def gather_paths(
    points: torch.Tensor, sizes: torch.Tensor, chosen: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """The paths ``chosen`` (M,) (indices into ``sizes``, repeats allowed) of joined paths
    ``points`` (P, 2) / ``sizes`` (E,), joined in that order: ``(points (P', 2), sizes (M,))``,
    a straight path (size ``<= 0``) with size 0 and no points."""
    kept = sizes.index_select(0, chosen).clamp(min=0)
    rows = _rows(point_starts(sizes).index_select(0, chosen), kept)
    return points.index_select(0, rows), kept


def compact_paths(points: torch.Tensor, sizes: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Paths ``points`` (P, 2) / ``sizes`` (E_u,) without the unread points of the straight
    paths: ``(points (P', 2), sizes (E_u,))``, a straight path with size 0."""
    if not bool((sizes < 0).any()):
        return points, sizes
    keep = torch.repeat_interleave(sizes > 0, sizes.abs(), output_size=len(points))
    return points[keep], sizes.clamp(min=0)


def paths_of(data: Data, undirected_edges: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``(path_points, path_sizes)`` of ``data``, checked against its undirected edge count.

    Raises
    ------
    ValueError
        If there is not one path per undirected edge or the sizes do not add up to the points.
    """
    points, sizes = data[PATH_POINTS], data.get(PATH_SIZES)
    if sizes is None or sizes.dim() != 1 or points.dim() != 2 or points.shape[1] != 2:
        raise ArgumentValueError(
            f"edge paths need {PATH_POINTS} (P, 2) and {PATH_SIZES} (E,) tensors, got shapes "
            f"{tuple(points.shape)} and {None if sizes is None else tuple(sizes.shape)}"
        )
    if len(sizes) != undirected_edges:
        raise ArgumentValueError(
            f"{PATH_SIZES} has {len(sizes)} paths for {undirected_edges} undirected edges"
        )
    stored = int(sizes.abs().sum())
    if stored != len(points):
        raise ArgumentValueError(
            f"{PATH_SIZES} adds up to {stored} points (straight paths' |size|), {PATH_POINTS} "
            f"has {len(points)}"
        )
    return points, sizes


def straighten_paths(
    points: torch.Tensor, sizes: torch.Tensor, straight: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Paths ``points`` (P, 2) / ``sizes`` (E_u,) with the paths ``straight`` (E_u,) bool
    made straight: stored by their ends, their sizes negated (``-|s|``) and their points left
    unread where they are; the others kept as they are. Returns ``(points (P, 2), sizes
    (E_u,))``, ``points`` itself (nothing is compacted)."""
    return points, torch.where(straight, -sizes.abs(), sizes)


def drawn_paths(data: Data) -> tuple[torch.Tensor, torch.Tensor]:
    """Every edge path of ``data`` with its pixels: ``(path_points (P', 2), path_sizes
    (E_u,))``, the stored paths as they are and each straight one (size ``<= 0``) drawn by
    :func:`straight_paths` between its edge's nodes' positions ``pos`` (the straight paths'
    unread points left out).

    Raises
    ------
    ValueError
        As :func:`paths_of`, if ``data`` has no edge paths, or straight ones but no ``pos``.
    """
    stored = attrs(data)
    if stored.get(PATH_POINTS) is None:
        raise ArgumentValueError("data has no edge paths (path_points) to draw")
    source, target = stored["edge_index"]
    upper = source < target
    u, v = source[upper], target[upper]
    points, sizes = paths_of(data, len(u))
    points = unmirrored_points(data, points)
    straight = torch.nonzero(sizes <= 0).flatten()
    if len(straight) == 0:
        return points, sizes
    pos = stored.get("pos")
    if pos is None:
        raise ArgumentValueError("data has straight edge paths (size <= 0) but no pos to draw them")
    fresh_points, fresh_sizes = straight_paths(
        pos.index_select(0, u[straight]), pos.index_select(0, v[straight])
    )
    # Path e is its own (index e) or, straight, its drawn one (indices after the stored ones).
    pick = torch.arange(len(sizes), device=sizes.device)
    pick[straight] = len(sizes) + torch.arange(len(straight), device=sizes.device)
    return gather_paths(torch.cat([points, fresh_points]), torch.cat([sizes, fresh_sizes]), pick)


def draw_paths(data: Data) -> Data:
    """A shallow copy of ``data`` (a ``Data`` or a ``Batch``) whose every edge path holds its
    pixels (:func:`drawn_paths`; a batch's path slices follow); ``data`` itself if it has
    no straight path stored by its ends and no mirrored axis (``path_mirror``), or no paths.
    The copy's ``path_mirror``, if ``data`` has one, is all False."""
    stored = attrs(data)
    sizes, mirror = stored.get(PATH_SIZES), stored.get(PATH_MIRROR)
    if sizes is None or (bool((sizes > 0).all()) and (mirror is None or not bool(mirror.any()))):
        return data
    points, sizes = drawn_paths(data)
    # A shallow copy shares the slice tables, which set_paths writes: own_slices copies them.
    drawn = own_slices(copy.copy(data))
    set_paths(drawn, points, sizes, path_counts(drawn))
    if mirror is not None:
        drawn[PATH_MIRROR] = torch.zeros_like(mirror)
    return drawn


def unmirrored_points(data: Data, points: torch.Tensor) -> torch.Tensor:
    """The stored path ``points`` (P, 2) of ``data`` as pixels of its image: every axis that
    ``path_mirror`` sets for a point's graph mirrored (``v -> size - 1 - v``); ``points``
    itself where no flag is set."""
    mirror = mirror_flags(data)
    if mirror is None or not bool(mirror.any()):
        return points
    mirror = mirror.to(points.device)
    sizes = torch.as_tensor(attrs(data)["image_size"], device=points.device).reshape(-1, 2)
    if isinstance(data, Batch):
        counts = data._slice_dict[PATH_POINTS].diff().to(points.device)
        mirror = torch.repeat_interleave(mirror, counts, dim=0, output_size=len(points))
        sizes = torch.repeat_interleave(sizes, counts, dim=0, output_size=len(points))
    return torch.where(mirror, sizes - 1 - points, points)


def path_counts(data: Data) -> torch.Tensor:
    """Number of paths (B,) of every graph of ``data``, on the host."""
    if isinstance(data, Batch):
        return data._slice_dict[PATH_SIZES].diff()
    return torch.tensor([len(data[PATH_SIZES])])


def set_paths(
    data: Data, points: torch.Tensor, sizes: torch.Tensor, paths_per_graph: torch.Tensor
) -> None:
    """Set the edge paths of ``data``: ``points`` (P, 2), ``sizes`` (E_u,) and, in a batch,
    the slices of each graph's ``paths_per_graph`` (B,) paths."""
    data[PATH_POINTS], data[PATH_SIZES] = points, sizes
    if isinstance(data, Batch):
        graph = torch.repeat_interleave(
            torch.arange(len(paths_per_graph), device=sizes.device),
            paths_per_graph.to(sizes.device),
            output_size=len(sizes),
        )
        points_per_graph = torch.zeros(len(paths_per_graph), dtype=torch.long, device=sizes.device)
        # A straight path's unread points are the graph's too (they stay where they are).
        points_per_graph.index_add_(0, graph, sizes.abs())
        for key, counts in ((PATH_POINTS, points_per_graph), (PATH_SIZES, paths_per_graph)):
            slices = torch.zeros(len(counts) + 1, dtype=torch.long)
            slices[1:] = torch.cumsum(counts.cpu(), 0)
            data._slice_dict[key] = slices
            data._inc_dict[key] = torch.zeros(len(counts), dtype=torch.long)


def mirror_flags(data: Data) -> torch.Tensor | None:
    """``path_mirror`` of ``data`` (B, 2) bool (None if it has none), checked for shape and
    dtype.

    Raises
    ------
    ValueError
        If it is not a (B, 2) bool tensor.
    """
    stored = attrs(data)
    mirror = stored.get(PATH_MIRROR)
    if mirror is None:
        return None
    num_graphs = stored["ptr"].shape[0] - 1 if isinstance(data, Batch) else 1
    if (
        not isinstance(mirror, torch.Tensor)
        or mirror.dtype != torch.bool
        or mirror.shape != (num_graphs, 2)
    ):
        shape = tuple(mirror.shape) if isinstance(mirror, torch.Tensor) else type(mirror).__name__
        raise ArgumentValueError(
            f"data.{PATH_MIRROR} must be a ({num_graphs}, 2) bool tensor, got {shape}"
        )
    return mirror


def toggled_mirror(data: Data, flip: torch.Tensor | None, axis: int) -> torch.Tensor:
    """``path_mirror`` (B, 2) of ``data`` (all False if it has none) with axis ``axis``
    toggled for the graphs ``flip`` (B,) bool (None: all), a new tensor on ``device``."""
    mirror = mirror_flags(data)
    if mirror is None:
        stored = attrs(data)
        num_graphs = stored["ptr"].shape[0] - 1 if isinstance(data, Batch) else 1
        device = stored[PATH_POINTS].device
        mirror = torch.zeros(num_graphs, 2, dtype=torch.bool, device=device)
    else:
        mirror = mirror.clone()
    column = mirror.select(1, axis)
    if flip is None:
        column.logical_not_()
    else:
        column.logical_xor_(flip.to(mirror.device))
    return mirror


def set_mirror(data: Data, mirror: torch.Tensor) -> None:
    """Set ``path_mirror`` (B, 2) bool of ``data`` (a new key gets a graph-level attribute's
    slices in a batch, as ``image_size`` has)."""
    put(data, {PATH_MIRROR: mirror})
    if isinstance(data, Batch):
        slices, increments = slice_tables(data)
        if PATH_MIRROR not in slices:
            # One row per graph and no increment, as image_size's tables say (shared: slice
            # tables are only ever replaced, never written into).
            size = attrs(data).get("image_size")
            if (
                isinstance(size, torch.Tensor)
                and size.dim() == 2
                and size.shape[0] == mirror.shape[0] == len(slices.get("image_size", ())) - 1
                and increments.get("image_size") is not None
            ):
                slices[PATH_MIRROR] = slices["image_size"]
                increments[PATH_MIRROR] = increments["image_size"]
            else:
                slices[PATH_MIRROR] = torch.arange(mirror.shape[0] + 1)
                increments[PATH_MIRROR] = torch.zeros(mirror.shape[0], dtype=torch.long)
