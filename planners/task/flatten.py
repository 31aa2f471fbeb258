"""Flatten plans over contour graphs: move the worst-placed nodes onto their targets.

The target contour is fixed per item and has the same node count as the current one. For the
error, nodes are matched by the cyclic shift and direction that minimise it, so that contours
perceived with a different start node or direction compare correctly; plans match them by an
order-keeping warp instead (:func:`warped_correspondence`). With matched nodes,

    e = sum_i ||v_i_current - v_i_target||_1 / |I|      (pixels)
    score = (e_initial - e_final) / e_initial           (1 is perfect)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from numbers import Integral

import networkx as nx
import numpy as np

from planners.task.checks import check_graph
from planners.task.plan import Plan, PlanError, PlanKind, Step, Target
from planners.task.schema import CATEGORY, IMAGE_SIZE, POS, GraphKind
from robots.checks import ArgumentTypeError, check_integer, check_number
from robots.geometry import points_in_polygon

__all__ = [
    "MATCHES",
    "Correspondence",
    "contour_correspondence",
    "flatten_error",
    "flatten_plan",
    "flatten_score",
    "match_nodes",
    "warped_correspondence",
]

#: How a flatten plan matches current nodes to target nodes (:func:`flatten_plan`).
MATCHES = ("shift", "warp")


@dataclass(frozen=True)
class Correspondence:
    """Current node ``i`` matches target node ``target_index[i]``."""

    target_index: np.ndarray
    shift: int
    reversed: bool


def _positions(contour: nx.Graph | np.ndarray) -> np.ndarray:
    """``(N, 2)`` float64 ring positions from a contour graph (node order) or an array."""
    if isinstance(contour, nx.Graph):
        if contour.number_of_nodes() == 0:
            raise PlanError("contour graph is empty")
        check_graph(contour, "contour graph", kind=GraphKind.CONTOUR)
        return np.array([contour.nodes[n][POS] for n in range(contour.number_of_nodes())], float)
    if isinstance(contour, str | bytes | dict):
        raise ArgumentTypeError(f"a contour must be a graph or (N, 2) positions, got {contour!r}")
    try:
        points = np.asarray(contour, np.float64)
    except (TypeError, ValueError) as error:
        raise ArgumentTypeError(f"contour positions must be numbers, got {contour!r}") from error
    if points.ndim != 2 or points.shape[1] != 2 or len(points) == 0:
        raise PlanError(f"contour positions must have shape (N, 2), got {points.shape}")
    if not np.isfinite(points).all():
        raise PlanError("contour positions must be finite")
    return points


def contour_correspondence(
    current: nx.Graph | np.ndarray, target: nx.Graph | np.ndarray
) -> Correspondence:
    """Best cyclic shift and direction matching ``current`` nodes to ``target`` nodes (L1)."""
    a, b = _positions(current), _positions(target)
    if len(a) != len(b):
        raise PlanError(
            f"contours must have the same node count to be compared: {len(a)} vs {len(b)}"
        )
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise PlanError("contour positions must be finite")
    n = len(a)
    index = np.arange(n)
    best = None
    for reverse in (False, True):
        order = (-index) % n if reverse else index
        # candidates[s, i] = target node matched to current node i under shift s.
        candidates = (order[None, :] + index[:, None]) % n
        costs = np.abs(a[None, :, :] - b[candidates]).sum(axis=(1, 2))
        shift = int(np.argmin(costs))
        if best is None or costs[shift] < best[0] - 1e-9:
            best = (costs[shift], Correspondence(candidates[shift], shift, reverse))
    return best[1]


def warped_correspondence(
    current: nx.Graph | np.ndarray, target: nx.Graph | np.ndarray
) -> Correspondence:
    """Order-keeping match of ``current`` nodes to ``target`` nodes that may skip or repeat.

    Both rings are evenly resampled by arc length, so where a part of the garment is folded
    under or stretched the current ring's nodes drift along the outline against the target's,
    and a single cyclic shift (:func:`contour_correspondence`) matches many nodes to targets
    further along the outline: their displacement then points along the outline rather than
    to where the part should lie. This match is the cyclic dynamic time warping of the two
    rings (Euclidean node distances; steps to the next current node, the next target node or
    both), in the direction of the best cyclic shift and from the best of all start nodes:
    each current node keeps its order along the ring, and is matched to the nearest of the
    target nodes the warping path pairs it with.

    Parameters
    ----------
    current, target
        Contour graphs (node order) or ``(N, 2)`` position arrays with the same node count,
        pixels.

    Returns
    -------
    Correspondence
        ``target_index`` may repeat target nodes and leave some out; ``shift`` is the target
        node the warping path starts from (paired with current node 0) and ``reversed`` the
        direction.

    Raises
    ------
    PlanError
        As :func:`contour_correspondence`.
    """
    a, b = _positions(current), _positions(target)
    direction = contour_correspondence(a, b).reversed
    n = len(a)
    index = np.arange(n)
    order = (-index) % n if direction else index
    # ring[s, j]: the target node j steps along the ring (in the matched direction) from
    # start s; j = n closes the ring, as does current node n = node 0.
    ring = order[(index[:, None] + np.arange(n + 1)[None, :]) % n]
    # node distances, current node n being node 0 again
    distances = np.linalg.norm(np.vstack([a, a[:1]])[:, None, :] - b[None, :, :], axis=-1)

    def cost(i: int, starts: np.ndarray) -> np.ndarray:
        """Distances (S, n + 1) of current node i to the rings' target nodes."""
        return distances[i][ring[starts]]

    # one sweep over every start keeps only the last row; the best start is swept again
    # with its whole table for the way back: memory O(n^2), not O(n^3)
    row = np.cumsum(cost(0, index), axis=1)
    for i in range(1, n + 1):
        row = _warp_row(row, cost(i, index))
    start = int(np.argmin(row[:, n]))
    chosen = np.array([start])
    table = [np.cumsum(cost(0, chosen), axis=1)]
    for i in range(1, n + 1):
        table.append(_warp_row(table[-1], cost(i, chosen)))
    total = np.concatenate(table)
    distance = np.concatenate([cost(i, chosen) for i in range(n + 1)])
    best = np.full(n, -1)
    best_cost = np.full(n, np.inf)
    i, j = n, n
    while True:
        node = i % n
        if distance[i, j] < best_cost[node]:
            best_cost[node], best[node] = distance[i, j], ring[start, j]
        if i == 0 and j == 0:
            break
        moves = [
            (total[i - 1, j - 1], i - 1, j - 1) if i and j else (np.inf, 0, 0),
            (total[i - 1, j], i - 1, j) if i else (np.inf, 0, 0),
            (total[i, j - 1], i, j - 1) if j else (np.inf, 0, 0),
        ]
        _, i, j = min(moves, key=lambda move: move[0])
    return Correspondence(best, int(ring[start, 0]), bool(direction))


