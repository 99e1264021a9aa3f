"""Entry point: builds the typer app from the command modules and maps errors to exit 2."""

from __future__ import annotations

import signal
import sys

import typer

from cogarch.errors import CogarchError

app = typer.Typer(
    name="cogarch",
    help="Motivated-learning cognitive agents: run, trace, compare and export concept graphs.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    # Plain click help: no boxes (they wrap at the terminal's width and cut nothing a user can
    # paste), no "<bool>"/"<str>" type tags after every flag.
    rich_markup_mode=None,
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


def _register() -> None:
    # Each module adds its commands to ``app``; keep one line per command module.
    from cogarch.cli import run_cmd, scenario_cmd  # noqa: F401
    from cogarch.cli import compare_cmd, reproduce_cmd, sweep_cmd  # noqa: F401
    from cogarch.cli import graph_cmd, trace_cmd  # noqa: F401


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised in the main thread so cleanup runs as for Ctrl-C."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _terminate(signum: int, _frame: object) -> None:
    raise Terminated(signum)


def main() -> None:
    """Run the CLI; bad input of any kind exits 2 with one readable message, no traceback.

    SIGTERM and SIGHUP behave like Ctrl-C: the run stops, temporaries are removed (every
    writer discards its temporary on any exception), and the exit status is 128 + the signal.
    """
    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            signal.signal(sig, _terminate)
    _register()
    from cogarch.cli.helptext import tidy_help

    command = typer.main.get_command(app)
    tidy_help(command)
    try:
        command(prog_name="cogarch")
    except CogarchError as exc:
        from cogarch.cli.common import err_console, message
        from cogarch.text import escape_controls

        err_console.print(
            f"error: {escape_controls(message(exc))}", markup=False, highlight=False, soft_wrap=True
        )
        sys.exit(2)
    except KeyboardInterrupt:
        sys.exit(130)
    except Terminated as exc:
        sys.exit(128 + exc.signum)
