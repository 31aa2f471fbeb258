"""Counter-based random draws: the same graph draws the same numbers alone or in any batch.

The rule. A random transform made with ``rng`` takes one 64-bit *key* per call from ``rng``
(an int seed starts a ``numpy.random.default_rng(seed)`` owned by the transform; a numpy or
torch Generator is drawn from directly). Every number a graph uses in that call is then a hash
of (key, the graph's id, the number's counter): the graph's id is ``data.graph_id`` if set, else
its index in the batch (see :func:`graphcloth.augment.base.graph_ids`); the counter names the
draw (a node's index within its graph; none for a per-graph coin). So the k-th call of a
transform made with seed s gives graph g the same draws whether g is transformed alone or in a
batch of any size or order, and on any device.

The hash is SplitMix64's finaliser ``mix64``, in numpy uint64 arithmetic (which wraps, as the
hash needs) on the host: per-graph and per-node counters are small arrays, for which numpy's
per-call cost is a fraction of torch's; the draws are then moved to the input's device. A
graph's state is ``mix64(id * G + mix64(key))``, with G the 64-bit golden-ratio constant; a
per-graph draw (a coin) is the state's top 24 bits over 2**24. A node's hash is
``mix64(graph's state + j * G)``, j being the node's index within its graph; its two 32-bit
halves are its two draws (axis 0 from the low half, axis 1 from the high): see
:func:`node_draws`. One hash per node, not per node and axis, halves the host work.
"""

from __future__ import annotations

import numpy as np
import torch

from robots.checks import ArgumentTypeError, ArgumentValueError, as_seed

Rng = int | np.random.Generator | torch.Generator

_GOLDEN = 0x9E3779B97F4A7C15
_MASK64 = (1 << 64) - 1


_SHIFTS = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(40)
_FACTORS = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_GOLDEN64 = np.uint64(_GOLDEN)
_SCALE = np.float32(1.0 / (1 << 24))
#: Shifts that keep 25 signed (symmetric draws) or 24 unsigned bits of a 32-bit half.
_SIGNED_SHIFT, _UNSIGNED_SHIFT = np.int32(7), np.uint32(8)
#: ``j * G`` for j = 0, 1, ... (grown on demand): the node-index part of every node's hash, a
#: constant table (it depends on nothing but j), kept so that a call does not remake it.
_WEYL = np.zeros(0, dtype=np.uint64)


def mix64(x: np.ndarray) -> np.ndarray:
    """The SplitMix64 finaliser: a bijective 64-bit hash of uint64 values (a new array)."""
    x = np.array(x, dtype=np.uint64)
    if x.ndim == 0:
        return np.uint64(_mix64_int(int(x)))
    # In place on the copy: a node-sized hash is a hot path, and each temporary costs.
    shifted = x >> _SHIFTS[0]
    x ^= shifted
    x *= _FACTORS[0]
    np.right_shift(x, _SHIFTS[1], out=shifted)
    x ^= shifted
    x *= _FACTORS[1]
    np.right_shift(x, _SHIFTS[2], out=shifted)
    x ^= shifted
    return x


def _mix64_int(x: int) -> int:
    """:func:`mix64` of one Python integer."""
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


def uniform_draws(key: int, graph: np.ndarray, counter: np.ndarray | None = None) -> np.ndarray:
    """Uniform float32 draws in [0, 1) on the host, a function of (key, graph, counter) only.

    Parameters
    ----------
    key : int
        The call's key (:meth:`KeySource.next_key`).
    graph : int array
        Graph id of every draw (non-negative).
    counter : int array, optional
        Which draw of its graph each is (non-negative), broadcast with ``graph``; None for one
        draw per graph.

    Returns
    -------
    ndarray float32, the broadcast shape of ``graph`` and ``counter``
        24 random bits each (every value is a multiple of 2**-24).
    """
    return counter_draws(graph_states(key, graph), counter)


def graph_states(key: int, graph: np.ndarray) -> np.ndarray:
    """The hash state uint64 of every graph id of ``graph`` in the call of ``key``: the part of
    :func:`uniform_draws` shared by all draws of a graph (compute it once per graph)."""
    state = np.asarray(graph).astype(np.uint64) * _GOLDEN64
    return mix64(state + key_hash(key))


def key_hash(key: int) -> np.uint64:
    """``mix64(key)`` (the key taken modulo 2**64): the part of every graph's state shared by
    all graphs of a call."""
    return np.uint64(_mix64_int(int(key) & _MASK64))


def counter_draws(states: np.ndarray, counter: np.ndarray | None = None) -> np.ndarray:
    """:func:`uniform_draws` from graph ``states`` (:func:`graph_states`) and ``counter``."""
    if counter is not None:
        states = mix64(states + np.asarray(counter).astype(np.uint64) * _GOLDEN64)
    return (states >> _SHIFTS[3]).astype(np.float32) * _SCALE


