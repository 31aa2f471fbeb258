"""The checks every boundary shares (robots.checks, the JSON Schema checker), and the helpers
of the property-based validation tests (tests/test_validation_*.py).

The contract the property tests assert: a call returns a valid result, or raises one of the
library's documented errors -- a ``ValueError`` (``GraphError``, ``PlanError``, ``MaskError``,
``IKError`` are ones) or a ``TypeError`` -- with a message; never ``IndexError``,
``StopIteration``, ``cv2.error``, numpy's or json's internals, and never a hang.
"""

from __future__ import annotations

import json
import math
import signal
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.task.documents import check_document, load_schema
from planners.task.plan import PlanError
from robots.checks import as_generator, as_seed, check_integer, check_number, check_vector

#: Seconds one call may take in these tests before it counts as a hang.
CALL_LIMIT_S = 20.0

#: Settings shared by the property tests: few, small examples, no flaky wall-clock deadline
#: (the per-call limit :func:`within` catches hangs instead).
PROPERTY = settings(max_examples=25, deadline=None, derandomize=True)

#: Errors that are a library's own ``ValueError`` subclasses but say nothing a user can act on.
INTERNAL_VALUE_ERRORS = (UnicodeDecodeError, json.JSONDecodeError, np.linalg.LinAlgError)

#: Numbers that are not numbers, or not the ones a parameter expects.
ODD_NUMBERS = st.sampled_from(
    [math.nan, math.inf, -math.inf, 0, 0.0, -1, -1.0, 1e-9, 1e-300, 2.5, 1e300, 10**12]
)
#: Values of the wrong type.
ODD_TYPES = st.one_of(
    st.none(),
    st.text(max_size=5),
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    st.booleans(),
)


@contextmanager
def time_limit(seconds: float = CALL_LIMIT_S):
    """Fail the test if the block runs longer than ``seconds`` (a hang or runaway loop)."""

    def expire(signum, frame):
        raise TimeoutError(f"call ran past the test's limit of {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def within(function, *args, **kwargs):
    """``(result, None)`` or ``(None, error)`` of a call, under :func:`time_limit`.

    An error other than a documented one (see the module docstring) fails the test.
    """
    try:
        with time_limit():
            return function(*args, **kwargs), None
    except TimeoutError:
        raise
    except (ValueError, TypeError) as error:
        assert not isinstance(error, INTERNAL_VALUE_ERRORS), f"internal error leaked: {error!r}"
        assert str(error), f"{type(error).__name__} without a message"
        return None, error


def refused_naming(error: BaseException | None, name: str) -> None:
    """Assert that a parameter's refusal names it."""
    assert error is not None
    assert name in str(error), f"message does not name {name!r}: {error}"


# --- robots.checks ---------------------------------------------------------------------------


@given(ODD_NUMBERS)
@PROPERTY
def test_check_number_refuses_what_is_outside_the_range(value):
    # the oracle, written out apart from check_number: a finite real number in [1, 100]
    in_range = (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and 1.0 <= value <= 100.0
    )
    try:
        number = check_number(value, "spacing", minimum=1.0, maximum=100.0)
    except ValueError as error:
        assert "spacing must" in str(error) and "[1, 100]" in str(error)
        assert not in_range, f"{value!r} is in the range but was refused"
    else:
        assert in_range, f"{value!r} is outside the range but was accepted"
        assert isinstance(number, float) and number == float(value)


def test_check_number_bounds_and_types():
    assert check_number(3, "x") == 3.0 and isinstance(check_number(3, "x"), float)
    assert check_number(math.inf, "x", allow_inf=True) == math.inf
    with pytest.raises(ValueError, match=r"x must be in \(0, inf\), got 0"):
        check_number(0.0, "x", minimum=0.0, low_open=True)
    with pytest.raises(ValueError, match="x must be a finite number"):
        check_number(math.nan, "x", allow_inf=True)
    for bad in ("1", None, [1.0], True):
        with pytest.raises(TypeError, match="x must be a real number"):
            check_number(bad, "x")


def test_check_integer_refuses_floats_and_bools():
    assert check_integer(np.int64(4), "n", minimum=1) == 4
    for bad in (2.5, 2.0, True, "2", None):
        with pytest.raises(TypeError, match="n must be an integer"):
            check_integer(bad, "n")
    with pytest.raises(ValueError, match=r"n must be an integer in \[3, 5\], got 6"):
        check_integer(6, "n", minimum=3, maximum=5)


def test_check_vector_shapes_and_values():
    assert check_vector((1, 2), "up", length=2).tolist() == [1.0, 2.0]
    with pytest.raises(TypeError, match="up must be 2 numbers"):
        check_vector("ab", "up", length=2)
    with pytest.raises(TypeError, match="up must be 2 numbers"):
        check_vector(["a", "b"], "up", length=2)
    with pytest.raises(ValueError, match=r"up must have shape \(2,\)"):
        check_vector((1, 2, 3), "up", length=2)
    with pytest.raises(ValueError, match="up must be finite"):
        check_vector((math.nan, 1), "up", length=2)
    with pytest.raises(ValueError, match="up must be a non-zero direction"):
        check_vector((0, 0), "up", length=2, nonzero=True)


@pytest.mark.parametrize(
    ("rng", "error"),
    [(None, ValueError), (-1, ValueError), (1.5, TypeError), (2.0, TypeError), (True, TypeError)],
)
def test_rng_accepts_only_seeds_and_generators(rng, error):
    with pytest.raises(error, match="rng"):
        as_generator(rng, name="sampler")
    if rng is not None:
        with pytest.raises(error, match="rng"):
            as_seed(rng)


def test_rng_seeds_repeat_and_generators_pass_through():
    assert as_generator(7).random() == as_generator(np.int32(7)).random()
    generator = np.random.default_rng(1)
    assert as_generator(generator) is generator


# --- the JSON Schema checker -----------------------------------------------------------------


def test_schema_checker_names_the_field():
    schema = load_schema("plan.schema.json")
    document = {"kind": "fold", "image_size": [10, 10], "steps": [{"pick": {}, "place": {}}]}
    with pytest.raises(PlanError, match=r"doc.steps\[0\].pick lacks the field 'node'"):
        check_document(document, schema, error=PlanError, where="doc")
    document = {"kind": "fold", "image_size": [10, 1e400], "steps": []}
    with pytest.raises(PlanError, match=r"doc.image_size\[1\] must be a finite number"):
        check_document(document, schema, error=PlanError, where="doc")
    document = {"kind": "fold", "image_size": [10, 10], "steps": [], "extra": 1}
    with pytest.raises(PlanError, match="doc has an unknown field 'extra'"):
        check_document(document, schema, error=PlanError, where="doc")
    with pytest.raises(PlanError, match=r"doc.image_size\[0\] must be integer, got 2.5"):
        check_document(
            {"kind": "fold", "image_size": [2.5, 1], "steps": []},
            schema,
            error=PlanError,
            where="doc",
        )


@pytest.mark.parametrize("name", ["graph.schema.json", "plan.schema.json", "pick_plan.schema.json"])
def test_schemas_are_json_schema_documents(name):
    schema = load_schema(name)
    assert schema["$schema"].startswith("https://json-schema.org/")
    assert schema["type"] == "object" and schema["additionalProperties"] is False
    assert set(schema["required"]) <= set(schema["properties"])
