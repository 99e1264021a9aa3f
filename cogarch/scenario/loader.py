"""The safe YAML scenario loader: bytes in, a checked :class:`Scenario` or a list of problems out.

Why not ``yaml.safe_load``: we need the line and column of every value to point at mistakes,
and we want to refuse more than ``safe_load`` does. So the text is only *composed* into a node
tree (``yaml.compose`` with a :class:`_ScenarioLoader`), and the nodes are turned into plain
Python by :func:`_Converter`, which records where each node sits, keyed by its path.

What is accepted, and why:

- UTF-8 only (strict; a BOM is fine). At most :data:`MAX_BYTES` bytes, nesting at most
  :data:`MAX_DEPTH` deep.
- One document whose top level is a mapping; an empty file is an error.
- Only the YAML core tags ``str int float bool null seq map``; any other tag (``!!python/...``,
  ``!!binary``, ``!!set``, local ``!foo``) is an error and nothing is constructed.
- Anchors are harmless and allowed, but **aliases are rejected** (``*name``): they would let a
  tiny file expand into a huge one, and they are never needed in a scenario. Merge keys
  (``<<``) are therefore plain keys (and then unknown keys).
- Implicit types follow the YAML 1.2 core schema, not PyYAML's 1.1: only ``true/false`` are
  booleans (``yes``, ``No``, ``on`` stay strings, so a sensor may be named ``No``); integers
  are decimal (``010`` is 10), ``0o10`` (8) or ``0x1F`` (31); ``1e-3`` is a float; ``0b11``,
  ``1_000``, sexagesimal ``1:30`` and dates stay strings (so a number field refuses them).
- Numbers are at most :data:`MAX_NUMBER_CHARS` characters (a 5,000-digit integer is refused
  before it is built).
- Duplicate keys are errors (reported at the second one). Keys must be strings.
- Shapes are then validated by the pydantic models in strict mode (a quoted ``"4"`` is not a
  number; an integer is fine where a float is expected), and cross-field rules by
  :mod:`cogarch.scenario.checks`.

Every problem is reported (sorted by position), as ``FILE:LINE:COL: field.path: reason``.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, cast

import yaml
from pydantic import ValidationError
from yaml.composer import Composer, ComposerError
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from cogarch.errors import Problem, ScenarioError
from cogarch.files.regular import open_regular
from cogarch.scenario.checks import (
    KEY,
    AgentModels,
    Issue,
    FieldPath,
    check_scenario,
    scenario_warnings,
    validation_issues,
)
from cogarch.scenario.located import LocatedYAML, Position, format_path, sorted_problems
from cogarch.scenario.model import Scenario
from cogarch.text import shown

MAX_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 32
#: Most values (scalars, lists, mappings, keys included) in one document: a scenario at every
#: limit has about 40,000, so this refuses a huge document before it costs time and memory.
MAX_NODES = 100_000
#: Most items in one list or mapping (a sweep's seed list may have 10,000).
MAX_COLLECTION = 10_000
#: Longest number literal: far beyond any meaningful value, short enough to convert cheaply.
MAX_NUMBER_CHARS = 100

_TAG = "tag:yaml.org,2002:"
_STR, _INT, _FLOAT, _BOOL, _NULL = (_TAG + t for t in ("str", "int", "float", "bool", "null"))
_SEQ, _MAP = _TAG + "seq", _TAG + "map"

# ---------------------------------------------------------------------------------------------
# The YAML loader: SafeLoader with YAML-1.2-like implicit types and no aliases
# ---------------------------------------------------------------------------------------------

# The YAML 1.2 core schema (yaml.org/spec/1.2.2, 10.3.2), whose numbers PyYAML (a YAML 1.1
# parser) reads otherwise: ``010`` is ten (not eight), ``0o10`` is eight, ``0x1F`` is 31, and
# ``0b11``, ``1_000`` and ``1:30`` are strings (so refused where a number belongs).
_BOOL_RE = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_FLOAT_RE = re.compile(
    r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
    re.VERBOSE,
)
_INT_RE = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
_DROPPED_RESOLVERS = {
    _BOOL, _FLOAT, _INT, _TAG + "timestamp", _TAG + "merge", _TAG + "value"
}


def _implicit_resolvers() -> dict[str | None, list[tuple[str, re.Pattern[str]]]]:
    """SafeLoader's implicit resolvers minus the surprising ones, plus 1.2-style bool/float."""
    table = {
        first: [(tag, rx) for tag, rx in entries if tag not in _DROPPED_RESOLVERS]
        for first, entries in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    for first in "tTfF":
        table.setdefault(first, []).append((_BOOL, _BOOL_RE))
    for first in "-+0123456789":
        table.setdefault(first, []).append((_INT, _INT_RE))
    for first in "-+0123456789.":
        table.setdefault(first, []).append((_FLOAT, _FLOAT_RE))
    return table


class _NotAllowed(ComposerError):
    """A construct that is valid YAML but refused in scenarios (aliases)."""


class _RejectAliases(Composer):
    """The composer, refusing aliases before it would resolve one, and deep nesting before it
    would recurse (so the error has a line, and Python's recursion limit is never reached)."""

    _depth = 0
    _nodes = 0

    if TYPE_CHECKING:  # provided by the parser it is mixed with

        def check_event(self, *choices: Any) -> bool: ...

        def peek_event(self) -> Any: ...

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise _NotAllowed(
                None, None, f"aliases (*{event.anchor}) are not allowed", event.start_mark
            )
        if self._depth > MAX_DEPTH + 1:
            raise _NotAllowed(
                None, None, f"nested more than {MAX_DEPTH} levels deep",
                self.peek_event().start_mark,
            )
        self._nodes += 1
        if self._nodes > MAX_NODES:
            raise _NotAllowed(
                None, None, f"more than {MAX_NODES:,} values in one file",
                self.peek_event().start_mark,
            )
        self._depth += 1
        try:
            node = Composer.compose_node(self, parent, index)
        finally:
            self._depth -= 1
        # PyYAML always returns a node here; older type stubs said Node | None
        assert node is not None
        if isinstance(node, SequenceNode | MappingNode) and len(node.value) > MAX_COLLECTION:
            what = "a list" if isinstance(node, SequenceNode) else "a mapping"
            raise _NotAllowed(
                None, None, f"{what} of {len(node.value):,} items (at most {MAX_COLLECTION:,})",
                node.start_mark,
            )
        return node


class _ScenarioLoader(_RejectAliases, yaml.SafeLoader):
    """A SafeLoader that only composes (we never call its constructor) and rejects aliases."""

    yaml_implicit_resolvers = _implicit_resolvers()


try:  # libyaml's event parser, with our Python composer and resolvers: about 10x faster
    from yaml._yaml import CParser
except ImportError:  # PyYAML built without libyaml
    _Loader: type = _ScenarioLoader
else:

    class _FastScenarioLoader(_RejectAliases, CParser, SafeConstructor, Resolver):
        """:class:`_ScenarioLoader` with libyaml parsing the text."""

        yaml_implicit_resolvers = _implicit_resolvers()

        def __init__(self, stream: str) -> None:
            CParser.__init__(self, stream)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)

    _Loader = _FastScenarioLoader


