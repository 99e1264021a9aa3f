"""Entry point: builds the typer app from the command modules and maps errors to exit 2."""

from __future__ import annotations

import signal
import sys

import typer

from cogarch.errors import CogarchError
from cogarch.files import remove_pending_temporaries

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
    from cogarch.cli import report_cmd  # noqa: F401
    from cogarch.cli import tune_cmd  # noqa: F401


class Terminated(BaseException):
    """SIGTERM or SIGHUP, raised in the main thread so cleanup runs as for Ctrl-C."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


#: The signal that asked the program to stop, once one did.
_PENDING: list[int] = []
#: How often a stop request that got lost is raised again (seconds).
RERAISE_EVERY = 0.05


def _terminate(signum: int, _frame: object) -> None:
    """Raise :class:`Terminated`, and keep raising it until :func:`main` has it.

    Python raises a signal handler's exception at whatever bytecode runs when the signal
    arrives; a few C paths (an ``isinstance`` check made by C code, for one) clear such an
    error, so it could be lost and the run would go on. A timer (SIGALRM) raises it again
    every :data:`RERAISE_EVERY` seconds until :func:`main` stops the timer, except while it is
    already propagating (cleanup then runs undisturbed).
    """
    if not _PENDING:
        _PENDING.append(signum)
        if hasattr(signal, "setitimer"):
            signal.signal(signal.SIGALRM, _raise_again)
            signal.setitimer(signal.ITIMER_REAL, RERAISE_EVERY, RERAISE_EVERY)
    raise Terminated(signum)


def _raise_again(_signum: int, _frame: object) -> None:
    if _PENDING and not _propagating():
        raise Terminated(_PENDING[0])


def _propagating() -> bool:
    """True while a :class:`Terminated` is being handled (an except, finally or __exit__)."""
    exc: BaseException | None = sys.exc_info()[1]
    seen = 0
    while exc is not None and seen < 100:
        if isinstance(exc, Terminated):
            return True
        exc, seen = exc.__context__, seen + 1
    return False


def _quiet_unraisable(unraisable: sys.UnraisableHookArgs) -> None:
    """A stop request dropped inside a finalizer is raised again: no need to print it."""
    if isinstance(unraisable.exc_value, Terminated):
        return
    sys.__unraisablehook__(unraisable)


def _stop_reraising() -> None:
    if _PENDING and hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, 0.0)


def main() -> None:
    """Run the CLI; bad input of any kind exits 2 with one readable message, no traceback.

    SIGTERM and SIGHUP behave like Ctrl-C: the run stops, temporaries are removed (every
    writer discards its temporary on any exception), and the exit status is 128 + the signal.
    """
    for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            signal.signal(sig, _terminate)
    sys.unraisablehook = _quiet_unraisable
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
        remove_pending_temporaries()
        sys.exit(130)
    except Terminated as exc:
        _stop_reraising()
        remove_pending_temporaries()
        sys.exit(128 + exc.signum)
