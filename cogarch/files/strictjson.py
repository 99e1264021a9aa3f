"""Strict JSON (RFC 8259) in and out: no NaN or infinity written, bounded nesting and
numbers read, a key given twice refused.

Results hold no NaN or infinity (scenarios bound every magnitude so none can arise), and
:func:`dumps_strict` refuses one rather than write ``NaN``, which other parsers reject.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from pydantic_core import from_json

from cogarch.errors import OutputError
from cogarch.text import shown


def dumps_strict(data: Any, *, where: Path | str, **options: Any) -> str:
    """``json.dumps`` without NaN or infinity: a non-finite number is an OutputError."""
    try:
        return json.dumps(data, allow_nan=False, **options)
    except ValueError as exc:
        raise OutputError(
            f"cannot write {where}: {exc} (results are strict JSON, without NaN or infinity)"
        ) from None


#: Largest integer magnitude in any JSON input (counts, steps, seeds all fit in 63 bits).
MAX_JSON_INT = 2**63
_JSON_REASONS = {
    "recursion limit exceeded": "nested too deeply",
    "number out of range": "number too long or too large",
}
_AT = re.compile(r"^(?P<msg>.*?) at line (?P<line>\d+) column (?P<col>\d+)$")


def loads_json(text: str | bytes, *, source: str, error: type[Exception]) -> Any:
    """Strict JSON (RFC 8259) with bounded nesting and numbers; ``error`` names the place.

    The parser (pydantic-core's) stops at a fixed nesting depth instead of recursing until
    Python's limit, refuses ``NaN``/``Infinity`` and integers of thousands of digits; after it,
    numbers that overflow to infinity, integers beyond :data:`MAX_JSON_INT` and strings with
    lone surrogates (``"\\ud800"``, not text) are refused too.
    """
    try:
        data = from_json(text, allow_inf_nan=False)
    except ValueError as exc:
        m = _AT.match(str(exc))
        if m is None:
            raise error(f"{source}: not valid JSON: {exc}") from None
        why = _JSON_REASONS.get(m["msg"], m["msg"])
        line, col = int(m["line"]), max(1, int(m["col"]))
        raise error(f"{source}:{line}:{col}: not valid JSON: {why}") from None
    problem = _unsafe_value(data) or duplicate_key(text)
    if problem is not None:
        raise error(f"{source}: {problem}")
    return data


class _Duplicate(Exception):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """``object_pairs_hook`` that refuses an object naming one key twice."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _Duplicate(key)
        out[key] = value
    return out


def loads_unique(text: str | bytes) -> Any:
    """``json.loads`` that raises ``ValueError`` for an object with a key given twice (RFC 8259
    leaves the meaning open: one reader keeps the first value, another the last). Call it on
    text a bounded parser accepted (:func:`loads_json`): ``json.loads`` recurses."""
    try:
        return json.loads(text, object_pairs_hook=_unique_pairs)
    except _Duplicate as dup:
        raise ValueError(
            f"the key {shown(dup.key)} appears twice in one object (refused: readers "
            "disagree on which value counts)"
        ) from None


def duplicate_key(text: str | bytes) -> str | None:
    """Why ``text`` (JSON already accepted by a strict parser) is refused for a duplicate key,
    or None."""
    try:
        loads_unique(text)
    except RecursionError:
        return "nested too deeply"
    except ValueError as exc:
        return str(exc) if "appears twice" in str(exc) else None
    return None


def scalars(data: Any) -> Iterator[Any]:
    """Every key and non-container value inside nested dicts, lists and tuples.

    Iterative (no recursion, so any depth of JSON is safe); a depth-first order that is fixed
    for the same data, so the first value a check refuses is always the same one.
    """
    stack = [data]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            stack.extend(v.keys())
            stack.extend(v.values())
        elif isinstance(v, list | tuple):
            stack.extend(v)
        else:
            yield v


def _unsafe_value(data: Any) -> str | None:
    """Why ``data`` (parsed JSON) holds a value we refuse, or None."""
    for v in scalars(data):
        if isinstance(v, float):
            if not math.isfinite(v):
                return "a number is too large (beyond the floating-point range)"
        elif isinstance(v, int) and not isinstance(v, bool):
            if abs(v) > MAX_JSON_INT:
                return f"an integer is too large (at most {MAX_JSON_INT} in magnitude)"
        elif isinstance(v, str):
            try:
                v.encode("utf-8")
            except UnicodeEncodeError:
                return "a string holds a lone surrogate escape (\\ud800-\\udfff): not text"
    return None
