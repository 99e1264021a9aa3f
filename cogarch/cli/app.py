"""The root ``cogarch`` command; each subcommand loads its module the first time it is used.

``cogarch --version`` and ``cogarch --help`` import typer and nothing of the library: the
commands' modules (and numpy, networkx, pydantic behind them) load only for the command that
runs, or the one whose ``--help`` is asked for.

Adding a command is one line in :data:`COMMANDS`: its name, the module that defines it, and the
one-line help ``cogarch --help`` shows. The module makes its own ``app = command_app()`` and
decorates its function with ``@app.command()`` (or adds a group with
``app.add_typer(group, name=...)``), as typer users do; it never imports this module's root.
``tests/test_cli_startup.py`` checks each line's help against the command's own docstring.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, MutableMapping
from typing import Any

import typer
from typer.core import TyperGroup

#: name -> (module, one-line help), in the order ``cogarch --help`` lists them.
COMMANDS: dict[str, tuple[str, str]] = {
    "run": (
        "cogarch.cli.run_cmd",
        "Run one agent on one scenario and print a summary; --out writes the result file.",
    ),
    "validate": (
        "cogarch.cli.scenario_cmd",
        "Check scenarios; exit 0 when all are valid, 2 with FILE:LINE:COL: field: reason.",
    ),
    "schema": (
        "cogarch.cli.scenario_cmd",
        "Print the JSON Schema of scenario format v1 (for editors' YAML validation).",
    ),
    "compare": (
        "cogarch.cli.compare_cmd",
        "Compare agents on one scenario over seeds: curves with spread, ratio curve, a table.",
    ),
    "reproduce": (
        "cogarch.cli.reproduce_cmd",
        "Run the reproduction, write docs/results.md's tables and docs/figures/*.png.",
    ),
    "sweep": (
        "cogarch.cli.sweep_cmd",
        "Run a sweep in parallel; rerunning the same sweep skips the runs already finished.",
    ),
    "graph": (
        "cogarch.cli.graph_cmd",
        "Read, check, convert and draw concept graphs (.json, .graphml, .gexf; export also "
        ".dot, .mmd; draw .svg, .png, .html).",
    ),
    "trace": ("cogarch.cli.trace_cmd", "Read saved reasoning traces (cogarch run --trace-file)."),
    "tune": (
        "cogarch.cli.tune_cmd",
        "Tune an agent's parameters on one scenario; rerun the same command to continue it.",
    ),
    "report": (
        "cogarch.cli.report_cmd",
        "Write a self-contained HTML page of a traced run or of a compare or sweep folder.",
    ),
}

#: Typer settings every command module shares with the root: plain click help (no boxes,
#: which wrap at the terminal's width; no ``<bool>`` type tags) and no typer tracebacks.
SETTINGS: dict[str, Any] = {
    "add_completion": False,
    "pretty_exceptions_enable": False,
    "rich_markup_mode": None,
}


def command_app() -> typer.Typer:
    """The typer app a command module adds its commands to (mounted lazily on the root)."""
    return typer.Typer(**SETTINGS)


def load_command(name: str) -> Any:
    """The click command ``name`` built from its module, with the help tidied for display."""
    from cogarch.cli.helptext import tidy_help

    module = importlib.import_module(COMMANDS[name][0])
    group = typer.main.get_group(module.app)
    command = group.commands[name]
    tidy_help(command)
    return command


class LazyCommands(MutableMapping[str, Any]):
    """The root's subcommands: every name is known up front, a command is built when read."""

    def __init__(self, eager: MutableMapping[str, Any]) -> None:
        self._loaded: dict[str, Any] = dict(eager)
        self._names: list[str] = [*COMMANDS, *(n for n in eager if n not in COMMANDS)]

    def __getitem__(self, name: str) -> Any:
        if name not in self._loaded:
            if name not in COMMANDS:
                raise KeyError(name)
            self._loaded[name] = load_command(name)
        return self._loaded[name]

    def __setitem__(self, name: str, command: Any) -> None:
        if name not in self._names:
            self._names.append(name)
        self._loaded[name] = command

    def __delitem__(self, name: str) -> None:
        self._names.remove(name)
        self._loaded.pop(name, None)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def __contains__(self, name: object) -> bool:
        return name in self._names

    def loaded(self) -> list[Any]:
        """The commands built so far (for walking the help without loading the rest)."""
        return list(self._loaded.values())


class LazyGroup(TyperGroup):
    """A typer group whose commands are :class:`LazyCommands`; its help loads none of them."""

    def __init__(self, **attrs: Any) -> None:
        super().__init__(**attrs)
        self.commands = LazyCommands(self.commands)

    def list_commands(self, ctx: Any) -> list[str]:
        return list(self.commands)

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        """List every command with its whole one-line help: never cut with "...", never loaded."""
        commands = self.commands
        assert isinstance(commands, LazyCommands)
        rows = []
        for name in commands:
            if name in COMMANDS:
                rows.append((name, COMMANDS[name][1]))
            else:
                command = commands[name]
                if not command.hidden:
                    rows.append((name, command.get_short_help_str(limit=10_000)))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


app = typer.Typer(
    name="cogarch",
    help="Motivated-learning cognitive agents: run, trace, compare and export concept graphs.",
    no_args_is_help=True,
    cls=LazyGroup,
    **SETTINGS,
)


def _version(value: bool) -> None:
    if value:
        from cogarch import __version__

        typer.echo(f"cogarch {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Motivated-learning cognitive agents: run, trace, compare and export concept graphs."""
