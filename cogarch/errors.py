"""Domain exceptions. Each carries a message meant for the user; the CLI prints it and exits 2."""

from __future__ import annotations

from dataclasses import dataclass


class CogarchError(Exception):
    """Base class of every error the CLI reports as bad input (exit status 2)."""


@dataclass(frozen=True, slots=True)
class Problem:
    """One problem in an input file: where it is and what is wrong."""

    file: str
    line: int | None
    column: int | None
    field: str
    reason: str

    def __str__(self) -> str:
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        return f"{where}: {self.field}: {self.reason}" if self.field else f"{where}: {self.reason}"


class ScenarioError(CogarchError):
    """A scenario file that cannot be used; ``problems`` lists every problem found."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


class GraphFileError(CogarchError):
    """A concept-graph file that cannot be read (wrong format, fields or version)."""


class UsageError(CogarchError):
    """A bad command-line argument (unknown agent, bad range, unwritable path, ...)."""
