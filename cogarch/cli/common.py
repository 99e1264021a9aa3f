"""Helpers shared by the commands: consoles and argument checks (atomic writes: cogarch.files)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from rich.console import Console, ConsoleDimensions

from cogarch.errors import CogarchError, FieldError, UsageError

if TYPE_CHECKING:
    from collections.abc import Mapping

    from pydantic import BaseModel

    from cogarch.scenario.loader import LoadedScenario

#: Width used when the output is not a terminal (piped, redirected, captured): wide enough
#: that rich never wraps or cuts a line or a table cell (rich's own default there is 80 columns).
OFF_TERMINAL_WIDTH = 10_000


class CliConsole(Console):
    """A Console whose width is the terminal's, or unlimited when the output is not a terminal.

    Decided at each use, not at import: the same process may print to a terminal and to a pipe
    (tests capture stdout after the module was imported). ``COLUMNS`` is ignored off a terminal:
    a file of results should not depend on the shell it was made in (rich reads ``COLUMNS``
    into the width when the console is made; only a width given here is kept off a terminal).

    Markup is off: every string, table cell and title is printed as text, so a ``[/]`` in a
    path, a scenario name or a file's header is shown as written instead of raising rich's
    MarkupError (styles are given as :class:`rich.text.Text` styles, never as markup).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("markup", False)
        super().__init__(*args, **kwargs)
        self._given_width = kwargs.get("width")

    @property
    def size(self) -> ConsoleDimensions:
        if self._given_width is None and not self.is_terminal:
            return ConsoleDimensions(OFF_TERMINAL_WIDTH, super().size.height)
        return super().size

    @size.setter
    def size(self, new_size: tuple[int, int]) -> None:
        self._width, self._height = new_size
        self._given_width = new_size[0]


#: Results and tables go to stdout; errors go to stderr.
console = CliConsole()
err_console = CliConsole(stderr=True)


def print_note(text: str) -> None:
    """A ``note:`` line on stderr (control characters escaped)."""
    from cogarch.text import escape_controls

    err_console.print(
        f"note: {escape_controls(text)}", markup=False, highlight=False, soft_wrap=True
    )


def warn_scenario(loaded: LoadedScenario, source: str, *, unused: bool = False) -> None:
    """Print ``warning: FILE:LINE:COL: field: reason`` for each of the scenario's warnings.

    ``source`` is what the user named; the positions are those the loader found when it read
    the file (:class:`~cogarch.scenario.loader.LoadedScenario`), a built-in name has none;
    ``unused`` adds what does nothing (see ``scenario_warnings``).
    """
    for problem in loaded.warnings_for(unused=unused):
        err_console.print(
            f"warning: {replace(problem, file=source)}", markup=False, highlight=False,
            soft_wrap=True,
        )


def flag(field: str) -> str:
    """The command-line flag of a library field: ``base_seed`` -> ``--base-seed``."""
    return "--" + field.replace("_", "-")


def message(exc: CogarchError) -> str:
    """What the CLI prints for ``exc``: a :class:`FieldError` under its flag (``--steps 0``)."""
    if isinstance(exc, FieldError):
        return exc.named(flag(exc.field))
    return str(exc)


@contextmanager
def flags(**renamed: str) -> Iterator[None]:
    """Report a :class:`FieldError` under this command's flag where it is not ``--FIELD``.

    ``with flags(agent="--agents"):`` turns ``agent: unknown agent ...`` into
    ``--agents: unknown agent ...``.
    """
    try:
        yield
    except FieldError as exc:
        if exc.field not in renamed:
            raise
        raise UsageError(exc.named(renamed[exc.field])) from None


def agent_models() -> Mapping[str, type[BaseModel]]:
    """The agents' parameter models for the scenario loaders, the registry imported only when a
    scenario has ``agents`` blocks (``cogarch validate`` stays light)."""
    from cogarch.agents import PARAMETER_MODELS

    return PARAMETER_MODELS
