"""The garment seeds ``benchmarks/bench_graphs.py`` times: tuning seeds by default, a
held-out range from ``--first-seed``."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parent.parent / "benchmarks" / "bench_graphs.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_graphs", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_default_seeds_are_the_tuning_seeds(bench) -> None:
    assert bench.garment_seeds(0, quick=False) == range(0, 8)
    assert bench.garment_seeds(0, quick=True) == range(0, 2)


def test_first_seed_moves_the_timed_range(bench) -> None:
    assert bench.garment_seeds(700000, quick=False) == range(700000, 700008)
    assert bench.garment_seeds(20000, quick=True) == range(20000, 20002)


def test_negative_first_seed_is_refused(bench) -> None:
    with pytest.raises(ValueError, match="first-seed"):
        bench.garment_seeds(-1, quick=False)
