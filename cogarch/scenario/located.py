"""A YAML document read as plain Python, with where each value stands: issues become problems.

The loader (:mod:`cogarch.scenario.loader`) reads a file once into a :class:`LocatedYAML`; the
format that owns the document (a scenario, a parameter file, a sweep file) checks its values and
hands its ``(path, reason)`` issues back to :meth:`LocatedYAML.problems_for`, which places each
at ``FILE:LINE:COL`` from the positions the reader recorded. No file is read again to say where
a problem is, and the checks need not know the loader.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cogarch.errors import Problem
from cogarch.scenario.checks import KEY, FieldPath, Issue

#: Where a value or key starts: (line, column), both from 1.
Position = tuple[int, int]

#: Most problems listed for one file; the rest are counted.
MAX_PROBLEMS = 50


def format_path(path: FieldPath) -> str:
    """``("rules", 2, "consumes")`` -> ``"rules[2].consumes"``."""
    out = ""
    for elem in path:
        if isinstance(elem, int):
            out += f"[{elem}]"
        else:
            out += f".{elem}" if out else str(elem)
    return out


def sorted_problems(problems: list[Problem]) -> list[Problem]:
    """Problems without repeats, in file order; past :data:`MAX_PROBLEMS`, the rest counted."""
    unique = sorted(dict.fromkeys(problems), key=lambda p: (p.line or 0, p.column or 0))
    if len(unique) <= MAX_PROBLEMS:
        return unique
    rest = len(unique) - MAX_PROBLEMS
    last = Problem(unique[0].file, None, None, "", f"... and {rest:,} more problems")
    return [*unique[:MAX_PROBLEMS], last]


@dataclass(frozen=True)
class LocatedYAML:
    """One YAML document as plain Python, with the position of every value and key.

    ``problems`` are those found while reading (tags, keys, duplicates, numbers); values they
    concern are None in ``data`` (their paths are in ``bad``), and :meth:`problems_for` drops
    later errors under them. ``values[path]`` is where the value at ``path`` starts,
    ``keys[path]`` where its key is (for mapping entries).
    """

    data: Any
    source: str
    problems: tuple[Problem, ...]
    values: dict[FieldPath, Position] = field(default_factory=dict, repr=False)
    keys: dict[FieldPath, Position] = field(default_factory=dict, repr=False)
    bad: frozenset[FieldPath] = field(default_factory=frozenset, repr=False)

    def problems_for(self, issues: list[Issue]) -> list[Problem]:
        """``(path, reason)`` issues as located problems; noise under unreadable values dropped."""
        kept = [i for i in issues if not self._under_bad(i[0])]
        return [self._problem(i) for i in kept]

    def _under_bad(self, path: FieldPath) -> bool:
        """Whether ``path`` (a key's: its entry) is at or under a value that could not be read."""
        if path and path[-1] == KEY:
            path = path[:-1]
        return any(path[: len(b)] == b for b in self.bad)

    def _problem(self, issue: Issue) -> Problem:
        """``issue`` at its key (a path ending in :data:`KEY`), else at its value or the
        nearest enclosing value that was read."""
        path, reason = issue
        at_key = bool(path) and path[-1] == KEY
        if at_key:
            path = path[:-1]
        pos = self.keys.get(path) if at_key else None
        prefix = path
        while pos is None:
            pos = self.values.get(prefix)
            if pos is None and not prefix:
                break
            prefix = prefix[:-1]
        line, col = pos if pos is not None else (None, None)
        return Problem(self.source, line, col, format_path(path), reason)


__all__ = ["MAX_PROBLEMS", "LocatedYAML", "Position", "format_path", "sorted_problems"]
