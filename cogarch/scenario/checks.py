"""Semantic checks of a shape-valid scenario, and readable reasons for pydantic errors.

The pydantic models (:mod:`cogarch.scenario.model`) check each field on its own; the checks here
look across fields: names that refer to nothing, duplicates, a name that is both a sensor and a
motor, rules without effect, restoration cycles, stage order, and the per-agent parameter
blocks. Every check reports ``(path, reason)`` where ``path`` is a tuple of keys and indices into
the scenario document (``("rules", 2, "consumes")``); the loader turns the path into a line and
column. A path ending in :data:`KEY` points at a mapping *key* rather than at its value (same
marker pydantic uses for dict-key errors).

The scenario layer sits below the agents, so it does not know their parameters: a caller that
wants the ``agents.NAME`` blocks checked passes ``agent_models`` (:data:`AgentModels`, e.g.
:data:`cogarch.agents.PARAMETER_MODELS`), called only for a scenario that has such blocks, so
loading a scenario without them never imports the learners.
"""

from __future__ import annotations

import difflib
import types
from collections.abc import Callable, Iterable, Mapping, Sequence, Sized
from typing import Annotated, Any, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from cogarch.scenario.model import RuleSpec, Scenario

#: One element of a path into the document: a mapping key or a list index.
PathElem = str | int
#: Where a field is in the document (not a file path), e.g. ``("pains", "hunger", "rate")``.
FieldPath = tuple[PathElem, ...]
#: A problem found by a check: where (a path) and what (a reason).
Issue = tuple[FieldPath, str]

#: Last element of a path that points at a mapping key instead of its value.
KEY = "[key]"
#: The parameter models of the agents a scenario's ``agents.NAME`` blocks may configure, by
#: agent name; called only when a scenario has such blocks.
AgentModels = Callable[[], Mapping[str, type[BaseModel]]]

_MAX_KNOWN_SHOWN = 10
_MAX_SHOWN_CHARS = 40

# ---------------------------------------------------------------------------------------------
# Readable reasons for pydantic errors (shared by the loader and the agent-parameter check)
# ---------------------------------------------------------------------------------------------

_EXPECTED = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "list_type": "a list",
    "tuple_type": "a list",
    "set_type": "a list",
    "dict_type": "a mapping",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
}

_COMPARISONS = {
    "greater_than": ("gt", ">"),
    "greater_than_equal": ("ge", ">="),
    "less_than": ("lt", "<"),
    "less_than_equal": ("le", "<="),
}

_NAME_PATTERN_HINT = "a letter, then letters, digits, '_' or '-'"


