"""Argument checks at the public boundary: numbers, vectors and seeds, with messages that name
the argument and its allowed range.

One module for the whole library, in its lowest layer so that ``robots``, ``planners`` and
``graphcloth`` share it (``graphcloth.randomness`` re-exports the seed reading). Numpy only.

A check returns the value in its plain form (``int``, ``float``, float64 array) or raises
:class:`ArgumentTypeError` (a ``TypeError``: not a number / not a vector / not a seed) or
:class:`ArgumentValueError` (a ``ValueError``: NaN, out of range, wrong length); every message
starts with the argument's name. Being the library's own types, the command line reports them
as bad input (one line) rather than as bugs (a traceback).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Integral, Real
from typing import Any

import numpy as np

__all__ = [
    "ArgumentTypeError",
    "ArgumentValueError",
    "StateError",
    "as_float_array",
    "as_generator",
    "as_seed",
    "check_choice",
    "check_flag",
    "check_integer",
    "check_number",
    "check_vector",
]


class ArgumentTypeError(TypeError):
    """An argument of the wrong type (a string where numbers go, a float count or seed)."""


class ArgumentValueError(ValueError):
    """An argument outside its documented range (NaN, inf, zero, negative, too large)."""


class StateError(RuntimeError):
    """A call that the object's state does not allow: before ``reset()``, after ``close()``,
    an arm that already holds cloth, an episode with nothing left to do."""


def _range_text(minimum, maximum, low_open: bool, high_open: bool) -> str:
    low = "(-inf" if minimum is None else ("(" if low_open else "[") + f"{minimum:g}"
    high = "inf)" if maximum is None else f"{maximum:g}" + (")" if high_open else "]")
    return f"{low}, {high}"


def check_number(
    value: Any,
    name: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    allow_inf: bool = False,
) -> float:
    """``value`` as a ``float`` after checking it is a real number in the allowed range.

    Parameters
    ----------
    value
        The argument.
    name
        Its name, for the message.
    minimum, maximum
        Bounds (``None``: unbounded); ``low_open`` / ``high_open`` exclude them.
    allow_inf
        Accept ``+-inf`` when the bounds do (e.g. "no limit"); NaN is always refused.

    Raises
    ------
    TypeError
        ``value`` is not a real number (``bool`` included: it is not a quantity).
    ValueError
        ``value`` is NaN, infinite (unless allowed) or outside the range.
    """
    allowed = _range_text(minimum, maximum, low_open, high_open)
    if isinstance(value, bool | np.bool_) or not isinstance(value, Real):
        raise ArgumentTypeError(
            f"{name} must be a real number in {allowed}, got {type(value).__name__}"
        )
    number = float(value)
    if math.isnan(number) or (math.isinf(number) and not allow_inf):
        raise ArgumentValueError(f"{name} must be a finite number in {allowed}, got {number}")
    below = minimum is not None and (number <= minimum if low_open else number < minimum)
    above = maximum is not None and (number >= maximum if high_open else number > maximum)
    if below or above:
        raise ArgumentValueError(f"{name} must be in {allowed}, got {number:g}")
    return number


def check_integer(
    value: Any, name: str, *, minimum: int | None = None, maximum: int | None = None
) -> int:
    """``value`` as an ``int`` after checking it is an integer in ``[minimum, maximum]``.

    ``2.0`` and ``2.5`` are refused alike: a count given as a float is a caller's mistake.

    Raises
    ------
    TypeError
        ``value`` is not an integer (``bool`` and floats included).
    ValueError
        ``value`` is outside the range.
    """
    allowed = _range_text(minimum, maximum, False, False)
    if isinstance(value, bool | np.bool_) or not isinstance(value, Integral):
        raise ArgumentTypeError(f"{name} must be an integer in {allowed}, got {value!r}")
    number = int(value)
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise ArgumentValueError(f"{name} must be an integer in {allowed}, got {number}")
    return number


def check_flag(value: Any, name: str) -> bool:
    """``value`` after checking it is a bool (``numpy.bool_`` included), not merely truthy.

    Raises
    ------
    ArgumentTypeError
        ``value`` is not a bool (``nan``, ``"x"`` and ``1`` are refused alike).
    """
    if not isinstance(value, bool | np.bool_):
        raise ArgumentTypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_choice(value: Any, name: str, choices: Sequence[Any]) -> Any:
    """``value`` after checking it is one of ``choices``.

    Raises
    ------
    ArgumentValueError
        ``value`` is not one of ``choices`` (the message lists them).
    """
    if not any(
        value is choice or (type(value) is type(choice) and value == choice) for choice in choices
    ):
        raise ArgumentValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def check_vector(value: Any, name: str, *, length: int, nonzero: bool = False) -> np.ndarray:
    """``value`` as a float64 ``(length,)`` array of finite numbers.

    Parameters
    ----------
    nonzero
        Refuse the zero vector (a direction).

    Raises
    ------
    TypeError
        ``value`` is a string, a mapping or holds something that is not a number.
    ValueError
        Wrong shape, NaN / inf, or the zero vector when ``nonzero``.
    """
    if isinstance(value, str | bytes | dict):
        raise ArgumentTypeError(f"{name} must be {length} numbers, got {type(value).__name__}")
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ArgumentTypeError(f"{name} must be {length} numbers, got {value!r}") from error
    if array.shape != (length,):
        raise ArgumentValueError(f"{name} must have shape ({length},), got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ArgumentValueError(f"{name} must be finite, got {array.tolist()}")
    if nonzero and not array.any():
        raise ArgumentValueError(f"{name} must be a non-zero direction, got {array.tolist()}")
    return array


def check_image_size(value: Any, name: str, *, maximum: int = 8192) -> tuple[int, int]:
    """``value`` as ``(width, height)`` in pixels: two integers in ``[32, maximum]``.

    Raises
    ------
    TypeError
        ``value`` is not two numbers.
    ValueError
        Not two whole numbers in range.
    """
    width, height = check_vector(value, name, length=2)
    if not (32 <= width <= maximum and 32 <= height <= maximum) or width % 1 or height % 1:
        raise ArgumentValueError(f"{name} must be integers in [32, {maximum}], got {value}")
    return int(width), int(height)


def as_float_array(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array (any shape), or :class:`ArgumentTypeError` naming ``name``
    when it holds something that is not a number (a string, a mapping, ragged lists).

    Shapes and finiteness are the caller's to check.
    """
    if isinstance(value, str | bytes | dict) or value is None:
        raise ArgumentTypeError(f"{name} must be an array of numbers, got {type(value).__name__}")
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ArgumentTypeError(f"{name} must be an array of numbers, got {value!r}") from error


def as_generator(
    rng: int | np.random.Generator | None, *, name: str = "rng"
) -> np.random.Generator:
    """The Generator that ``rng`` stands for.

    Parameters
    ----------
    rng
        A non-negative integer seed (a new Generator seeded with it) or a Generator (returned
        as it is). ``None`` is refused: sampling without a seed would not be reproducible.
        Floats (``1.5``, and ``2.0`` too), ``bool`` and negative integers are refused.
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
        raise ArgumentValueError(f"{name} samples: pass rng=<int seed> or a numpy.random.Generator")
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, bool) or not isinstance(rng, int | np.integer):
        raise ArgumentTypeError(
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
        raise ArgumentTypeError(f"{name}: rng must be an int seed here, got {type(rng).__name__}")
    if rng < 0:
        raise ArgumentValueError(f"{name}: rng must be a non-negative integer seed, got {rng}")
    return int(rng)
