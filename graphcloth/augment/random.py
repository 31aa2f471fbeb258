"""Counter-based random draws: the same graph draws the same numbers alone or in any batch.

The rule. A random transform made with ``rng`` takes one 32-bit *key* per call from ``rng``
(an int seed starts a ``numpy.random.default_rng(seed)`` owned by the transform; a numpy or
torch Generator is drawn from directly). Every number a graph uses in that call is then a hash
of (key, the graph's id, the number's counter): the graph's id is ``data.graph_id`` if set, else
its index in the batch (see :func:`graphcloth.augment.base.graph_ids`); the counter names the
draw (node, axis, purpose). So the k-th call of a transform made with seed s gives graph g the
same draws whether g is transformed alone or in a batch of any size or order, and on any device.

The hash is a 32-bit integer mixer (the "lowbias32" finaliser of Wellons' hash prospector) in
numpy uint64 arithmetic on the host: per-graph and per-node counters are small arrays, for which
numpy's per-call cost is a fraction of torch's; the draws are then moved to the input's device.
"""

from __future__ import annotations

import numpy as np
import torch

Rng = int | np.random.Generator | torch.Generator

_MASK32 = np.uint64(0xFFFFFFFF)


def mix32(x: np.ndarray) -> np.ndarray:
    """A bijective 32-bit hash of uint64 values in [0, 2**32) (values stay in that range)."""
    x = np.asarray(x, dtype=np.uint64)
    x = x ^ (x >> np.uint64(16))
    x = (x * np.uint64(0x7FEB352D)) & _MASK32
    x = x ^ (x >> np.uint64(15))
    x = (x * np.uint64(0x846CA68B)) & _MASK32
    return x ^ (x >> np.uint64(16))


def uniform(
    key: int,
    graph: torch.Tensor | np.ndarray,
    counter: torch.Tensor | np.ndarray | int = 0,
    *,
    device: torch.device | str | None = None,
) -> torch.Tensor:
    """Uniform float32 draws in [0, 1), one per element of the broadcast of ``graph`` and
    ``counter`` (non-negative integers), a function of (key, graph, counter) only.

    The result has 24 random bits (every value is a multiple of 2**-24) and lies on
    ``device`` (default: ``graph``'s device, or the CPU).
    """
    if device is None:
        device = graph.device if isinstance(graph, torch.Tensor) else "cpu"
    if isinstance(graph, torch.Tensor):
        graph = graph.cpu().numpy()
    if isinstance(counter, torch.Tensor):
        counter = counter.cpu().numpy()
    graph = np.asarray(graph).astype(np.uint64) & _MASK32
    counter = np.asarray(counter).astype(np.uint64) & _MASK32
    state = mix32(graph ^ mix32(np.uint64(int(key) & 0xFFFFFFFF)))
    state = mix32(state ^ counter)
    draws = (state >> np.uint64(8)).astype(np.float32) * np.float32(1.0 / (1 << 24))
    return torch.from_numpy(np.ascontiguousarray(draws)).to(device)

    state = mix32(state ^ (counter & _MASK32))
    return (state >> 8).to(torch.float32) * (1.0 / (1 << 24))


class KeySource:
    """One 32-bit key per call of a random transform, from a seed or a generator.

    Parameters
    ----------
    rng : int, numpy Generator or torch Generator
        An int seeds a private ``numpy.random.default_rng``; a generator is drawn from (and so
        advanced) once per call.
    transform : str
        Name used in the error message.
    """

    def __init__(self, rng: Rng | None, transform: str) -> None:
        if rng is None:
            raise ValueError(
                f"{transform} is random: pass rng=<int seed> or a numpy/torch Generator"
            )
        if isinstance(rng, bool) or not isinstance(
            rng, int | np.integer | np.random.Generator | torch.Generator
        ):
            raise TypeError(
                f"{transform}: rng must be an int seed or a numpy/torch Generator, "
                f"got {type(rng).__name__}"
            )
        self.generator = (
            np.random.default_rng(int(rng)) if isinstance(rng, int | np.integer) else rng
        )

    def next_key(self) -> int:
        """The key of the next call."""
        if isinstance(self.generator, torch.Generator):
            return int(torch.randint(0, 1 << 32, (1,), generator=self.generator))
        return int(self.generator.integers(0, 1 << 32))
