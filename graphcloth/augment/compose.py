"""Composition of transforms: all in order, or one chosen at random per graph."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import torch
from torch_geometric.data import Data

from graphcloth.augment.base import BatchTransform, every_graph, graph_ids
from graphcloth.augment.flips import _Flip
from graphcloth.augment.perturb import PerturbNodes
from graphcloth.augment.random import KeySource, Rng, uniform
from robots.checks import ArgumentTypeError, ArgumentValueError

Transform = Callable[[Data], Data]


class Compose(BatchTransform):
    """Apply ``transforms`` one after the other (an empty list is the identity, still a copy).

    Parameters
    ----------
    transforms : sequence of transforms
        graphcloth transforms, or any callable on ``Data`` (PyG's own transforms, say); a
        ``Compose`` can be a branch of :class:`RandomChoice` only if all its transforms are
        graphcloth transforms.

    The output's attributes are those the transforms give, in order. A
    :class:`~graphcloth.augment.perturb.PerturbNodes` followed by a flip runs as one call
    (:meth:`~graphcloth.augment.perturb.PerturbNodes.apply_then_flip`: the same result).
    """

    def __init__(self, transforms: Sequence[Transform]) -> None:
        self.transforms = _transform_list(transforms, "Compose")
        for index, transform in enumerate(self.transforms):
            if not callable(transform):
                raise ArgumentTypeError(
                    f"Compose: transforms[{index}] must be a transform (a callable on Data), "
                    f"got {transform!r}"
                )

    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        whole = where is None or bool(where.all())
        index, count = 0, len(self.transforms)
        # Class tests through the MRO: isinstance goes through PyG's ABCMeta (some 0.2 us).
        while index < count:
            transform = self.transforms[index]
            index += 1
            if (
                PerturbNodes in type(transform).__mro__
                and index < count
                and _Flip in type(self.transforms[index]).__mro__
            ):
                # A perturbation and the flip after it: one kernel call on CPU tensors.
                data = transform.apply_then_flip(data, where, self.transforms[index])
                index += 1
            elif BatchTransform in type(transform).__mro__:
                data = transform._apply(data, where)
            elif whole:
                data = transform(data)
            else:
                raise ArgumentTypeError(
                    f"{transform!r} is not a graphcloth transform: it cannot act on a part of a "
                    "batch, so it cannot be inside a RandomChoice branch"
                )
        return data

    def __repr__(self) -> str:
        inner = ", ".join(repr(t) for t in self.transforms)
        return f"{type(self).__name__}([{inner}])"


class RandomChoice(BatchTransform):
    """Apply one of ``transforms`` to each graph, drawn per graph with ``weights``.

    On a ``Batch`` every graph draws its branch (by :mod:`graphcloth.augment.random`'s rule:
    a function of the call's key and the graph's id), and each branch then acts on the graphs
    that drew it, all at once. So that any draw collates, every branch's changes to the *set* of
    attributes apply to every graph: an attribute a branch drops (the edge paths for a
    diffusion) is dropped for all graphs, and one it writes (``edge_weight``, ``structure``) is
    filled for the graphs that drew another branch (see each transform's docstring for its
    fill).

    Parameters
    ----------
    transforms : sequence of graphcloth transforms
        At least one.
    rng : int, numpy Generator or torch Generator
        Source of randomness (required).
    weights : sequence of float, optional
        Non-negative selection weights (normalised); uniform by default.
    """

    def __init__(
        self,
        transforms: Sequence[Transform],
        *,
        rng: Rng,
        weights: Sequence[float] | None = None,
    ) -> None:
        self.transforms = _transform_list(transforms, "RandomChoice")
        if not self.transforms:
            raise ArgumentValueError("RandomChoice needs at least one transform")
        for index, transform in enumerate(self.transforms):
            if not isinstance(transform, BatchTransform):
                raise ArgumentTypeError(
                    f"RandomChoice: transforms[{index}] must be a graphcloth transform, "
                    f"got {transform!r}"
                )
        if weights is None:
            weights = [1.0] * len(self.transforms)
        if isinstance(weights, str | bytes):
            raise ArgumentTypeError(f"RandomChoice: weights must be numbers, got {weights!r}")
        try:
            probabilities = np.asarray(weights, dtype=np.float64)
        except (TypeError, ValueError) as error:
            raise ArgumentTypeError(
                f"RandomChoice: weights must be numbers, got {weights!r}"
            ) from error
        if probabilities.shape != (len(self.transforms),):
            raise ArgumentValueError(
                f"RandomChoice: weights must be {len(self.transforms)} numbers (one per "
                f"transform), got shape {probabilities.shape}"
            )
        if not np.isfinite(probabilities).all() or np.any(probabilities < 0):
            raise ArgumentValueError(
                f"RandomChoice: weights must be finite and >= 0, got {probabilities.tolist()}"
            )
        if probabilities.sum() <= 0:
            raise ArgumentValueError("RandomChoice: weights must not all be zero")
        self.probabilities = probabilities / probabilities.sum()
        self.keys = KeySource(rng, "RandomChoice")

    def _apply(self, data: Data, where: torch.Tensor | None) -> Data:
        where = every_graph(data, where)
        key = self.keys.next_key()
        draw = uniform(key, graph_ids(data), device=where.device)
        bounds = torch.tensor(
            np.cumsum(self.probabilities)[:-1], dtype=torch.float32, device=draw.device
        )
        choice = torch.bucketize(draw, bounds, right=True)
        for index, transform in enumerate(self.transforms):
            data = transform._apply(data, where & (choice == index))
        return data

    def __repr__(self) -> str:
        inner = ", ".join(repr(t) for t in self.transforms)
        return f"{type(self).__name__}([{inner}], p={self.probabilities.round(3).tolist()})"


def _transform_list(transforms: Sequence[Transform], name: str) -> list[Transform]:
    """``transforms`` as a list, refusing a single transform or a non-sequence."""
    if (
        callable(transforms)
        or isinstance(transforms, str | bytes)
        or not hasattr(transforms, "__iter__")
    ):
        raise ArgumentTypeError(
            f"{name}: transforms must be a list of transforms, got {transforms!r}"
        )
    return list(transforms)