# ---------------------------------------------------------------------------------------------
# Nodes -> plain Python, with positions
# ---------------------------------------------------------------------------------------------


def _core_int(_: SafeConstructor, node: ScalarNode) -> int:
    """An integer of the YAML 1.2 core schema: decimal (leading zeros and all), ``0o`` octal,
    ``0x`` hexadecimal (the value matched :data:`_INT_RE`, or an explicit ``!!int`` did)."""
    text = node.value
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    if not re.fullmatch(r"[-+]?[0-9]+", text):
        raise ValueError(text)  # an explicit !!int of something else: not an integer
    return int(text, 10)


def _core_float(_: SafeConstructor, node: ScalarNode) -> float:
    """A float of the YAML 1.2 core schema (``1e-3``, ``.5``, ``.inf``, ``.nan``; no ``_``)."""
    text = node.value
    if not _FLOAT_RE.match(text) and not _INT_RE.match(text):
        raise ValueError(text)  # an explicit !!float of something else
    special = {".inf": math.inf, "+.inf": math.inf, "-.inf": -math.inf, ".nan": math.nan}
    lowered = text.lower()
    if lowered in special:
        return special[lowered]
    if text.startswith(("0o", "0x")):
        return float(_core_int(_, node))
    return float(text)


_SCALARS: dict[str, Callable[[SafeConstructor, ScalarNode], Any]] = {
    _STR: SafeConstructor.construct_yaml_str,
    _INT: _core_int,
    _FLOAT: _core_float,
    _BOOL: SafeConstructor.construct_yaml_bool,
    _NULL: SafeConstructor.construct_yaml_null,
}