def show(value: Any) -> str:
    """Show a YAML value in a message the way a YAML author would recognise it."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list | tuple):
        return "a list"
    if isinstance(value, str) and len(value) > _MAX_SHOWN_CHARS:
        return repr(value[:_MAX_SHOWN_CHARS] + "...")
    return repr(value)


def _number(value: Any) -> str:
    """``0.0`` -> ``0``, ``1e8`` -> ``100000000``: bounds read better without a trailing ``.0``."""
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    return str(value)


def known_list(names: Iterable[str], limit: int | None = _MAX_KNOWN_SHOWN) -> str:
    """``"a, b, c"``, shortened to the first ``limit`` names when there are more."""
    ordered = sorted(names)
    if not ordered:
        return "none"
    if limit is None or len(ordered) <= limit:
        return ", ".join(ordered)
    return ", ".join(ordered[:limit]) + f", ... and {len(ordered) - limit} more"


def describe_error(err: Mapping[str, Any]) -> str:
    """A short reason for one pydantic error (``"must be > 0"``, ``"expected a number ..."``)."""
    kind: str = err["type"]
    ctx: dict[str, Any] = err.get("ctx") or {}
    value = err.get("input")
    if kind in _EXPECTED:
        return f"expected {_EXPECTED[kind]}, got {show(value)}"
    if kind in _COMPARISONS:
        key, op = _COMPARISONS[kind]
        return f"must be {op} {_number(ctx.get(key))}, got {show(value)}"
    if kind == "union_tag_not_found":  # consumes / requires: none of their forms
        return (
            "expected a name or a list of names (consumes also takes a mapping name: units), "
            f"got {show(value)}"
        )
    if kind == "finite_number":
        return f"must be a finite number, got {show(value)}"
    if kind in ("too_short", "string_too_short"):
        least = ctx.get("min_length", 1)
        return "must not be empty" if least == 1 else f"needs at least {least} items"
    if kind == "too_long":
        got = ctx.get("actual_length")
        if got is None:  # pydantic leaves it out for mappings
            got = len(value) if isinstance(value, Sized) else "more"
        return f"at most {ctx.get('max_length')} items allowed, got {got}"
    if kind == "string_too_long":
        length = len(value) if isinstance(value, str) else "more"
        return f"at most {ctx.get('max_length')} characters allowed, got {length}"
    if kind == "string_pattern_mismatch":
        return f"{show(value)} is not a valid name ({_NAME_PATTERN_HINT})"
    if kind == "literal_error":
        return f"expected {ctx.get('expected')}, got {show(value)}"
    if kind == "value_error":  # our validators' own sentences, without pydantic's prefix
        said = str(err.get("msg", kind)).removeprefix("Value error, ")
        scalar = isinstance(value, (int, float, str)) and not isinstance(value, bool)
        return f"{said}, got {show(value)}" if scalar else said
    return str(err.get("msg", kind))


def _unwrap(tp: Any) -> Any:
    """Strip ``Annotated[...]`` and ``X | None`` so the interesting type is left."""
    while True:
        origin = get_origin(tp)
        if origin is Annotated:
            tp = get_args(tp)[0]
        elif origin in (Union, types.UnionType):
            args = [a for a in get_args(tp) if a is not type(None)]
            if len(args) != 1:
                return tp
            tp = args[0]
        else:
            return tp


def _fields_at(model: type[BaseModel], loc: Sequence[PathElem]) -> list[str] | None:
    """The field names of the model found at ``loc`` inside ``model``, if it is a model."""
    tp: Any = model
    for elem in loc:
        tp = _unwrap(tp)
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            field = tp.model_fields.get(str(elem))
            if field is None:
                return None
            tp = field.annotation
        elif get_origin(tp) in (list, dict, tuple) and get_args(tp):
            tp = get_args(tp)[-1]
        else:
            return None
    tp = _unwrap(tp)
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return list(tp.model_fields)
    return None


#: Fields with several forms, told apart by shape (:data:`cogarch.scenario.model.Consumed`).
_FORM_FIELDS = ("consumes", "requires")
_FORM_TAGS = ("name", "list", "map")


def _without_form_tags(loc: FieldPath) -> FieldPath:
    """``loc`` without pydantic's form tag after ``consumes``/``requires`` (``consumes.map.w``
    is the document's ``consumes.w``)."""
    out: list[PathElem] = []
    for i, elem in enumerate(loc):
        if i and loc[i - 1] in _FORM_FIELDS and elem in _FORM_TAGS:
            continue
        out.append(elem)
    return tuple(out)


def validation_issues(
    error: ValidationError, model: type[BaseModel], prefix: FieldPath = ()
) -> list[Issue]:
    """Turn every error of a pydantic ``ValidationError`` into an :data:`Issue`.

    An unknown key points at the key; a missing key points at the mapping that lacks it; a bad
    dict key (pydantic's ``[key]`` marker) points at that key; anything else at the value.
    ``prefix`` is prepended to every path (the place of the validated block in the document).
    """
    issues: list[Issue] = []
    for err in error.errors(include_url=False):
        loc: FieldPath = _without_form_tags(tuple(err["loc"]))
        path = prefix + loc
        kind = err["type"]
        if kind == "missing" and loc:
            issues.append((path[:-1], f"missing required key {str(loc[-1])!r}"))
        elif kind == "extra_forbidden" and loc:
            known = _fields_at(model, loc[:-1])
            hint = ""
            if known is not None:
                typo = did_you_mean(str(loc[-1]), known)
                hint = f" ({typo}known: {known_list(known, limit=None)})"
            issues.append((path + (KEY,), f"unknown key {str(loc[-1])!r}{hint}"))
        else:
            issues.append((path, describe_error(err)))
    return issues


# ---------------------------------------------------------------------------------------------
# Semantic checks
# ---------------------------------------------------------------------------------------------


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"did you mean 'threshold'? "`` for a close known name (a typo), else ``""``."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    if not close:
        lowered = {k.lower(): k for k in known}
        close = [lowered[name.lower()]] if name.lower() in lowered else []
    return f"did you mean {close[0]!r}? " if close else ""


