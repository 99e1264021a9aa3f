"""Check and normalise a concept graph read from (or about to be written to) a file.

Readers build a ``networkx.DiGraph`` from whatever the file held; :func:`validate` then checks it
against the schema of :mod:`cogarch.concepts.graph` (format name, version, node ids and kinds,
edge kinds, endpoints, weights) and returns a clean copy with every field at its schema type, so
a graph that went through GraphML or GEXF comes back equal to the one written.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import networkx as nx

from cogarch.concepts import EDGE_KINDS, FORMAT_NAME, FORMAT_VERSION
from cogarch.errors import GraphFileError
from cogarch.files.strictjson import MAX_JSON_INT
from cogarch.text import escape_controls, shown

#: Fields with a fixed type; a file may store them as text (GraphML, GEXF) or ints (JSON).
FLOAT_FIELDS = ("weight", "bias")
INT_FIELDS = ("created_at", "tries", "successes")
BOOL_FIELDS = ("primitive",)
#: Edge attributes readers add that are not part of the graph (GEXF edge ids).
EDGE_NOISE = ("id",)
#: An integer field's text in GraphML/GEXF: an optional sign and at most 19 digits.
_INT_TEXT = re.compile(r"[+-]?[0-9]{1,19}")
#: At most this many problems are listed in one error message.
MAX_PROBLEMS = 12

#: Which node prefix an edge kind joins: kind -> (source prefixes, target prefixes).
EDGE_ENDS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "relieves": (("goal",), ("pain", "abstract")),
    "restores": (("goal",), ("resource",)),
    "consumes": (("goal",), ("resource",)),
    "requires": (("goal",), ("resource",)),
    "about": (("abstract",), ("resource",)),
}
_PREFIX_KIND = {"pain": "pain", "abstract": "pain", "resource": "resource", "goal": "goal"}


def to_scalar(value: Any) -> str | int | float | bool:
    """A value GraphML/GEXF can store: scalars as they are, anything else as JSON text."""
    if isinstance(value, (str, bool, int, float)):
        return value
    return json.dumps(value, sort_keys=True, default=str)


def flat_copy(graph: nx.DiGraph) -> nx.DiGraph:
    """A copy with schema fields at their types and every other attribute a scalar.

    ``None`` values are dropped (no XML format can hold them).
    """

    def flat(attrs: dict[str, Any]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in attrs.items():
            if value is None:
                continue
            if key in FLOAT_FIELDS and isinstance(value, (int, float)):
                out[key] = float(value)
            elif (
                key in INT_FIELDS
                and isinstance(value, (int, float))
                and not isinstance(value, bool)
            ):
                out[key] = int(value)
            else:
                out[key] = to_scalar(value)
        return out

    g = nx.DiGraph(**flat(dict(graph.graph)))
    for node, data in graph.nodes(data=True):
        g.add_node(node, **flat(data))
    for u, v, data in graph.edges(data=True):
        g.add_edge(u, v, **flat(data))
    return g


class _Problems:
    """Collects problems; raises one GraphFileError listing them."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.items: list[str] = []

    def add(self, where: str, reason: str) -> None:
        self.items.append(f"{where}: {reason}" if where else reason)

    def raise_if_any(self) -> None:
        if not self.items:
            return
        shown = self.items[:MAX_PROBLEMS]
        more = len(self.items) - len(shown)
        lines = [f"{self.source}: not a valid concept graph:"] + [f"  {p}" for p in shown]
        if more:
            lines.append(f"  ... and {more} more")
        raise GraphFileError("\n".join(lines))


def _coerce(problems: _Problems, where: str, key: str, value: Any) -> Any:
    """``value`` at the schema type of field ``key`` (text from XML files is parsed)."""
    try:
        if key in FLOAT_FIELDS:
            if isinstance(value, bool):
                raise ValueError
            out: Any = float(value)
            if not math.isfinite(out):
                raise ValueError
            return out
        if key in INT_FIELDS:
            # Exactly an integer: a float (1e300 is "integral" and 301 digits long) or a text
            # of hundreds of digits is refused, and so is one beyond MAX_JSON_INT.
            if isinstance(value, str) and _INT_TEXT.fullmatch(value):
                value = int(value)
            if type(value) is not int or abs(value) > MAX_JSON_INT:
                raise ValueError
            return value
        if key in BOOL_FIELDS:
            if isinstance(value, bool):
                return value
            if str(value).lower() in ("true", "false"):
                return str(value).lower() == "true"
            raise ValueError
    except (TypeError, ValueError, OverflowError):
        kind = (
            "a number"
            if key in FLOAT_FIELDS
            else f"an integer of at most {MAX_JSON_INT} in magnitude"
            if key in INT_FIELDS
            else ("true or false")
        )
        problems.add(where, f"field {key!r} must be {kind}, got {shown(value)}")
        return None
    return value


