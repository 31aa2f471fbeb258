"""``pairwise_sum`` is numpy's float64 sum bit for bit, and the skeleton's inner-node cuts
use numpy's floor division: the skeleton graph's lengths and inner nodes depend on both."""

from __future__ import annotations

import numpy as np
from numba import njit

from graphcloth.graphs.summation import pairwise_sum


@njit
def _floor_divide(a: np.ndarray, b: float) -> np.ndarray:
    out = np.empty_like(a)
    for i in range(len(a)):
        out[i] = a[i] // b
    return out


def test_pairwise_sum_is_numpys_sum_for_every_length_and_slice() -> None:
    rng = np.random.default_rng(11)
    for n in range(0, 700):
        values = rng.random(n + 16) * rng.choice([1.0, np.sqrt(2.0), 1e-3, 1e6])
        start = int(rng.integers(0, 16))
        part = values[start : start + n]
        assert pairwise_sum(part) == float(part.sum()), n
        assert pairwise_sum(np.ascontiguousarray(part)) == float(part.sum()), n


def test_a_plain_sequential_sum_differs_somewhere() -> None:
    # The check above could not tell pairwise from sequential summation if the two agreed.
    rng = np.random.default_rng(2)
    values = rng.random(500)
    sequential = 0.0
    for value in values.tolist():
        sequential += value
    assert sequential != float(values.sum())
    assert pairwise_sum(values) == float(values.sum())


def test_numbas_float_floor_division_is_numpys() -> None:
    rng = np.random.default_rng(5)
    spacing = float(rng.uniform(5.0, 60.0))
    a = np.concatenate(
        [rng.uniform(0.0, 800.0, 5000), np.arange(0, 40) * spacing, np.arange(0, 40) * 0.1]
    )
    for b in (spacing, 0.1, 7.0, 1.0 / 3.0):
        np.testing.assert_array_equal(_floor_divide(a, b), a // b)