def _unknown(kind: str, name: str, known: Iterable[str]) -> str:
    known = list(known)
    return f"unknown {kind} {name!r} ({did_you_mean(name, known)}known: {known_list(known)})"


def _check_name_lists(s: Scenario) -> list[Issue]:
    """No duplicate inside sensors or motors; no name in both (one namespace)."""
    issues: list[Issue] = []
    for field, names in (("sensors", s.sensors), ("motors", s.motors)):
        first: dict[str, int] = {}
        for i, name in enumerate(names):
            if name in first:
                issues.append(
                    ((field, i), f"duplicate name {name!r} (first: {field}[{first[name]}])")
                )
            else:
                first[name] = i
    sensors = set(s.sensors)
    for j, name in enumerate(s.motors):
        if name in sensors:
            issues.append((("motors", j), f"{name!r} is both a sensor and a motor"))
    return issues


def _resource_refs(rule: RuleSpec, field: str) -> list[tuple[FieldPath, str]]:
    """``(path inside the rule, name)`` of each resource ``consumes`` or ``requires`` names."""
    value = getattr(rule, field)
    if value is None:
        return []
    if isinstance(value, str):
        return [((field,), value)]
    if isinstance(value, list):
        return [((field, j), name) for j, name in enumerate(value)]
    return [((field, name, KEY), name) for name in value]


def _check_rule_names(s: Scenario) -> list[Issue]:
    """Every name a rule uses must be declared in the matching section."""
    issues: list[Issue] = []
    sensors, motors = set(s.sensors), set(s.motors)
    pains, resources = set(s.pains), set(s.resources)
    for i, rule in enumerate(s.rules):
        refs: list[tuple[str, str | None, str, set[str]]] = [
            ("sensor", rule.sensor, "sensor", sensors),
            ("motor", rule.motor, "motor", motors),
            ("relieves", rule.relieves, "pain", pains),
            ("restores", rule.restores, "resource", resources),
        ]
        for field, name, kind, known in refs:
            if name is not None and name not in known:
                issues.append((("rules", i, field), _unknown(kind, name, known)))
        for field in _FORM_FIELDS:
            seen: set[str] = set()
            for tail, name in _resource_refs(rule, field):
                if name not in resources:
                    issues.append((("rules", i, *tail), _unknown("resource", name, resources)))
                elif name in seen:
                    issues.append((("rules", i, *tail), f"{field} names {name!r} twice"))
                seen.add(name)
    return issues


def _check_rule_shapes(s: Scenario) -> list[Issue]:
    """One rule per pair; every rule does something; no rule restores what it consumes."""
    issues: list[Issue] = []
    first: dict[tuple[str, str], int] = {}
    for i, rule in enumerate(s.rules):
        pair = (rule.sensor, rule.motor)
        if pair in first:
            reason = (
                f"duplicate rule for ({rule.sensor}, {rule.motor}) (first: rules[{first[pair]}])"
            )
            issues.append((("rules", i), reason))
        else:
            first[pair] = i
        if rule.relieves is None and rule.restores is None and rule.consumes is None:
            issues.append(
                (("rules", i), "rule has no effect (give relieves, restores or consumes)")
            )
        if rule.amount is not None and rule.relieves is None and rule.restores is None:
            issues.append((("rules", i, "amount"), "amount needs relieves or restores"))
        consumed = {name: tail for tail, name in _resource_refs(rule, "consumes")}
        for tail, name in _resource_refs(rule, "requires"):
            if name == rule.restores:
                issues.append((("rules", i, *tail),
                               f"rule restores and requires the same resource {name!r}"))
            elif name in consumed:
                issues.append((("rules", i, *tail),
                               f"rule consumes and requires the same resource {name!r} "
                               "(a resource is either used up or kept)"))
        if rule.restores is not None and rule.restores in consumed:
            issues.append(
                (
                    ("rules", i, *consumed[rule.restores]),
                    f"rule restores and consumes the same resource {rule.restores!r}",
                )
            )
    return issues