def _pos(node: Node) -> Position:
    return node.start_mark.line + 1, node.start_mark.column + 1


def _short_tag(tag: str) -> str:
    return "!!" + tag[len(_TAG) :] if tag.startswith(_TAG) else tag


@dataclass
class _Converter:
    """Turns a node tree into dicts, lists and scalars; records positions and problems.

    ``values[path]`` is where the value at ``path`` starts; ``keys[path]`` is where its key is
    (for mapping entries). ``issues`` are the problems found here, each with its own position
    (a duplicate key is reported at the second occurrence, which no path map can name).
    ``bad`` holds paths whose value could not be built (they are None in the data); model
    errors at or under them are noise and are dropped.
    """

    values: dict[FieldPath, Position] = field(default_factory=dict)
    keys: dict[FieldPath, Position] = field(default_factory=dict)
    issues: list[tuple[FieldPath, Position, str]] = field(default_factory=list)
    bad: set[FieldPath] = field(default_factory=set)
    _constructor: SafeConstructor = field(default_factory=SafeConstructor)

    def convert(self, node: Node, path: FieldPath = ()) -> Any:
        self.values[path] = _pos(node)
        if len(path) > MAX_DEPTH:
            return self._fail(node, path, f"nested more than {MAX_DEPTH} levels deep")
        allowed = {ScalarNode: _SCALARS.keys(), SequenceNode: {_SEQ}, MappingNode: {_MAP}}
        if node.tag not in allowed.get(type(node), ()):
            return self._fail(
                node,
                path,
                f"tag {_short_tag(node.tag)!r} is not allowed "
                "(only plain YAML values: strings, numbers, lists, mappings)",
            )
        if isinstance(node, MappingNode):
            return self._mapping(node, path)
        if isinstance(node, SequenceNode):
            return [self.convert(item, path + (i,)) for i, item in enumerate(node.value)]
        return self._scalar(cast(ScalarNode, node), path)

    def _fail(self, node: Node, path: FieldPath, reason: str) -> None:
        self.issues.append((path, _pos(node), reason))
        self.bad.add(path)

    def _scalar(self, node: ScalarNode, path: FieldPath) -> Any:
        if node.tag in (_INT, _FLOAT) and len(node.value) > MAX_NUMBER_CHARS:
            return self._fail(
                node, path, f"number too long ({len(node.value):,} characters, at most "
                f"{MAX_NUMBER_CHARS})"
            )
        try:
            return _SCALARS[node.tag](self._constructor, node)
        except (ValueError, KeyError, TypeError, OverflowError, IndexError):
            return self._fail(
                node, path, f"{shown(node.value)} is not a valid {_short_tag(node.tag)}"
            )

    def _mapping(self, node: MappingNode, path: FieldPath) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            key = self._key(key_node, path)
            if key is None:
                continue
            child = path + (key,)
            if key in out:
                line = self.keys[child][0]
                self.issues.append(
                    (child, _pos(key_node), f"duplicate key {key!r} (first at line {line})")
                )
                continue
            self.keys[child] = _pos(key_node)
            out[key] = self.convert(value_node, child)
        return out

    def _key(self, node: Node, parent: FieldPath) -> str | None:
        """The key as a string, or None (and a problem) when it is not a plain string."""
        if isinstance(node, ScalarNode) and node.tag == _STR:
            return str(node.value)
        what = str(node.value) if isinstance(node, ScalarNode) else "a " + type(node).__name__[:-4]
        self.issues.append(
            (parent + (what,), _pos(node), f"keys must be plain strings, got {shown(what)}")
        )
        return None


# ---------------------------------------------------------------------------------------------
# The stages of loading
# ---------------------------------------------------------------------------------------------


