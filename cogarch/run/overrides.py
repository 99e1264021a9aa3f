"""What ``--set`` and ``--params`` ask of each agent's parameters, merged in one place.

Every command that takes them (``run``, ``compare``, ``sweep``) calls :func:`agent_overrides`:
the ``--set KEY=VALUE`` items are parsed (:func:`parse_overrides`), then each ``--params`` file
is read and checked (its format is :mod:`cogarch.run.params`), and the values are merged per
agent, ``--set`` winning per key. The result is what :meth:`cogarch.run.spec.RunSpec.build`
takes as ``overrides``, after the scenario's block and the preset.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from typing import Any

from cogarch.errors import FieldError
from cogarch.text import shown


def agent_overrides(
    *,
    sets: Sequence[str],
    files: Sequence[str | os.PathLike[str]] | None,
    agents: Sequence[str],
) -> dict[str, dict[str, Any]]:
    """Per agent of ``agents`` (plain names): the ``--params`` files' values (later files win
    per key), then the ``--set`` values over them; the one merge every command's options go
    through.

    ``--set`` is parsed first (:func:`parse_overrides`, a ``FieldError`` naming ``--set``),
    then each file is read by the scenario files' YAML reader and its blocks checked
    (:func:`~cogarch.run.params.checked_blocks`: a
    :class:`~cogarch.run.params.ParamsFileError` with ``FILE:LINE:COL``: not YAML, unknown
    keys, a block for an agent not in the run).
    """
    from cogarch.run.params import ParamsFileError, checked_blocks
    from cogarch.scenario.loader import read_yaml_file

    from_sets = parse_overrides(sets, agents)
    merged: dict[str, dict[str, Any]] = {a: {} for a in agents}
    for path in files or ():
        doc = read_yaml_file(path, error=ParamsFileError)
        for name, values in checked_blocks(doc, agents=agents).items():
            merged[name].update(values)
    return {a: {**merged[a], **from_sets.get(a, {})} for a in agents}


def parse_overrides(items: Iterable[str], agents: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``KEY=VALUE`` items as parameter overrides per agent name (``--set`` of the commands).

    ``KEY`` applies to every agent of ``agents``; ``AGENT.KEY`` to that agent only. VALUE is read
    as a YAML scalar or list exactly as a scenario file's value is (YAML 1.2 numbers, so
    ``1e-3`` is a number; the same limits on nesting and number length): ``0.3``, ``true``,
    ``[0.3, 0.2, 0.5]``, ``sarsa``. The values are validated when a run is built.
    """
    out: dict[str, dict[str, Any]] = {a: {} for a in agents}
    for item in items:
        target, param, value = _set_item(item, agents)
        for agent in agents if target is None else [target]:
            out[agent][param] = value
    return out


#: Longest ``--set`` VALUE (far above any parameter's; a bound, like a scenario file's size).
MAX_SET_CHARS = 10_000


def _set_item(item: str, agents: Sequence[str]) -> tuple[str | None, str, Any]:
    """``[AGENT.]KEY=VALUE`` as (AGENT, None for every agent; KEY; VALUE), or a FieldError
    naming ``set`` with the item shown: not ``KEY=VALUE``, a bad VALUE, or an agent not in
    the run (in that order)."""
    key, eq, text = item.partition("=")
    key = key.strip()
    target, dot, param = key.rpartition(".")
    value: Any = None
    problem: str | None = "expected KEY=VALUE (or AGENT.KEY=VALUE)"
    if eq and key:
        value, problem = _set_value(text) if text.strip() else ("", None)
        if problem is None and dot and target not in agents:
            problem = f"agent {target!r} is not in this run"
    if problem is not None:
        raise FieldError("set", problem, value=shown(item))
    return (target if dot else None), param, value


def _set_value(text: str) -> tuple[Any, str | None]:
    """VALUE of ``--set KEY=VALUE``, read by the scenario files' YAML reader: (the value,
    None), or (None, why it is not a value)."""
    from cogarch.errors import ScenarioError
    from cogarch.scenario.loader import read_yaml

    what = "VALUE is not a YAML scalar or list"
    if len(text) > MAX_SET_CHARS:
        return None, f"VALUE is longer than {MAX_SET_CHARS:,} characters"
    if "\n" in text or "\r" in text:
        return None, f"{what} (it spans lines)"
    try:
        doc = read_yaml(f"v: {text}", source="--set")
    except ScenarioError as exc:
        reason = exc.problems[0].reason if exc.problems else ""
        return None, f"{what}: {reason}" if reason else what
    if doc.problems:
        return None, f"VALUE: {doc.problems[0].reason}"
    if not isinstance(doc.data, dict) or list(doc.data) != ["v"]:
        return None, what
    return doc.data["v"], None


__all__ = ["MAX_SET_CHARS", "agent_overrides", "parse_overrides"]