def _find_cycles(edges: dict[str, list[str]]) -> list[list[str]]:
    """Cycles found by one depth-first search: one per back edge, each as ``[a, b, ..., a]``.

    Iterative, so a 1000-long chain cannot hit the recursion limit.
    """
    white, grey, black = 0, 1, 2
    color = dict.fromkeys(edges, white)
    cycles: list[list[str]] = []
    for root in sorted(edges):
        if color[root] != white:
            continue
        stack: list[tuple[str, int]] = [(root, 0)]
        on_path: list[str] = [root]
        color[root] = grey
        while stack:
            node, i = stack[-1]
            targets = edges[node]
            if i == len(targets):
                stack.pop()
                on_path.pop()
                color[node] = black
                continue
            stack[-1] = (node, i + 1)
            nxt = targets[i]
            if color[nxt] == grey:
                cycles.append(on_path[on_path.index(nxt) :] + [nxt])
            elif color[nxt] == white:
                color[nxt] = grey
                stack.append((nxt, 0))
                on_path.append(nxt)
    return cycles


def _check_restoration_cycles(s: Scenario) -> list[Issue]:
    """Restoring c' by consuming or requiring c makes c' depend on c; that must not loop.

    A rule restoring and consuming the same resource is reported by :func:`_check_rule_shapes`,
    so self-loops are left out here.
    """
    edges: dict[str, list[str]] = {r: [] for r in s.resources}
    rule_of_edge: dict[tuple[str, str], int] = {}
    for i, rule in enumerate(s.rules):
        a = rule.restores
        for b in [*rule.uses(), *rule.needs()]:
            if a is None or a == b or a not in edges or b not in edges:
                continue
            if (a, b) not in rule_of_edge:
                rule_of_edge[(a, b)] = i
                edges[a].append(b)
    issues: list[Issue] = []
    for cycle in _find_cycles(edges):
        closing_rule = rule_of_edge[(cycle[-2], cycle[-1])]
        issues.append((("rules", closing_rule), "restoration cycle " + " -> ".join(cycle)))
    return issues


def _check_stages(s: Scenario) -> list[Issue]:
    """Stages start at 0, go strictly forward, and add each known sensor/motor at most once.

    Stages are allowed in normal mode too: they apply when the run uses ``--mode graded``.
    """
    stages = s.environment.stages
    if not stages:
        return []
    base: FieldPath = ("environment", "stages")
    issues: list[Issue] = []
    if stages[0].at != 0:
        issues.append((base + (0, "at"), f"the first stage must be at step 0, got {stages[0].at}"))
    for i in range(1, len(stages)):
        before, here = stages[i - 1].at, stages[i].at
        if here <= before:
            reason = (
                "stages must be in strictly increasing order of 'at' "
                f"(stages[{i - 1}] is at {before}, this one at {here})"
            )
            issues.append((base + (i, "at"), reason))
    sensors, motors = set(s.sensors), set(s.motors)
    seen: dict[str, int] = {}
    for i, stage in enumerate(stages):
        for j, name in enumerate(stage.add):
            kind = "sensor" if name in sensors else "motor" if name in motors else None
            if kind is None:
                issues.append(
                    (base + (i, "add", j), _unknown("sensor or motor", name, sensors | motors))
                )
            elif name in seen:
                issues.append(
                    (
                        base + (i, "add", j),
                        f"{kind} {name!r} is already added in stages[{seen[name]}]",
                    )
                )
            else:
                seen[name] = i
    return issues


def _check_agents(s: Scenario, agent_models: AgentModels | None) -> list[Issue]:
    """Each ``agents.NAME`` must be a known agent whose parameters validate."""
    if not s.agents or agent_models is None:
        return []
    models = agent_models()
    issues: list[Issue] = []
    for name, block in s.agents.items():
        if name not in models:
            issues.append((("agents", name, KEY), _unknown("agent", name, models)))
            continue
        model = models[name]
        try:
            model.model_validate(dict(block))
        except ValidationError as exc:
            issues.extend(validation_issues(exc, model, prefix=("agents", name)))
    return issues


def check_scenario(s: Scenario, *, agent_models: AgentModels | None = None) -> list[Issue]:
    """Every cross-field problem of a shape-valid scenario, as ``(path, reason)`` pairs.

    ``agents.NAME`` blocks are checked against ``agent_models`` when it is given.
    """
    return [
        *_check_name_lists(s),
        *_check_rule_names(s),
        *_check_rule_shapes(s),
        *_check_restoration_cycles(s),
        *_check_stages(s),
        *_check_agents(s, agent_models),
        *_check_world(s),
    ]


