"""Reading JSON documents (graphs, plans) safely and checking them against their JSON Schema.

The schemas are files of this package that users can read: ``graph.schema.json`` (garment
graphs, written by :func:`graphcloth.graphs.save_graph`), ``plan.schema.json`` (fold and
flatten plans) and ``pick_plan.schema.json`` (pick plans). :func:`check_document` follows the
part of JSON Schema (draft 2020-12) that they use -- ``type``, ``enum``, ``const``,
``required``, ``properties``, ``additionalProperties: false``, ``items``, ``minItems``,
``maxItems``, ``minimum``, ``maximum``, ``exclusiveMinimum`` and local ``$ref`` -- so that
the library needs no ``jsonschema`` dependency; numbers must also be finite (JSON has no NaN).

:func:`read_json` turns every way a file can fail to be JSON (missing, too large, not UTF-8,
not JSON, ``NaN`` / ``Infinity``, nested too deep, an integer too long) into the caller's
error type with the path.
"""

from __future__ import annotations

import json
import math
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from robots.checks import ArgumentValueError

__all__ = ["MAX_DOCUMENT_BYTES", "check_document", "check_inside", "load_schema", "read_json"]

#: Largest document read, bytes: far above any graph or plan, far below a memory problem.
MAX_DOCUMENT_BYTES = 64 * 2**20

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
    "number": lambda v: isinstance(v, int | float) and not isinstance(v, bool),
    "integer": lambda v: (
        (isinstance(v, int) and not isinstance(v, bool))
        or (isinstance(v, float) and v.is_integer())
    ),
}


def _refuse_constant(name: str) -> float:
    raise ArgumentValueError(f"{name} is not a JSON number")


def read_json(path: str | Path, *, what: str, error: type[Exception]) -> Any:
    """The parsed JSON document in the file ``path``.

    Parameters
    ----------
    path
        The file.
    what
        What the file should hold ("a graph", "a plan"), for the messages.
    error
        The exception type raised (the caller's, e.g. ``GraphError`` or ``PlanError``).

    Raises
    ------
    error
        The file cannot be read, is larger than :data:`MAX_DOCUMENT_BYTES`, is not UTF-8
        JSON, holds ``NaN`` / ``Infinity``, or is nested too deep to parse.
    """
    try:
        file = Path(path)
        size = file.stat().st_size
        if size > MAX_DOCUMENT_BYTES:
            raise error(
                f"cannot read {what} from {path}: {size} bytes, more than the limit of "
                f"{MAX_DOCUMENT_BYTES}"
            )
        text = file.read_bytes().decode("utf-8")
        return json.loads(text, parse_constant=_refuse_constant)
    except OSError as failure:
        raise error(f"cannot read {what} from {path}: {failure}") from failure
    except UnicodeDecodeError as failure:
        raise error(
            f"cannot read {what} from {path}: not UTF-8 text ({failure.reason} at "
            f"byte {failure.start})"
        ) from failure
    except RecursionError as failure:
        raise error(f"cannot read {what} from {path}: JSON nested too deep") from failure
    except ValueError as failure:  # json.JSONDecodeError, NaN, integers too long
        raise error(f"cannot read {what} from {path}: not JSON: {failure}") from failure


@cache
def load_schema(name: str) -> dict[str, Any]:
    """The JSON Schema ``name`` (e.g. ``"graph.schema.json"``) shipped in this package."""
    return json.loads(resources.files("planners.task").joinpath(name).read_text())


def check_document(
    document: Any, schema: dict[str, Any], *, error: type[Exception], where: str = "document"
) -> None:
    """Check ``document`` against ``schema`` (a schema of this package, see the module docstring).

    Raises
    ------
    error
        With the path of the first offending field (``document.nodes[3].pos[1]``) and why.
    """
    _check(document, schema, schema, where, error)


def check_inside(
    xy: Any, image_size: tuple[int, int], field: str, *, error: type[Exception]
) -> None:
    """Refuse a pixel (x, y) outside the image ``[-0.5, W - 0.5] x [-0.5, H - 0.5]``."""
    width, height = image_size
    x, y = xy
    if not (-0.5 <= x <= width - 0.5 and -0.5 <= y <= height - 0.5):
        raise error(f"{field} = {list(xy)} lies outside the {width} x {height} image")


def _resolve(schema: dict[str, Any], root: dict[str, Any]) -> dict[str, Any]:
    """``schema``, or what its ``$ref`` (a JSON pointer into the same document) points at."""
    reference = schema.get("$ref")
    if reference is None:
        return schema
    # The package's schemas only point into themselves ("#/$defs/name"); every part of the
    # pointer is followed, so any local pointer resolves.
    target: Any = root
    for part in reference.removeprefix("#").strip("/").split("/"):
        target = target[part.replace("~1", "/").replace("~0", "~")]
    return target


def _check(value: Any, schema: dict, root: dict, where: str, error: type[Exception]) -> None:
    schema = _resolve(schema, root)
    if isinstance(value, float) and not math.isfinite(value):
        raise error(f"{where} must be a finite number, got {value}")
    if "type" in schema:
        types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        if not any(_TYPES[t](value) for t in types):
            raise error(f"{where} must be {' or '.join(types)}, got {_short(value)}")
    if "const" in schema and value != schema["const"]:
        raise error(f"{where} must be {schema['const']!r}, got {_short(value)}")
    if "enum" in schema and (isinstance(value, list | dict) or value not in schema["enum"]):
        raise error(f"{where} must be one of {schema['enum']}, got {_short(value)}")
    if isinstance(value, int | float) and not isinstance(value, bool):
        if "minimum" in schema and value < schema["minimum"]:
            raise error(f"{where} must be >= {schema['minimum']}, got {value}")
        if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
            raise error(f"{where} must be > {schema['exclusiveMinimum']}, got {value}")
        if "maximum" in schema and value > schema["maximum"]:
            raise error(f"{where} must be <= {schema['maximum']}, got {value}")
    if isinstance(value, dict):
        for key in schema.get("required", ()):
            if key not in value:
                raise error(f"{where} lacks the field {key!r}")
        properties = schema.get("properties", {})
        for key, item in value.items():
            if key in properties:
                _check(item, properties[key], root, f"{where}.{key}", error)
            elif schema.get("additionalProperties", True) is False:
                raise error(f"{where} has an unknown field {_short(key)}")
    if isinstance(value, list):
        if "minItems" in schema and len(value) < schema["minItems"]:
            raise error(f"{where} must have at least {schema['minItems']} items, got {len(value)}")
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            raise error(f"{where} must have at most {schema['maxItems']} items, got {len(value)}")
        if "items" in schema:
            for index, item in enumerate(value):
                _check(item, schema["items"], root, f"{where}[{index}]", error)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
