"""Run the CLI in-process the way a user runs it: through main(), so errors map to exit 2."""

from __future__ import annotations

import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager

#: The handlers ``main()`` installs for a stop request; put back after each in-process run so
#: a signal the test process gets later (from pytest-xdist at shutdown, say) is not taken for
#: a stop request of a command that has long finished.
_HANDLED = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP", "SIGALRM")
    if hasattr(signal, name)
)


def cli(argv: list[str], capsys) -> tuple[int, str, str]:
    """Run ``cogarch ARGV``; return (exit status, stdout, stderr)."""
    old = sys.argv
    handlers = {sig: signal.getsignal(sig) for sig in _HANDLED}
    hook = sys.unraisablehook
    sys.argv = ["cogarch", *argv]
    try:
        from cogarch.cli.main import main

        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = old
        stopped = sys.modules.get("cogarch.cli.main")
        if stopped is not None and stopped._PENDING:  # a stop request came: end its re-raising
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            stopped._PENDING.clear()
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        sys.unraisablehook = hook
    out, err = capsys.readouterr()
    return code, out, err


@contextmanager
def reaped(proc: subprocess.Popen) -> Iterator[subprocess.Popen]:
    """``proc`` for the block; killed and waited for if the block leaves it running, so a
    failed check leaves no command behind."""
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
