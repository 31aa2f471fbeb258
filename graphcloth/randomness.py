"""The one reading of an ``rng`` argument: a seed or a :class:`numpy.random.Generator`.

Every function of the library that samples takes ``rng``, as NumPy's SPEC 7 and scikit-image
do: the same integer gives the same draws, bit for bit, and a Generator is used (and advanced)
as it is, so that a caller can chain several samplers on one stream. Functions whose results
are named or resumed by their seed (dataset caches, training runs resumed from a checkpoint)
need an integer and say so with :func:`as_seed`.

What ``rng`` accepts, everywhere: a non-negative integer (Python or numpy) or a
``numpy.random.Generator``. Refused: ``None`` (``ValueError``: a run without a seed cannot be
repeated), negative integers (``ValueError``), floats such as ``1.5`` or ``2.0``, ``bool`` and
anything else (``TypeError``). The implementation lives in :mod:`robots.checks`, the lowest
layer, so that ``robots`` and ``planners`` read ``rng`` the same way. Numpy only: cheap to import.
"""

from __future__ import annotations

from robots.checks import as_generator, as_seed

__all__ = ["as_generator", "as_seed"]
