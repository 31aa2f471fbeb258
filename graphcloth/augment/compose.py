"""Composition of transforms: all in order, or one chosen at random per call."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from torch_geometric.data import Batch, Data
from torch_geometric.transforms import BaseTransform

from graphcloth.augment.base import as_generator

Transform = Callable[[Data], Data]


class Compose(BaseTransform):
    """Apply ``transforms`` one after the other (an empty list is the identity, still a copy)."""

    def __init__(self, transforms: Sequence[Transform]) -> None:
        self.transforms = list(transforms)

    def forward(self, data: Data) -> Data:
        data = data.clone()
        for transform in self.transforms:
            data = transform(data)
        return data

    def __repr__(self) -> str:
        inner = ", ".join(repr(t) for t in self.transforms)
        return f"{type(self).__name__}([{inner}])"


class RandomChoice(BaseTransform):
    """Apply one of ``transforms``, drawn per call (per graph of a batch) with ``weights``.

    Parameters
    ----------
    transforms : sequence of transforms
        At least one.
    seed : int or numpy Generator
        Source of randomness (required).
    weights : sequence of float, optional
        Non-negative selection weights (normalised); uniform by default.
    """

    def __init__(
        self,
        transforms: Sequence[Transform],
        *,
        seed: int | np.random.Generator,
        weights: Sequence[float] | None = None,
    ) -> None:
        self.transforms = list(transforms)
        if not self.transforms:
            raise ValueError("RandomChoice needs at least one transform")
        if weights is None:
            weights = [1.0] * len(self.transforms)
        probabilities = np.asarray(weights, dtype=np.float64)
        if probabilities.shape != (len(self.transforms),):
            raise ValueError(f"need {len(self.transforms)} weights, got {len(probabilities)}")
        if np.any(probabilities < 0) or probabilities.sum() <= 0:
            raise ValueError("weights must be non-negative with a positive sum")
        self.probabilities = probabilities / probabilities.sum()
        self.generator = as_generator(seed, "RandomChoice")

    def forward(self, data: Data) -> Data:
        if isinstance(data, Batch):
            return Batch.from_data_list([self.forward(g.clone()) for g in data.to_data_list()])
        choice = int(self.generator.choice(len(self.transforms), p=self.probabilities))
        return self.transforms[choice](data.clone())

    def __repr__(self) -> str:
        inner = ", ".join(repr(t) for t in self.transforms)
        return f"{type(self).__name__}([{inner}], p={self.probabilities.round(3).tolist()})"
