"""Entry point: runs the root command (:mod:`cogarch.cli.app`) and maps errors to exit 2."""

from __future__ import annotations

import signal
import sys
from collections.abc import Iterator

import typer

from cogarch.cli.app import app
from cogarch.errors import CogarchError, StopRequest


class Terminated(StopRequest):
    """SIGINT, SIGTERM or SIGHUP, raised in the main thread so every cleanup runs."""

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
    return any(isinstance(link, Terminated) for link in _context_chain(sys.exc_info()[1]))


def _context_chain(exc: BaseException | None) -> Iterator[BaseException]:
    """``exc`` and the errors it was raised while handling, newest first (at most 100)."""
    for _ in range(100):
        if exc is None:
            return
        yield exc
        exc = exc.__context__


def stop_signal(exc: BaseException) -> int | None:
    """The signal that stopped the program, if ``exc`` is that stop; None for any other error.

    A library's own cleanup can replace the stop with an error of its own: optuna's
    ``_run_trial`` raised ``UnboundLocalError`` from its ``finally`` when SIGTERM landed in the
    commit of a trial's state. Such an error, raised while the stop was propagating (it is in
    the error's context), is still the stop; so is any error once a stop was requested.
    """
    for link in _context_chain(exc):
        if isinstance(link, Terminated):
            return link.signum
        if isinstance(link, KeyboardInterrupt):
            return int(signal.SIGINT)
    return _PENDING[0] if _PENDING else None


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

    Ctrl-C (SIGINT), SIGTERM and SIGHUP stop the run alike: temporaries are removed (every
    writer discards its temporary on any exception), and the exit status is 128 + the signal.
    """
    # Ctrl-C too: Python's own KeyboardInterrupt can be lost in the same C paths as any
    # handler's exception (seen once in 6 CI-like runs: a sweep went on after SIGINT), and
    # _terminate raises it again until it lands. The exit status stays 130 (128 + SIGINT).
    for sig in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if sig is not None:
            signal.signal(sig, _terminate)
    sys.unraisablehook = _quiet_unraisable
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
        sys.exit(exc.exit_status)
    except BaseException as exc:
        _stop_reraising()  # no timer left to kill the process while it exits
        signum = None if isinstance(exc, SystemExit) else stop_signal(exc)
        if signum is None:
            raise  # the command's own exit status, or a defect and its traceback
        _remove_pending_temporaries()
        _exit_soon()
        sys.exit(128 + signum)


def _exit_soon() -> None:
    """Spare a stopped command the interpreter's last garbage collection: after a long
    ``reproduce`` it walks millions of objects (run records, curves) for seconds, so a signal
    took 3 s to end the process (issue 32). Everything that must happen on the way out was
    done (temporaries removed, workers ended); exit handlers and the flushing of open files
    still run, only the collection of the live heap is skipped (it frees nothing that would
    outlive the process)."""
    import gc

    gc.freeze()


def _remove_pending_temporaries() -> None:
    """Remove half-written files; none can be pending unless :mod:`cogarch.files.atomic` was
    loaded.

    Looked up, not imported: ``--version`` and ``--help`` load no file code (nor pydantic_core).
    """
    atomic = sys.modules.get("cogarch.files.atomic")
    if atomic is not None:
        atomic.remove_pending_temporaries()
