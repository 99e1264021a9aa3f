"""Parameter files: the agents' parameter values ``cogarch tune`` found, for ``--params``.

The format (``best.yaml``)::

    agents:            # required: per agent name, its parameter values
      dyna:
        bins: 2
        discount: 0.93
    tuned:             # optional, ignored when read: where the values came from
      agent: dyna
      value: 0.41

Keys under ``agents.NAME`` are NAME's parameters, checked against its parameter model; the
names are the agents' plain names (``ml``, not ``ml@extended``: a preset is the run's choice).
A run applies a file's values as that agent's overrides after the scenario's block and the
preset, and before ``--set``, which wins per key (:mod:`cogarch.run.overrides` merges them).
A file is read by the scenario files' YAML reader; :func:`checked_blocks` checks what it read
and reports every problem ``FILE:LINE:COL``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from cogarch.errors import FieldError, Problem, ScenarioError

if TYPE_CHECKING:
    from cogarch.scenario.located import LocatedYAML

#: The top-level keys of a parameter file.
TOP_KEYS = ("agents", "tuned")


class ParamsFileError(ScenarioError):
    """A parameter file that cannot be used; ``FILE:LINE:COL: field: reason`` per problem."""

    document = "params file"


def checked_blocks(
    doc: LocatedYAML, *, agents: Sequence[str] | None = None
) -> dict[str, dict[str, Any]]:
    """The parameter values per agent of a parameter file read
    (:func:`~cogarch.scenario.loader.read_yaml_file`), each block validated; a
    :class:`ParamsFileError` lists every problem at its ``FILE:LINE:COL``, in file order.

    ``agents``, when given, are the plain names of the agents of the run: a block for another
    agent is an error (the file was meant for another run).
    """
    from cogarch.scenario.checks import KEY
    from cogarch.scenario.located import sorted_problems

    problems = list(doc.problems)
    issues: list[tuple[tuple[Any, ...], str]] = []
    data = doc.data
    out: dict[str, dict[str, Any]] = {}
    if not problems:
        if not isinstance(data, dict):
            raise ParamsFileError(
                [Problem(doc.source, 1, 1, "", "expected a mapping with the key 'agents'")]
            )
        for key in data:
            if key not in TOP_KEYS:
                issues.append(((key, KEY), f"unknown key {key!r} (known: agents, tuned)"))
        blocks = data.get("agents")
        if "agents" not in data:
            issues.append(((), "missing required key 'agents'"))
        elif not isinstance(blocks, dict) or not blocks:
            issues.append((("agents",), "expected a mapping of agent names to parameters"))
        else:
            for name, values in blocks.items():
                block = _check_block(name, values, agents, issues)
                if block is not None:
                    out[str(name)] = block
        problems.extend(doc.problems_for(issues))
    if problems:
        raise ParamsFileError(sorted_problems(problems))
    return out


def _check_block(
    name: Any, values: Any, agents: Sequence[str] | None,
    issues: list[tuple[tuple[Any, ...], str]],
) -> dict[str, Any] | None:
    """Agent ``name``'s block of a parameter file, validated; None (and its issue added to
    ``issues``) when it is not a block for this run."""
    from cogarch.agents import agent_entry
    from cogarch.scenario.checks import KEY, validation_issues

    where: tuple[Any, ...] = ("agents", name)
    try:
        entry = agent_entry(str(name))
    except FieldError as exc:
        issues.append(((*where, KEY), exc.reason))
        return None
    if agents is not None and name not in agents:
        issues.append(
            ((*where, KEY), f"agent {name!r} is not in this run (agents: {', '.join(agents)})")
        )
        return None
    if not isinstance(values, dict):
        issues.append((where, "expected a mapping of parameter names to values"))
        return None
    if "preset" in values:
        issues.append(
            ((*where, "preset", KEY), "a preset is the run's choice (NAME@PRESET), "
             "not a parameter file's")
        )
        return None
    _, params_cls = entry.classes()
    try:
        params_cls.model_validate(values)
    except ValidationError as exc:
        issues.extend(validation_issues(exc, params_cls, where))
        return None
    return dict(values)


def dump_params(
    agent: str, values: Mapping[str, Any], *, tuned: Mapping[str, Any] | None = None
) -> str:
    """The text of a parameter file holding ``values`` for ``agent`` (and ``tuned`` notes)."""
    import yaml

    doc: dict[str, Any] = {"agents": {agent: {k: _plain(v) for k, v in values.items()}}}
    if tuned:
        doc["tuned"] = {k: _plain(v) for k, v in tuned.items()}
    header = (
        "# Parameters found by cogarch tune; apply them with --params FILE "
        "(run, compare, sweep).\n"
    )
    return header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)


def overrides_key(values: Mapping[str, Any]) -> str:
    """One text per set of parameter values, whatever their order (compact JSON with sorted
    keys): how a study's trial, a record and a candidate are matched by their overrides."""
    import json

    return json.dumps(dict(values), sort_keys=True, separators=(",", ":"))


def _plain(value: Any) -> Any:
    """Tuples as lists, so the safe dumper writes plain YAML."""
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def write_params(path: Path, agent: str, values: Mapping[str, Any], **kw: Any) -> None:
    """Write :func:`dump_params` to ``path`` atomically (the whole file or nothing)."""
    from cogarch.files.atomic import write_text_atomic

    write_text_atomic(path, dump_params(agent, values, **kw))


__all__ = [
    "ParamsFileError",
    "checked_blocks",
    "dump_params",
    "overrides_key",
    "write_params",
]