def _check_header(graph: nx.DiGraph, problems: _Problems) -> None:
    fmt = graph.graph.get("format")
    if fmt is None:
        problems.add("graph", f"missing field 'format' (expected {FORMAT_NAME!r})")
    elif fmt != FORMAT_NAME:
        problems.add("graph", f"format is {fmt!r}, expected {FORMAT_NAME!r}")
    version = graph.graph.get("version")
    if version is None:
        problems.add("graph", f"missing field 'version' (expected {FORMAT_VERSION})")
    elif type(version) is not int or version != FORMAT_VERSION:
        # Exactly the integer: 1.5, "1" and true are not version 1.
        problems.add(
            "graph",
            f"format version {shown(version)} is not supported (this cogarch reads version "
            f"{FORMAT_VERSION})",
        )
    # Stop early: a file of another format would otherwise list every node as a problem.
    problems.raise_if_any()


def validate(graph: nx.DiGraph, *, source: str) -> nx.DiGraph:
    """The schema-checked, normalised copy of ``graph``; raise GraphFileError naming ``source``.

    Required: graph ``format``/``version``; node ids ``pain:``/``abstract:``/``resource:``/
    ``goal:Motor@Sensor`` with a matching ``kind``; edges with a known ``kind`` joining the right
    node types and a ``weight`` in [0, 1]. Other fields get their schema defaults.
    """
    problems = _Problems(source)
    if not isinstance(graph, nx.DiGraph) or graph.is_multigraph():
        problems.add("graph", "must be a directed graph without parallel edges")
        problems.raise_if_any()
    _check_header(graph, problems)
    _check_text(graph, problems)
    _check_numbers(graph, problems)
    clean = nx.DiGraph()
    clean.graph.update(graph.graph)
    clean.graph["version"] = FORMAT_VERSION
    clean.graph.setdefault("scenario", "")
    for node, data in graph.nodes(data=True):
        attrs = _check_node(problems, node, data)
        if attrs is not None:
            clean.add_node(node, **attrs)
    for u, v, data in graph.edges(data=True):
        attrs = _check_edge(problems, u, v, data)
        if attrs is not None:
            clean.add_edge(u, v, **attrs)
    problems.raise_if_any()
    return clean


def _check_numbers(graph: nx.DiGraph, problems: _Problems) -> None:
    """No attribute anywhere is an integer beyond MAX_JSON_INT or a non-finite float (GraphML
    and GEXF readers turn a typed attribute's text into one; arithmetic on it would overflow)."""

    def bad(value: Any) -> bool:
        if isinstance(value, bool):
            return False
        if isinstance(value, int):
            return abs(value) > MAX_JSON_INT
        return isinstance(value, float) and not math.isfinite(value)

    for key, value in graph.graph.items():
        if bad(value):
            problems.add("graph", f"field {shown(key)} is {shown(value)}: out of range")
    for node, data in graph.nodes(data=True):
        for key, value in data.items():
            if bad(value):
                problems.add(f"node {shown(node)}", f"field {shown(key)} is out of range")
    for u, v, data in graph.edges(data=True):
        for key, value in data.items():
            if bad(value):
                where = f"edge {shown(u)} -> {shown(v)}"
                problems.add(where, f"field {shown(key)} is out of range")
    problems.raise_if_any()