def _weyl(count: int) -> np.ndarray:
    """``j * G`` (uint64, wrapping) for j in ``range(count)``."""
    global _WEYL
    if len(_WEYL) < count:
        _WEYL = np.arange(max(count, 2 * len(_WEYL)), dtype=np.uint64) * _GOLDEN64
    return _WEYL[:count]


def node_draws(key: int, graph: np.ndarray, ptr: np.ndarray, *, symmetric: bool) -> np.ndarray:
    """Two uniform float32 draws per node (one per axis), on the host, by this module's rule.

    Parameters
    ----------
    key : int
        The call's key (:meth:`KeySource.next_key`).
    graph : int array, shape (B,)
        Id of every graph (non-negative).
    ptr : int array, shape (B + 1,)
        First node of every graph, then the node count N (a batch's ``ptr``).
    symmetric : bool
        Draws in [-1, 1) (a 32-bit half's top 25 bits, read signed, over 2**24) or in [0, 1)
        (its top 24 bits, unsigned, over 2**24).

    Returns
    -------
    ndarray float32, shape (N, 2)
        Row i holds node i's draws; they depend on (key, its graph's id, its index within its
        graph) only.
    """
    ptr = np.asarray(ptr, dtype=np.int64)
    # Node j of graph g hashes state_g + j * G = (state_g - first_g * G) + i * G, i being its
    # index in the batch: one repeat per graph and one add per node.
    shifted = graph_states(key, graph) - ptr[:-1].astype(np.uint64) * _GOLDEN64
    hashes = mix64(np.repeat(shifted, np.diff(ptr)) + _weyl(int(ptr[-1])))
    # The halves read as little-endian 32-bit words, whatever the host's byte order.
    halves = hashes.astype("<u8", copy=False)
    if symmetric:
        draws = (halves.view("<i4").reshape(-1, 2) >> _SIGNED_SHIFT).astype(np.float32)
    else:
        draws = (halves.view("<u4").reshape(-1, 2) >> _UNSIGNED_SHIFT).astype(np.float32)
    draws *= _SCALE
    return draws


def uniform(
    key: int,
    graph: torch.Tensor | np.ndarray,
    counter: np.ndarray | None = None,
    *,
    device: torch.device | str | None = None,
) -> torch.Tensor:
    """:func:`uniform_draws` as a tensor on ``device`` (default: ``graph``'s device, or the
    CPU)."""
    if device is None:
        device = graph.device if isinstance(graph, torch.Tensor) else "cpu"
    if isinstance(graph, torch.Tensor):
        graph = graph.cpu().numpy()
    draws = uniform_draws(key, graph, counter)
    return torch.from_numpy(np.ascontiguousarray(draws)).to(device)


#: numpy bit generators whose raw word (``random_raw``) is the 64-bit word they draw from.
_RAW64 = (np.random.PCG64, np.random.PCG64DXSM, np.random.Philox, np.random.SFC64)


class KeySource:
    """One key per call of a random transform, from a seed or a generator.

    Parameters
    ----------
    rng : int, numpy Generator or torch Generator
        An int seeds a private ``numpy.random.default_rng``; a generator (a torch one on the
        CPU) is drawn from, and so advanced, once per call.
    transform : str
        Name used in the error message.
    """

    def __init__(self, rng: Rng | None, transform: str) -> None:
        if rng is None:
            raise ArgumentValueError(
                f"{transform} is random: pass rng=<int seed> or a numpy/torch Generator"
            )
        if isinstance(rng, bool) or not isinstance(
            rng, int | np.integer | np.random.Generator | torch.Generator
        ):
            raise ArgumentTypeError(
                f"{transform}: rng must be an int seed or a numpy/torch Generator, "
                f"got {type(rng).__name__}"
            )
        self.generator = (
            np.random.default_rng(as_seed(rng, name=transform))
            if isinstance(rng, int | np.integer)
            else rng
        )
        # numpy's integers(0, 2**63) is the generator's next 64-bit word shifted right once
        # (Lemire's bounded draw never rejects in a power-of-two range); reading the raw word
        # costs a fifth of the call. Only bit generators whose raw word is 64 bits (MT19937's
        # is 32). tests/test_augment_batches.py checks that the keys agree.
        bits = getattr(self.generator, "bit_generator", None)
        self._raw64 = bits.random_raw if isinstance(bits, _RAW64) else None

    def next_key(self) -> int:
        """The key of the next call: ``integers(0, 2**63)`` of a numpy generator, a
        ``randint(0, 2**62)`` of a torch one."""
        # The raw word first: only a numpy generator has one, and a check of a torch
        # Generator's type goes through its metaclass (some 0.2 us, a perturbation and flip
        # draw two keys).
        if self._raw64 is not None:
            return int(self._raw64()) >> 1
        if isinstance(self.generator, torch.Generator):
            return int(torch.randint(0, 1 << 62, (1,), generator=self.generator))
        return int(self.generator.integers(0, 1 << 63))