def _too_large(source: str, size: int) -> Problem:
    return Problem(
        source, 1, 1, "", f"file too large ({size:,} bytes or more, at most {MAX_BYTES:,})"
    )


def _decode(data: bytes, source: str) -> str:
    """Strict UTF-8; a bad byte is reported at its line and (character) column."""
    if len(data) > MAX_BYTES:
        raise ScenarioError([_too_large(source, len(data))])
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        good = data[: exc.start]
        line_start = good.rfind(b"\n") + 1
        line = good.count(b"\n") + 1
        col = len(good[line_start:].decode("utf-8")) + 1
        byte = data[exc.start]
        raise ScenarioError(
            [Problem(source, line, col, "", f"not UTF-8: invalid byte 0x{byte:02x} ({exc.reason})")]
        ) from None


def _yaml_problem(exc: yaml.YAMLError, text: str, source: str) -> Problem:
    """A YAML syntax (or reader) error as a Problem at yaml's problem mark."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if mark is not None:
        line, col = mark.line + 1, mark.column + 1
    elif isinstance(exc, yaml.reader.ReaderError):
        before = text[: exc.position]
        line = before.count("\n") + 1
        col = exc.position - (before.rfind("\n") + 1) + 1
    else:
        line = col = None
    if isinstance(exc, yaml.reader.ReaderError):
        char = (
            exc.character if isinstance(exc.character, int) else ord(str(exc.character)[:1] or "?")
        )
        reason = f"character U+{char:04X} is not allowed in YAML"
    elif isinstance(exc, _NotAllowed):
        reason = str(exc.problem)
    elif isinstance(exc, ComposerError) and "single document" in str(exc.context):
        reason = "more than one YAML document (a scenario file holds exactly one)"
    elif isinstance(exc, yaml.MarkedYAMLError):
        parts = [exc.context, exc.problem]
        reason = "YAML syntax error: " + ", ".join(p for p in parts if p)
    else:
        reason = f"YAML error: {exc}"
    return Problem(source, line, col, "", reason)


def _compose(text: str, source: str, what: str = "scenario") -> Node:
    """The single document's root node; errors for syntax, several documents, empty input
    (``empty WHAT``: an empty scenario, params file, sweep file)."""
    try:
        root = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise ScenarioError([_yaml_problem(exc, text, source)]) from None
    except RecursionError:
        raise ScenarioError([Problem(source, None, None, "", "nested too deeply")]) from None
    if root is None:
        raise ScenarioError([Problem(source, 1, 1, "", f"empty {what}")])
    if not (isinstance(root, MappingNode) and root.tag == _MAP):
        line, col = _pos(root)
        kind = {ScalarNode: "a single value", SequenceNode: "a list"}.get(type(root), "that")
        raise ScenarioError(
            [
                Problem(
                    source,
                    line,
                    col,
                    "",
                    f"the top level must be a mapping (format: 1, ...), got {kind}",
                )
            ]
        )
    return root


def read_yaml(
    data: str | bytes, *, source: str = "<string>", error: type[ScenarioError] = ScenarioError
) -> LocatedYAML:
    """Read one safe-YAML mapping document (the rules in this module's docstring).

    Decoding and syntax problems raise ``error`` (a :class:`ScenarioError` subclass) at once;
    problems in the values are returned in :attr:`LocatedYAML.problems`.
    """
    try:
        text = _decode(data, source) if isinstance(data, bytes | bytearray) else data
        if len(text) > MAX_BYTES:
            raise ScenarioError([_too_large(source, len(text))])
        root = _compose(text, source, error.document)
    except ScenarioError as exc:
        raise error(exc.problems) from None
    conv = _Converter()
    doc = conv.convert(root)
    problems = tuple(
        Problem(source, ln, col, format_path(p), why) for p, (ln, col), why in conv.issues
    )
    return LocatedYAML(doc, source, problems, values=conv.values, keys=conv.keys,
                       bad=frozenset(conv.bad))


def read_yaml_file(
    path: str | os.PathLike[str], *, error: type[ScenarioError] = ScenarioError
) -> LocatedYAML:
    """:func:`read_yaml` of a file, reading at most :data:`MAX_BYTES` (+1, to notice more)."""
    source = os.fsdecode(os.fspath(path))
    try:
        with open_regular(path) as fh:  # a FIFO or device is refused, never waited on
            data = fh.read(MAX_BYTES + 1)
    except IsADirectoryError:
        raise error([Problem(source, None, None, "", "cannot read file: is a folder")]) from None
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise error([Problem(source, None, None, "", f"cannot read file: {reason}")]) from None
    return read_yaml(data, source=source, error=error)


@dataclass(frozen=True)
class LoadedScenario:
    """A scenario with its warnings (:func:`~cogarch.scenario.checks.scenario_warnings`), each
    at the ``FILE:LINE:COL`` of the file it was read from: the file is read once, and a command
    that warns does not read it again. A built-in scenario's warnings have no position."""

    scenario: Scenario
    #: The warnings of every command (a resource nothing restores, a pain nothing relieves).
    warnings: tuple[Problem, ...]
    #: Those and, as ``cogarch validate`` adds them, what does nothing (``unused=True``).
    all_warnings: tuple[Problem, ...]

    def warnings_for(self, *, unused: bool = False) -> tuple[Problem, ...]:
        """The warnings, with what does nothing too when ``unused``; in file order."""
        return self.all_warnings if unused else self.warnings

    @classmethod
    def placed(cls, scenario: Scenario, source: str, doc: LocatedYAML | None = None
               ) -> LoadedScenario:
        """``scenario``'s warnings placed in ``doc`` (a file read), or without a position."""

        def place(issues: list[Issue]) -> tuple[Problem, ...]:
            found = None if doc is None else doc.problems_for(issues)
            if found is None or len(found) != len(issues):
                found = [Problem(source, None, None, format_path(_without_key(path)), why)
                         for path, why in issues]
            return tuple(sorted(found, key=lambda p: (p.line or 0, p.column or 0)))

        return cls(scenario, place(scenario_warnings(scenario)),
                   place(scenario_warnings(scenario, unused=True)))


def _without_key(path: FieldPath) -> FieldPath:
    return tuple(p for p in path if p != KEY)


def _scenario(doc: LocatedYAML, agent_models: AgentModels | None) -> Scenario:
    """Shape validation (strict pydantic), then semantic checks when all else passed."""
    problems = list(doc.problems)
    issues: list[Issue] = []
    scenario: Scenario | None = None
    try:
        scenario = Scenario.model_validate(doc.data, strict=True)
    except ValidationError as exc:
        issues = validation_issues(exc, Scenario)
    if scenario is not None and not problems:
        issues = check_scenario(scenario, agent_models=agent_models)
    problems += doc.problems_for(issues)
    if problems:
        raise ScenarioError(sorted_problems(problems))
    assert scenario is not None  # no problems means validation passed
    return scenario


def parse_scenario(
    data: str | bytes, *, source: str = "<string>", agent_models: AgentModels | None = None
) -> Scenario:
    """Parse and check a scenario document; raise :class:`ScenarioError` listing every problem.

    Stages: decode, compose (syntax), convert (tags, keys), validate shapes, check semantics.
    The semantic checks need a shape-valid scenario, so they run only when all else passed;
    ``agents.NAME`` blocks are checked against ``agent_models`` when it is given (pass
    :data:`cogarch.agents.PARAMETER_MODELS`'s getter, as every command does).
    """
    return _scenario(read_yaml(data, source=source), agent_models)


def load_scenario(
    path: str | os.PathLike[str], *, agent_models: AgentModels | None = None
) -> Scenario:
    """Read and parse a scenario file; an unreadable file is a :class:`ScenarioError` too."""
    return _scenario(read_yaml_file(path), agent_models)


def load_located(
    path: str | os.PathLike[str], *, agent_models: AgentModels | None = None
) -> LoadedScenario:
    """:func:`load_scenario`, with the scenario's warnings placed in the file read."""
    doc = read_yaml_file(path)
    return LoadedScenario.placed(_scenario(doc, agent_models), doc.source, doc)


__all__ = [
    "MAX_BYTES",
    "MAX_DEPTH",
    "LoadedScenario",
    "load_located",
    "load_scenario",
    "parse_scenario",
    "read_yaml",
    "read_yaml_file",
]