def _check_text(graph: nx.DiGraph, problems: _Problems) -> None:
    """Ids and labels are text, and no text holds control characters (they reach terminals)."""

    def bad(value: Any) -> bool:
        return isinstance(value, str) and escape_controls(value) != value

    for key, value in graph.graph.items():
        if bad(key) or bad(value):
            problems.add("graph", f"field {shown(key)} holds control characters")
    for node, data in graph.nodes(data=True):
        if bad(node) or any(bad(k) or bad(v) for k, v in data.items()):
            problems.add(f"node {shown(node)}", "holds control characters")
        if "label" in data and not isinstance(data["label"], str):
            got = shown(data["label"])
            problems.add(f"node {shown(node)}", f"field 'label' must be text, got {got}")
    for u, v, data in graph.edges(data=True):
        if any(bad(k) or bad(x) for k, x in data.items()):
            problems.add(f"edge {shown(u)} -> {shown(v)}", "holds control characters")
    problems.raise_if_any()


def _check_node(problems: _Problems, node: Any, data: dict[str, Any]) -> dict[str, Any] | None:
    where = f"node {node!r}"
    if not isinstance(node, str):
        problems.add(where, "node ids must be text")
        return None
    prefix, sep, name = node.partition(":")
    if not sep or prefix not in _PREFIX_KIND or not name:
        problems.add(
            where, "id must be pain:NAME, abstract:RESOURCE, resource:NAME or goal:MOTOR@SENSOR"
        )
        return None
    kind = data.get("kind")
    if kind is None:
        problems.add(where, "missing field 'kind'")
        return None
    if kind != _PREFIX_KIND[prefix]:
        problems.add(
            where, f"kind is {kind!r}, but a {prefix}: node has kind {_PREFIX_KIND[prefix]!r}"
        )
        return None
    attrs = dict(data)
    attrs.setdefault("created_at", -1)
    if prefix == "pain":
        attrs.setdefault("primitive", True)
        attrs.setdefault("label", name)
    elif prefix == "abstract":
        attrs.setdefault("primitive", False)
        attrs.setdefault("resource", name)
        attrs.setdefault("label", f"lack of {name}")
        attrs.setdefault("bias", 0.0)
        if attrs["resource"] != name:
            problems.add(where, f"field 'resource' is {attrs['resource']!r}, expected {name!r}")
    elif prefix == "goal":
        motor, at, sensor = name.partition("@")
        if not at or not motor or not sensor:
            problems.add(where, "a goal id is goal:MOTOR@SENSOR")
            return None
        attrs.setdefault("motor", motor)
        attrs.setdefault("sensor", sensor)
        attrs.setdefault("label", name)
    else:
        attrs.setdefault("label", name)
    for key in (*FLOAT_FIELDS, *INT_FIELDS, *BOOL_FIELDS):
        if key in attrs:
            attrs[key] = _coerce(problems, where, key, attrs[key])
    if (
        "primitive" in attrs
        and attrs["primitive"] is not None
        and attrs["primitive"] != (prefix == "pain")
    ):
        problems.add(where, f"field 'primitive' must be {prefix == 'pain'} for a {prefix}: node")
    return attrs


def _check_edge(problems: _Problems, u: Any, v: Any, data: dict[str, Any]) -> dict[str, Any] | None:
    where = f"edge {u} -> {v}"
    kind = data.get("kind")
    if kind is None:
        problems.add(where, "missing field 'kind'")
        return None
    if kind not in EDGE_KINDS:
        problems.add(where, f"kind {kind!r} is not one of {', '.join(EDGE_KINDS)}")
        return None
    sources, targets = EDGE_ENDS[kind]
    if str(u).partition(":")[0] not in sources or str(v).partition(":")[0] not in targets:
        problems.add(
            where, f"a {kind!r} edge goes from {'/'.join(sources)}: to {'/'.join(targets)}: nodes"
        )
        return None
    if "weight" not in data:
        problems.add(where, "missing field 'weight'")
        return None
    attrs = {k: val for k, val in data.items() if k not in EDGE_NOISE}
    attrs.setdefault("tries", 0)
    attrs.setdefault("successes", 0)
    attrs.setdefault("created_at", -1)
    for key in (*FLOAT_FIELDS, *INT_FIELDS):
        if key in attrs:
            attrs[key] = _coerce(problems, where, key, attrs[key])
    w = attrs["weight"]
    if w is not None and not 0.0 <= w <= 1.0:
        problems.add(where, f"weight {w} is outside [0, 1]")
    return attrs
