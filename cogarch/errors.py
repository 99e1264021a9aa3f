"""Domain exceptions. Each carries a message meant for the user; the CLI prints it and exits 2."""

from __future__ import annotations

from dataclasses import dataclass

from cogarch.text import clip, escape_controls


class CogarchError(Exception):
    """Base class of every error the CLI reports in one line, without a traceback.

    Most are bad input (exit status 2); a subclass whose cause is not the input sets its own
    :attr:`exit_status` (a sweep whose run failed on a worker exits 1).
    """

    #: What ``cogarch`` exits with when this error stops a command.
    exit_status: int = 2


@dataclass(frozen=True, slots=True)
class Problem:
    """One problem in an input file: where it is and what is wrong."""

    file: str
    line: int | None
    column: int | None
    field: str
    reason: str

    def __str__(self) -> str:
        """``FILE:LINE:COL: field: reason``; field and reason clipped, control chars escaped."""
        where = escape_controls(clip(self.file, 500))
        field = escape_controls(clip(self.field, 200))
        reason = escape_controls(clip(self.reason, 500))
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        return f"{where}: {field}: {reason}" if field else f"{where}: {reason}"


class StopRequest(BaseException):
    """A request to stop the program (a signal), raised through user code untouched.

    A BaseException, like KeyboardInterrupt, so that no ``except Exception`` swallows it; the
    guard around agents of one's own lets it pass while it reports every other exception the
    agent raised (:class:`~cogarch.agents.custom.GuardedAgent`).
    """


class ScenarioError(CogarchError):
    """A scenario file that cannot be used; ``problems`` lists every problem found."""

    #: What such a file is, for messages about the file as a whole ("empty params file").
    document = "scenario"

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


class GraphFileError(CogarchError):
    """A concept-graph file that cannot be read (wrong format, fields or version)."""


class OutputError(CogarchError):
    """An output file that could not be written (disk full, folder gone, no permission, ...)."""


class AgentError(CogarchError):
    """An agent of one's own that broke the protocol: a bad action, or an exception it raised."""


class UsageError(CogarchError):
    """A bad command-line argument (unknown agent, bad range, unwritable path, ...)."""


class FieldError(UsageError):
    """A bad run setting; ``field`` names it (``steps``, ``seed``, ``mode``, ``agents``, ...).

    The library names fields, not flags: each command maps ``field`` to its own flag.
    """

    def __init__(self, field: str, reason: str, *, value: str | None = None) -> None:
        self.field, self.reason, self.value = field, reason, value
        super().__init__(self.named(field))

    def named(self, name: str) -> str:
        """The message with ``name`` (a field or a flag such as ``--steps``) in front."""
        return f"{name} {self.value}: {self.reason}" if self.value is not None else (
            f"{name}: {self.reason}"
        )
