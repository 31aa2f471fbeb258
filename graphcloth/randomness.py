"""The one reading of an ``rng`` argument: a seed or a :class:`numpy.random.Generator`.

Every function of the library that samples takes ``rng``, as NumPy's SPEC 7 and scikit-image
do: the same integer gives the same draws, bit for bit, and a Generator is used (and advanced)
as it is, so that a caller can chain several samplers on one stream. Functions whose results
are named or resumed by their seed (dataset caches, training runs resumed from a checkpoint)
need an integer and say so with :func:`as_seed`. Numpy only: cheap to import.
"""

from __future__ import annotations

import numpy as np

__all__ = ["as_generator", "as_seed"]


def as_generator(
    rng: int | np.random.Generator | None, *, name: str = "rng"
) -> np.random.Generator:
    """The Generator that ``rng`` stands for.

    Parameters
    ----------
    rng
        A non-negative integer seed (a new Generator seeded with it) or a Generator (returned
        as it is). ``None`` is refused: sampling without a seed would not be reproducible.
    name
        Who asks (a function or transform name), for the error messages.

    Raises
    ------
    ValueError
        ``rng`` is ``None`` or a negative integer.
    TypeError
        ``rng`` is neither an integer nor a Generator.
    """
    if rng is None:
        raise ValueError(f"{name} samples: pass rng=<int seed> or a numpy.random.Generator")
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, bool) or not isinstance(rng, int | np.integer):
        raise TypeError(
            f"{name}: rng must be an int seed or a numpy.random.Generator, got {type(rng).__name__}"
        )
    return np.random.default_rng(as_seed(rng, name=name))


def as_seed(rng: int, *, name: str = "rng") -> int:
    """``rng`` as a plain non-negative ``int``, for results that are named or resumed by it.

    Raises
    ------
    TypeError
        ``rng`` is not an integer (a Generator cannot name a cache file or restart an epoch).
    ValueError
        ``rng`` is negative.
    """
    if isinstance(rng, bool) or not isinstance(rng, int | np.integer):
        raise TypeError(f"{name}: rng must be an int seed here, got {type(rng).__name__}")
    if rng < 0:
        raise ValueError(f"{name}: rng must be a non-negative integer seed, got {rng}")
    return int(rng)