def _check_world(s: Scenario) -> list[Issue]:
    """A crafter world shows the adapter's names, and nothing else: its sensors, motors, pains
    and resources are what :mod:`cogarch.world.crafter` observes and does."""
    if s.world is None:
        return []
    from cogarch.scenario import crafter

    motors = crafter.PRIMITIVE_MOTORS if s.world.actions == "primitive" else crafter.MOTORS
    expected = {"sensors": crafter.SENSORS, "motors": motors, "pains": tuple(crafter.NEEDS),
                "resources": crafter.RESOURCES}
    for field, names in expected.items():
        if tuple(getattr(s, field)) != names:
            return [((field,), f"a crafter world's {field} are the adapter's "
                     f"({', '.join(names)}): use the built-in crafter")]
    return []


def scenario_warnings(s: Scenario, *, unused: bool = False) -> list[Issue]:
    """What leaves a valid scenario but not a winnable world, as ``(path, reason)``.

    - A resource that rules consume but none restores only runs out: every use lowers its
      availability for good, so the pains that need it grow back without end (on such a world
      even the oracle's tail pain is high). The warning names every rule that consumes it.
    - A pain no rule relieves grows to its ``max`` and stays there, whatever an agent does.

    With ``unused`` (``cogarch validate``), also what does nothing: a resource no rule
    consumes (restoring it changes nothing), and a sensor or motor in no rule (acting on it
    does nothing: fine for a distractor, a typo otherwise).
    """
    issues: list[Issue] = []
    consumers: dict[str, list[int]] = {}
    needed: set[str] = set()  # required (kept) by some rule: used, though never used up
    restorers: dict[str, list[int]] = {}
    relieved: set[str] = set()
    for i, rule in enumerate(s.rules):
        for name in rule.uses():
            consumers.setdefault(name, []).append(i)
        needed.update(rule.needs())
        if rule.restores is not None:
            restorers.setdefault(rule.restores, []).append(i)
        if rule.relieves is not None:
            relieved.add(rule.relieves)
    for resource, rules in consumers.items():
        if resource not in restorers:
            issues.append((
                ("rules", rules[0], "consumes"),
                f"resource {resource!r} is consumed {_by_rules(s, rules)} but no rule restores "
                "it: it runs out for good, and then the pain it serves cannot be kept down",
            ))
    for pain, spec in s.pains.items():
        if pain not in relieved and (spec.rate > 0 or spec.initial > 0):
            issues.append((
                ("pains", pain, KEY),
                f"pain {pain!r} is relieved by no rule: it grows to its max ({spec.max:g}) and "
                "stays there, whatever the agent does",
            ))
    if not unused:
        return issues
    for resource in s.resources:
        if resource not in consumers and resource not in needed:
            restored = restorers.get(resource)
            also = f" (restored {_by_rules(s, restored)}, to no effect)" if restored else ""
            issues.append((
                ("resources", resource, KEY),
                f"resource {resource!r} is consumed by no rule{also}: its availability "
                "changes nothing",
            ))
    in_rules = {"sensors": {r.sensor for r in s.rules}, "motors": {r.motor for r in s.rules}}
    for kind, names in (("sensors", s.sensors), ("motors", s.motors)):
        for i, name in enumerate(names):
            if name not in in_rules[kind]:
                issues.append((
                    (kind, i),
                    f"{kind[:-1]} {name!r} is in no rule: acting on it does nothing (fine for "
                    "a distractor)",
                ))
    return issues


def _by_rules(s: Scenario, indices: list[int]) -> str:
    """``by rules[0] (Eat@Food) and rules[2] (Buy@Market)``: every rule, by index and label."""
    named = [f"rules[{i}] ({s.rules[i].motor}@{s.rules[i].sensor})" for i in indices]
    listed = named[0] if len(named) == 1 else ", ".join(named[:-1]) + " and " + named[-1]
    return f"by {listed}"


__all__ = [
    "KEY",
    "AgentModels",
    "Issue",
    "FieldPath",
    "check_scenario",
    "describe_error",
    "did_you_mean",
    "scenario_warnings",
    "validation_issues",
]