def _warp_row(above: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Next rows (S, M) of dynamic time warping tables from the previous rows and costs.

    ``row[j] = cost[j] + min(above[j - 1], above[j], row[j - 1])`` unrolls, with prefix sums
    ``P`` of ``cost[1:]``, into ``row[j] = P[j] + min(row[0], min_{1<=k<=j} (d[k] - P[k - 1]))``
    where ``d[k] = min(above[k - 1], above[k])``: one running minimum instead of a loop.
    """
    first = above[:, :1] + cost[:, :1]
    diagonal = np.minimum(above[:, 1:], above[:, :-1])
    prefix = np.cumsum(cost[:, 1:], axis=1)
    before = np.concatenate([np.zeros_like(first), prefix[:, :-1]], axis=1)
    best = np.minimum.accumulate(np.concatenate([first, diagonal - before], axis=1), axis=1)
    return np.concatenate([first, prefix + best[:, 1:]], axis=1)


def match_nodes(
    current: nx.Graph | np.ndarray, target: nx.Graph | np.ndarray, *, match: str = "warp"
) -> Correspondence:
    """The current -> target node match a flatten plan pulls by.

    Parameters
    ----------
    current, target
        Contour graphs (node order) or ``(N, 2)`` position arrays with the same node count,
        pixels.
    match : str
        ``"warp"`` (:func:`warped_correspondence`) or ``"shift"``
        (:func:`contour_correspondence`, the match of the error ``e``).

    Raises
    ------
    PlanError
        Unknown ``match``, or the node counts differ.
    """
    if match not in MATCHES:
        raise PlanError(f"match must be one of {MATCHES}, got {match!r}")
    correspond = warped_correspondence if match == "warp" else contour_correspondence
    return correspond(current, target)


def flatten_error(
    current: nx.Graph | np.ndarray, target: nx.Graph | np.ndarray, *, align: bool = True
) -> float:
    """Mean L1 distance (pixels) between matched current and target contour nodes.

    With ``align=False`` node ``i`` is compared with node ``i`` as given.
    """
    a, b = _positions(current), _positions(target)
    if align:
        b = b[contour_correspondence(a, b).target_index]
    elif len(a) != len(b):
        raise PlanError(f"contours must have the same node count: {len(a)} vs {len(b)}")
    return float(np.abs(a - b).sum(axis=1).mean())


def flatten_score(e_initial: float, e_final: float) -> float:
    """``(e_initial - e_final) / e_initial``: 1 when flat, 0 when unchanged, < 0 when worse."""
    if not (np.isfinite(e_initial) and np.isfinite(e_final)) or e_initial < 0 or e_final < 0:
        raise PlanError(f"errors must be finite and >= 0, got {e_initial}, {e_final}")
    if e_initial == 0:
        raise PlanError("initial error is 0: the garment is already flat, the score is undefined")
    return float((e_initial - e_final) / e_initial)


def flatten_plan(
    current: nx.Graph,
    target: nx.Graph,
    *,
    max_steps: int = 4,
    min_error: float = 2.0,
    min_separation: int | None = None,
    flap_width: int | None = None,
    outward_first: bool = True,
    done_targets: Sequence[int] = (),
    match: str | Correspondence = "warp",
    flap_peak: bool = False,
) -> Plan:
    """Plan flattening steps from the current contour graph to the target contour graph.

    Each step picks a current node and places it at its matched target node. Nodes are ranked
    by their flap error: the L1 norm of the mean displacement (target minus current) over the
    node and its ``flap_width`` ring neighbours on each side. A displaced flap, whose nodes all
    moved the same way, ranks above an isolated node error, which is often a taut side matched
    to a far corner and whose pull slides the whole garment instead of spreading it. With
    ``outward_first``, nodes whose target lies outside the current contour (pulls that spread
    the garment outward) come before those whose target lies inside it (pulls across the
    garment's own body). A moved node drags its neighbours along, so nodes within
    ``min_separation`` ring steps of an earlier pick are not picked again, nor are nodes
    matched to a target node within ``min_separation`` of ``done_targets`` (the targets of
    earlier steps of the episode: the target contour is fixed, so its node numbers are). A part
    pulled once and still off its target is usually held taut by the rest of the garment, and
    pulling it again slides the garment as a whole instead of spreading it.

    Parameters
    ----------
    current, target
        Contour graphs with the same node count (``pos`` attributes, nodes ``0..N-1``).
    max_steps
        At most this many steps (integer >= 1).
    min_error
        Nodes whose own L1 error (pixels) is below this are left alone (finite, >= 0).
    min_separation
        Ring distance between picks; default ``N // 8``. Range: integer in [0, N // 2].
    flap_width
        Ring neighbours on each side averaged into a node's flap error; default
        ``N // 32``. 0 ranks nodes by their own L1 error. Range: integer in [0, N // 2].
    outward_first
        Rank the nodes with a target outside the current contour first.
    done_targets
        Target nodes placed by earlier steps, ``0..N-1``.
    match
        ``"warp"`` (default): nodes are matched by the order-keeping warp
        (:func:`warped_correspondence`), so that nodes that only drifted along the outline
        are not pulled along it. ``"shift"``: by the best cyclic shift, as the error ``e``
        matches them (:func:`contour_correspondence`). Or a :class:`Correspondence` that
        :func:`match_nodes` already made for these two graphs.
    flap_peak
        Pick, in place of each ranked node, the node of its flap (the node and its
        ``flap_width`` ring neighbours on each side, those not blocked by an earlier pick)
        whose own error is largest, pulled to its own matched target. A folded-over layer's
        flap is ranked by its mean displacement, and its ranked node is often a corner of
        the fold edge that moved less than the rest; a corner pulled alone folds the layer
        again along a diagonal, where the fold edge's most displaced node, pulled its whole
        way, unfolds it.

    Returns
    -------
    Plan
        :attr:`PlanKind.FLATTEN`; pick nodes index ``current``, place nodes index ``target``. It may
        have no step when every node is within ``min_error``.

    Raises
    ------
    PlanError
        Graphs that are not contour graphs of the same node count (:func:`check_graph`),
        ``done_targets`` outside ``0..N-1``.
    TypeError, ValueError
        A parameter of the wrong type or outside its range (the message names it).
    """
    max_steps = check_integer(max_steps, "max_steps", minimum=1)
    min_error = check_number(min_error, "min_error", minimum=0.0)
    if not isinstance(outward_first, bool):
        raise ArgumentTypeError(f"outward_first must be a bool, got {outward_first!r}")
    if not isinstance(flap_peak, bool):
        raise ArgumentTypeError(f"flap_peak must be a bool, got {flap_peak!r}")
    if not isinstance(match, Correspondence | str):
        raise ArgumentTypeError(
            f"match must be one of {MATCHES} or a Correspondence, got {match!r}"
        )
    check_graph(current, "current", kind=GraphKind.CONTOUR)
    check_graph(target, "target", kind=GraphKind.CONTOUR)
    a, b = _positions(current), _positions(target)
    matched = match if isinstance(match, Correspondence) else match_nodes(a, b, match=match)
    if len(a) != len(b) or len(matched.target_index) != len(a):
        raise PlanError(
            f"contours and their match must have the same node count: {len(a)}, {len(b)} "
            f"and {len(matched.target_index)}"
        )
    n = len(a)
    # Ring distances beyond half the ring mean the same as half the ring.
    separation = (
        max(n // 8, 1)
        if min_separation is None
        else check_integer(min_separation, "min_separation", minimum=0, maximum=n // 2)
    )
    flap = (
        n // 32
        if flap_width is None
        else check_integer(flap_width, "flap_width", minimum=0, maximum=n // 2)
    )
    if isinstance(done_targets, str | bytes | Mapping) or not isinstance(done_targets, Iterable):
        raise ArgumentTypeError(
            f"done_targets must be target node ids (ints), got {done_targets!r}"
        )
    done_targets = list(done_targets)
    if not all(isinstance(t, Integral) and not isinstance(t, bool) for t in done_targets):
        raise ArgumentTypeError(
            f"done_targets must be target node ids (ints), got {done_targets!r}"
        )
    displacement = b[matched.target_index] - a
    errors = np.abs(displacement).sum(axis=1)
    window = (np.arange(n)[:, None] + np.arange(-flap, flap + 1)[None, :]) % n
    flap_errors = np.abs(displacement[window].mean(axis=1)).sum(axis=1)
    outward = ~points_in_polygon(b[matched.target_index], a) if outward_first else np.ones(n, bool)
    # lexsort sorts by the last key first: outward nodes, then the larger flap error
    order = np.lexsort((-flap_errors, ~outward))
    done = np.asarray(done_targets, int).reshape(-1)
    if ((done < 0) | (done >= n)).any():
        raise PlanError(f"done_targets must index the {n} target nodes, got {done.tolist()}")
    ring_gap = np.abs(matched.target_index[:, None] - done[None, :]) % n
    near_done = (np.minimum(ring_gap, n - ring_gap) <= separation).any(axis=1)
    blocked = near_done.copy()
    steps = []
    for node in order:
        if len(steps) == max_steps:
            break
        if blocked[node] or errors[node] < min_error:
            continue
        if flap_peak:
            flap_nodes = window[node][~blocked[window[node]]]
            node = int(flap_nodes[np.argmax(errors[flap_nodes])])
        ring = (node + np.arange(-separation, separation + 1)) % n
        blocked[ring] = True
        place = int(matched.target_index[node])
        steps.append(
            Step(
                Target(int(node), tuple(a[node].tolist())), Target(place, tuple(b[place].tolist()))
            )
        )
    width, height = current.graph[IMAGE_SIZE]
    return Plan(
        PlanKind.FLATTEN.value, current.graph.get(CATEGORY), (int(width), int(height)), tuple(steps)
    )
